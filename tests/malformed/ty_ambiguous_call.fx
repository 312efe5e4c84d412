float Len(float2 v) { return length(v); }
float Len(float3 v) { return length(v); }
float4 PS() : COLOR { return Len(1); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
