float4 Tint(uniform float k) : COLOR { return k; }
technique T {
    pass P {
        PixelShader = compile ps_2_0 Tint(1.0, 2.0);
    }
}
