void Touch() {}
float4 PS() : COLOR { return Touch() * 2; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
