// a*a - b*b cancels for close a, b (line 6); (a-b)*(a+b) is its stable rewrite (line 7).
float4 PS(float4 uv : TEXCOORD0) : COLOR0
{
    float a = uv.x;
    float b = uv.y;
    float bad = a * a - b * b;
    float good = (a - b) * (a + b);
    return float4(bad, good, 0, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
