float4 PS() : COLOR {
    float4 v = float4(1, 0, 0, 1);
    return v[7];
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
