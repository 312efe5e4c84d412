float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        PixelShader = 5;
    }
}
