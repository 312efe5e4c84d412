float4 PS() : COLOR {
    float a = 1;
    (a + 1) = 2;
    return a;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
