#define HIGH_QUALITY 1
#ifdef HIGH_QUALITY extra
float4 Color = {1, 0, 0, 1};
#else garbage
float4 Color = {0, 1, 0, 1};
#endif HIGH_QUALITY
float4 PS() : COLOR { return Color; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
