float Gain = 1.0;
float4 Tint = {1, 1, 1, 1};
float Gain = 2.0;
float4 PS() : COLOR { return Tint * Gain; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
