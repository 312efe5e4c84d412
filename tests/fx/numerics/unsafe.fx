// Deliberately unsafe pixel shader: each line makes NaN/Inf from finite inputs.
float4 PS(float4 uv : TEXCOORD0, float3 n : TEXCOORD1) : COLOR0
{
    float3 d = normalize(n);
    float r = 1.0 / uv.x;
    float s = sqrt(uv.y - 2.0);
    float l = log(abs(uv.z));
    return float4(d * r, s + l);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
