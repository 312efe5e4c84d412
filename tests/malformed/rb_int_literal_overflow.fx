float4 PS() : COLOR {
    int a = 4294967296;
    return a;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
