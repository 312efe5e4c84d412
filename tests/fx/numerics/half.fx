// fp16 evaluation of half: line 10 overflows (|x| > 256: x*x > 65504), line 11 loses the small
// term (fp16's spacing near 1 is 2^-10, k*e is at most 1e-3); line 12 stays within 1% of
// float32, line 13 is float code (not evaluated in fp16).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    half x = uv.x * 300;
    half k = uv.y;
    half one = 1;
    half e = 0.001;
    half sq = x * x;
    half d = (one + k * e) - one;
    half ok = k * 0.5 + 2;
    float f = (1 + uv.y * 0.001) - 1;
    return float4(sq, d, ok, f);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
