float4 PS() : COLOR { return 1; }
technique T < string Script = "RenderColorTarget0=SceneMap; Pass=P;"; > {
    pass P { PixelShader = compile ps_2_0 PS(); }
}
