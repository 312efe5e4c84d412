float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR {
    float4 c = Color * 2
    return c;
}
