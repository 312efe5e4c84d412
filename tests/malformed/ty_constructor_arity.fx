float4 PS() : COLOR {
    return float4(1, 0, 0);
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
