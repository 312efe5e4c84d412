float Pick(float x) {
    if (x > 0.5)
        return 1.0;
}
float4 PS() : COLOR { return Pick(0.25); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
