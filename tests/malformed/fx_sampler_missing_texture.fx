texture Tex;
sampler2D Samp = sampler_state {
    Texture = <Texx>;
};
float4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(Samp, uv); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
