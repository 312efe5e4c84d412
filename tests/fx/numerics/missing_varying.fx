// COLOR0 is read by the pixel shader but not written by the vertex shader: reads (0, 0, 0, 1).
struct V { float4 p : POSITION; float2 uv : TEXCOORD0; };
V VS(float4 p : POSITION) { V o; o.p = p; o.uv = p.xy; return o; }
float4 PS(float2 uv : TEXCOORD0, float4 c : COLOR0) : COLOR0 { return float4(uv, c.xy + c.w); }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
