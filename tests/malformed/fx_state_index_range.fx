float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        ColorWriteEnable[9] = 15;
        PixelShader = compile ps_2_0 PS();
    }
}
