texture Tex;
sampler2D Samp = Tex;
float4 PS() : COLOR { return 1; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
