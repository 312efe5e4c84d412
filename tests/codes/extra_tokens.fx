// Fixture for tests/test_codes.py: W0105 (tokens after a directive that takes none).
#define FAST 1
#ifdef FAST junk
#endif FAST
float4 PS() : COLOR0 { return float4(1, 0, 0, 1); }
technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
