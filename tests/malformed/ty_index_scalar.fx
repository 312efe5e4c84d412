float4 PS() : COLOR {
    float a = 1;
    return a[0];
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
