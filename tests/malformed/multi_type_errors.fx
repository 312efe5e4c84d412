float4 PS() : COLOR {
    float a = missing1;
    float4 b = float4(1, 2);
    return b.xyzq + missing2;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
