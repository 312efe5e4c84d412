// Fixture for tests/test_codes.py: E0425 (a variable of type void).
float4 PS() : COLOR0
{
    void v;
    return float4(1, 0, 0, 1);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
