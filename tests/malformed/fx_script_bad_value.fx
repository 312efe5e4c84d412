float4 PS() : COLOR { return 1; }
technique T < string Script = "Pass=P; Draw=Everything;"; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
