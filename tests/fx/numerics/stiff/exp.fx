// exp/exp2 overflow float32 for arguments above 88.7 / 128 (lines 7, 8); the arguments
// clamped (lines 9, 10).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float x = uv.x * 100;
    float y = uv.y * 200;
    float bad = exp(x);
    float bad2 = exp2(y);
    float good = exp(min(x, 88));
    float good2 = exp2(min(y, 127));
    return float4(bad, bad2, good, good2);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
