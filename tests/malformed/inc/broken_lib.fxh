// a helper library with a type error on line 3
float3 Desaturate(float3 c) {
    return dot(c, float3(0.3, 0.59, 0.11), 1);
}
