string Label = "café crème"; float Gain = @;
float4 PS() : COLOR { return Gain ÿ; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
