texture Tex;
sampler2D Samp = sampler_state { Texture = <Tex>; AdressU = Wrap; };
float4 PS() : COLOR { return 1; }
technique T < string Script = "Pass=P; Pass=Q;"; > {
    pass P {
        ZEnabel = true;
        CullMode = Sideways;
        PixelShader = compile ps_2_0 Missing();
    }
}
