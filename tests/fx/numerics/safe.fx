// The same shading made safe: guarded normalisation and divisions, clamped domains.
float Eps = 1e-6;

float3 safe_normalize(float3 v)
{
    return v / max(length(v), Eps);
}

float4 PS(float4 uv : TEXCOORD0, float3 n : TEXCOORD1) : COLOR0
{
    float3 d = safe_normalize(n);
    float r = uv.x / max(abs(uv.x) + 1.0, Eps);
    float s = sqrt(max(uv.y, 0.0));
    float l = log(max(abs(uv.z), Eps));
    return float4(d * r, s + l);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
