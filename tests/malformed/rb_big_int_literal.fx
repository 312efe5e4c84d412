static const int Big = 99999999999999999999999;
float4 PS() : COLOR { return Big; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
