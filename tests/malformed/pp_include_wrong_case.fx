float4 Color = {1, 0, 0, 1};
#include "INC\Broken_Lib.FXH"
float4 PS() : COLOR { return float4(Desaturate(Color.rgb), 1); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
