float4 Color = {1, 0, 0, 1}; // couleur éclatante
float4 PS() : COLOR { return Color ÿþ; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
