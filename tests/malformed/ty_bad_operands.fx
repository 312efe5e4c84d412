texture Tex;
sampler2D Samp = sampler_state { Texture = <Tex>; };
float4 PS() : COLOR { return Samp * 2; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
