#include "inc/syntax_lib.fxh"
float4 PS() : COLOR { return Helper(0.5); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
