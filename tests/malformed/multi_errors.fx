float Gain = 1
float Scale = 2;
float4 Bad = { 1, 2 @ };
struct S { float a float b; };
float4 PS() : COLOR { return Gain $ 2; }
