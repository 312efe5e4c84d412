// length of a huge vector: dot(p, p) overflows float32 (line 6); scaled by the largest
// component first it does not (line 8).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float3 p = uv.xyz;
    float bad = length(p);
    float m = max(max(abs(p.x), max(abs(p.y), abs(p.z))), 1e-30);
    float good = m * length(p / m);
    return float4(bad, good, 0, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
