float4 PS() : COLOR {
    return;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
