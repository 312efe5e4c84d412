// Fixture for tests/test_codes.py: E0425 on a struct member of type void.
struct S
{
    float4 a;
    void b;
};
float4 PS() : COLOR0 { return float4(1, 0, 0, 1); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
