// A naive running sum (error grows with the iteration count) and the same sum compensated
// (Kahan: the error stays at the rounding of the terms), over a uniform trip count.
int Steps = 256;

float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float naive = 0;
    for (int i = 0; i < Steps; i++) {
        naive += uv.x / (i + 1);
    }
    float sum = 0;
    float c = 0;
    for (int j = 0; j < Steps; j++) {
        float y = uv.x / (j + 1) - c;
        float t = sum + y;
        c = (t - sum) - y;
        sum = t;
    }
    return float4(naive, sum, 0, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
