// Fixed-function multitexturing over two procedural textures (D3DX texture shaders), drawn
// on the full-screen quad: stage 0 takes the gradient texture, stage 1 modulates it by the
// tint texture (Modulate2x), the alpha comes from the texture factor. VertexShader = NULL:
// the quad's positions are already in clip space.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Multi;"; > = 0.8;
texture Ramp < string function = "fill_ramp"; int width = 16, height = 16; >;
texture Tint < string function = "fill_tint"; int width = 4, height = 4; >;
float4 fill_ramp(float2 p : POSITION) : COLOR { return float4(p.x, p.y, 1 - p.x, 1); }
float4 fill_tint(float2 p : POSITION) : COLOR { return float4(0.5, 0.25, 0.375, 1); }
technique Multi < string Script = "RenderColorTarget0=; Pass=P0;"; >
{
    pass P0 < string Script = "Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = NULL; PixelShader = NULL;
        Texture[0] = <Ramp>; MinFilter[0] = Linear; MagFilter[0] = Linear;
        AddressU[0] = Clamp; AddressV[0] = Clamp;
        Texture[1] = <Tint>; MinFilter[1] = Point; MagFilter[1] = Point;
        TextureFactor = 0xc0ffffff;
        ColorOp[0] = SelectArg1; ColorArg1[0] = Texture;
        AlphaOp[0] = SelectArg1; AlphaArg1[0] = TFactor;
        ColorOp[1] = Modulate2x; ColorArg1[1] = Texture; ColorArg2[1] = Current;
        AlphaOp[1] = SelectArg1; AlphaArg1[1] = Current;
        ColorOp[2] = Disable;
    }
}
