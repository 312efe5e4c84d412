// Differential checks: each technique's pixel shader runs on the GPU (probe mode) and in the
// float64 interpreter on the same inputs; test_numerics.py bounds their difference.
float4x4 M = { 0.5, 0.1, -0.2, 0.0,
               0.3, 0.9,  0.4, 0.0,
              -0.1, 0.2,  0.7, 0.0,
               1.0, 2.0,  3.0, 1.0 };
float3 LightDir = { 0.3, -0.5, 0.8 };
float Shininess = 12.0;

struct Pair { float a; float3 b; };

float4 Intrinsics(float4 a : TEXCOORD0, float4 b : TEXCOORD1) : COLOR0
{
    float4 r;
    r.x = fmod(a.x * 3.0, b.y) + frac(a.y * 4.0) + round(a.z * 2.0);
    r.y = step(0.25, a.w) + smoothstep(-0.5, 0.5, b.x) + lerp(a.x, b.x, b.w);
    r.z = saturate(a.y * 2.0) + clamp(b.z, -0.3, 0.6) + sign(a.z) * abs(b.y) + min(a.x, b.x);
    r.w = max(a.w, b.w) + exp(a.x) + log(abs(b.x) + 1.0) + sqrt(abs(a.y)) + sin(b.z) * cos(a.w);
    return r;
}

float4 Vectors(float4 a : TEXCOORD0, float4 b : TEXCOORD1) : COLOR0
{
    float3 n = normalize(b.xyz + float3(0.0, 0.0, 2.0));
    float3 i = normalize(a.xyz - float3(0.0, 0.0, 2.0));
    float3 r = reflect(i, n);
    float3 t = refract(i, n, 0.66);
    float3 c = cross(a.xyz, b.xyz);
    return float4(r + t * 0.5 + c, dot(a, b) + length(a.xyz) + distance(a.xy, b.xy));
}

float4 Matrices(float4 a : TEXCOORD0, float4 b : TEXCOORD1) : COLOR0
{
    float4 p = mul(float4(a.xyz, 1.0), M);
    float3 q = mul((float3x3)M, b.xyz);
    float3x3 T3 = transpose((float3x3)M);
    return float4(p.xyz * 0.25 + mul(q, T3), determinant((float3x3)M) + M._m30 + M[1].y);
}

void shade(float3 n, out float diffuse, inout float4 acc)
{
    float4 l = lit(dot(n, -normalize(LightDir)), saturate(dot(n, float3(0, 0, 1))), Shininess);
    diffuse = l.y;
    acc += l;
}

Pair make_pair(float k) { Pair p; p.a = k; p.b = float3(k, k * k, -k); return p; }

float4 Control(float4 a : TEXCOORD0, float4 b : TEXCOORD1) : COLOR0
{
    if (a.x < -0.8) discard;
    float acc = 0.0;
    int n = (int)(abs(b.x) * 8.0);
    for (int i = 0; i < n; i++) {
        if (i == 3) continue;
        acc += sin(i * b.y);
        if (acc > 1.5) break;
    }
    float d;
    float4 s = 0;
    shade(normalize(a.xyz + float3(0, 0, 1.5)), d, s);
    Pair p = make_pair(a.w);
    float sel = b.z > 0.0 ? p.b.y : p.b.z;
    if (a.y > 0.5)
        return float4(acc, d, sel, 1.0);
    return float4(acc * 0.5, s.z, sel + p.a, 0.0);
}

technique Intrinsics { pass P { PixelShader = compile ps_3_0 Intrinsics(); } }
technique Vectors { pass P { PixelShader = compile ps_3_0 Vectors(); } }
technique Matrices { pass P { PixelShader = compile ps_3_0 Matrices(); } }
technique Control { pass P { PixelShader = compile ps_3_0 Control(); } }
