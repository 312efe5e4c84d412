int Count = 3;
float4 PS() : COLOR { return 1; }
technique T < string Script = "LoopByCount=Count; Pass=P;"; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
