float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR {
    return Colour * 2;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
