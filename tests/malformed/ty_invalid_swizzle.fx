float4 PS() : COLOR {
    float4 c = float4(1, 0, 0, 1);
    return c.xyq;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
