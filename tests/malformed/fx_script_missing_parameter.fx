float4 PS() : COLOR { return 1; }
technique T < string Script = "ClearSetColor=ClearColour; Clear=Color; Pass=P;"; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
