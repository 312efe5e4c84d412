// Arithmetic only (no transcendental functions): the GPU should be within a few ULP of float64.
float4 K = {2.0, 2.5, 3.0, 1.5};
float Scale = 0.5;

float4 PS(float4 a : TEXCOORD0, float4 b : TEXCOORD1) : COLOR0
{
    float4 c = a * b * Scale + K;
    return c + a / (abs(b) + 1.0);
}

technique T { pass P { PixelShader = compile ps_3_0 PS(); } }
