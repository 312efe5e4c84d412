float4 PS() : COLOR { return 1; }
technique10 T {
    pass P {
        SetPixelShader();
    }
}
