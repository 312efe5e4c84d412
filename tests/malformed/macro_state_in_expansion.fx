#define OPAQUE_STATES ZEnable = true; AlphaBlendEnable = Maybe;
float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        OPAQUE_STATES
        PixelShader = compile ps_2_0 PS();
    }
}
