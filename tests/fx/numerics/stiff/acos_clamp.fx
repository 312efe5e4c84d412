// acos/asin of a dot of unit vectors that rounds to 1 + 2^-23 in float32: unclamped (lines
// 9, 10) they are NaN; with the argument clamped into [-1, 1] (lines 11-16: clamp, saturate,
// min/max with constants) they are the stable form of fxc/analysis/stable_forms.py: not reported.
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float3 a = normalize(uv.xyz);
    float3 b = normalize(uv.xyz * 2);
    float c = dot(a, b);
    float bad = acos(c);
    float bad2 = asin(c);
    float k1 = acos(clamp(c, -1, 1));
    float k2 = asin(clamp(c, -1.0, 1.0));
    float k3 = acos(saturate(c));
    float k4 = asin(saturate(c));
    float k5 = acos(min(max(c, -1), 1));
    float k6 = asin(max(-1.0, min(1.0, c)));
    return float4(bad + bad2, k1 + k2, k3 + k4, k5 + k6);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
