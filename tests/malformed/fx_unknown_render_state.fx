float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        ZEnabel = true;
        PixelShader = compile ps_2_0 PS();
    }
}
