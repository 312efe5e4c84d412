// pow of a value that is 0 in exact arithmetic but rounds to a tiny negative in float32
// (line 7: NaN); clamped to its domain first (line 8).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float3 n = normalize(uv.xyz);
    float d = 1 - dot(n, n);
    float bad = pow(d, 2.5);
    float good = pow(max(d, 0), 2.5);
    return float4(bad, good, 0, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
