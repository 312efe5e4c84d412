float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        PixelShader = compile ps_9_9 PS();
    }
}
