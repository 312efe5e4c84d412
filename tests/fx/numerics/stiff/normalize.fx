// normalize of a near-zero vector: dot(v, v) underflows to 0 in float32 (line 6: Inf/NaN);
// scaled by its largest component first (line 8).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float3 v = uv.xyz * 1e-25;
    float3 bad = normalize(v);
    float m = max(max(abs(v.x), max(abs(v.y), abs(v.z))), 1e-37);
    float3 good = normalize(v / m);
    return float4(bad + good, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
