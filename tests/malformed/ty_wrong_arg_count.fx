float Shade(float x, float y) { return x * y; }
float4 PS() : COLOR {
    return Shade(0.5);
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
