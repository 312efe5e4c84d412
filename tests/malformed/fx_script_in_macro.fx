#define SCRIPT "Pass=P;" \
               "Pass=Nope;"
float4 PS() : COLOR { return 1; }
technique T < string Script = SCRIPT; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
