float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR {
    void nothing;
    return Color;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
