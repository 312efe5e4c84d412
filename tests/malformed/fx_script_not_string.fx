float4 PS() : COLOR { return 1; }
technique T < float Script = 1.0; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
