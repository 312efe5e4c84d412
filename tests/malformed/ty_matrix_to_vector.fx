float4x4 World;
float4 PS() : COLOR {
    float4 w = World;
    return w;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
