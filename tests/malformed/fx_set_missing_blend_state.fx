float4 PS() : COLOR { return 1; }
technique10 T {
    pass P {
        SetBlendState(NoBlend, float4(0, 0, 0, 0), 0xFFFFFFFF);
        SetPixelShader(CompileShader(ps_4_0, PS()));
    }
}
