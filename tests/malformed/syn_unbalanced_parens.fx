float4 Color = {1, 0, 0, 1};
float4 PS() : COLOR {
    return saturate((Color * 2);
}
