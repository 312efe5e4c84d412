float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR {
    Color.a = 0.5;
    return Color;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
