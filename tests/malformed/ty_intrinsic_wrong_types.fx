texture Tex;
sampler2D Samp = sampler_state { Texture = <Tex>; };
float4 PS() : COLOR {
    return dot(Samp, 1.0);
}
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
