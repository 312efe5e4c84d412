struct Mat { float3 diff; float spec; };
struct VO { float4 p : POSITION; float4 c : COLOR0; float2 t : TEXCOORD0; };
float4x4 Bones[4];
half3x3 TBN;
sampler2D s;
Mat makeMat(float3 d) { Mat m; m.diff = d; m.spec = 0.5; return m; }
void split(float4 v, out Mat m, inout float k) { m = makeMat(v.rgb); k += v.a; }
VO VS(float4 p : POSITION, float4 w : BLENDWEIGHT, int4 idx : BLENDINDICES, float2 t : TEXCOORD0) {
  VO o = (VO)0;
  float4 acc = 0;
  for (int i = 0; i < 4; i++) acc += mul(p, Bones[idx[i]]) * w[i];
  o.p = acc; o.c = 1; o.t = t;
  return o;
}
float4 PS(VO i) : COLOR {
  float4 c = tex2D(s, i.t); c.rgb *= c.a;
  Mat m; float k = 0; split(c, m, k);
  float a, b; a = b = 0;
  int3 ip = (int3)c.xyz;
  if (ip.x) a = 1;
  float r = c.r > 0.5 ? (c.g > 0.5 ? 1 : 2) : 3;
  clip(c.a - 0.1);
  float3 n = mul(float3(0, 0, 1), (float3x3)TBN);
  float arr[3] = { 1, 2, 3 };
  float f = 0; f++;
  return float4(m.diff * m.spec + n, k + a + b + r + arr[ip.y] + f) + (float4)0 + float4(ip, 1);
}
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
