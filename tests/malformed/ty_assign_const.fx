static const float Gain = 2.0;
float4 PS() : COLOR {
    Gain = 3.0;
    return Gain;
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
