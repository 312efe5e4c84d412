#define A B
#define B A
float4 Color = {1, 0, 0, 1};
A x;
