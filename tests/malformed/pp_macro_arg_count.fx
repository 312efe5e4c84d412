#define MADD(a, b, c) ((a) * (b) + (c))
float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR { return MADD(Color, 2); }
