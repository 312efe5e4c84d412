float Fact(float n) {
    return n <= 1 ? 1 : n * Fact(n - 1);
}
float4 PS() : COLOR { return Fact(4); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
