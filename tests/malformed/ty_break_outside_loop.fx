float4 PS() : COLOR {
    float4 c = 1;
    if (c.x > 0)
        break;
    return c;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
