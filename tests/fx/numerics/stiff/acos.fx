// acos/asin of a dot of unit vectors that rounds to 1 + 2^-23 in float32 (NaN: lines 9, 10).
// Clamped (lines 11, 12) they are the stable form (not reported: the rounding that brought c
// past 1 is upstream); the angle from atan2 (line 13) is accurate for every angle.
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float3 a = normalize(uv.xyz);
    float3 b = normalize(uv.xyz * 2);
    float c = dot(a, b);
    float bad = acos(c);
    float bad2 = asin(c);
    float clamped = acos(clamp(c, -1, 1));
    float clamped2 = asin(clamp(c, -1, 1));
    float good = 2 * atan2(length(a - b), length(a + b));
    return float4(bad + bad2, clamped, clamped2, good);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
