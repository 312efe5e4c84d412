float4 C = {1, 0, 0, 1}
float Scale = 2;
float4 Bad = { 1, 2 @ };
