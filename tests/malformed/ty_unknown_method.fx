Texture2D Tex;
float4 PS() : COLOR { return Tex.Sampel(0.5); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
