struct Light { float3 dir; float3 color; };
float4 PS() : COLOR {
    Light l;
    l.dir = float3(0, 0, 1);
    l.color = 1;
    return float4(l.colour, 1);
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
