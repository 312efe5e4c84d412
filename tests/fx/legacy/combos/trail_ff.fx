// A feedback trail built from fixed-function passes (FX Composer 1.x era): each frame the
// Update pass reads last frame's Prev through texture stage 0 and computes
// prev * TFactor + Constant[1] (Modulate, then Add of the stage constant); Save copies Acc into
// Prev; Show displays it. The targets keep their contents from frame to frame.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Trail;"; > = 0.8;
texture Acc : RENDERCOLORTARGET < float2 Dimensions = {8, 8}; string Format = "A32B32G32R32F"; >;
texture Prev : RENDERCOLORTARGET < float2 Dimensions = {8, 8}; string Format = "A32B32G32R32F"; >;
technique Trail < string Script = "Pass=Update; Pass=Save; Pass=Show;"; >
{
    pass Update < string Script = "RenderColorTarget0=Acc; Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = NULL; PixelShader = NULL;
        Texture[0] = <Prev>; MinFilter[0] = Point; MagFilter[0] = Point;
        TextureFactor = 0x80808080;
        ColorOp[0] = Modulate; ColorArg1[0] = Texture; ColorArg2[0] = TFactor;
        AlphaOp[0] = SelectArg1; AlphaArg1[0] = TFactor;
        Constant[1] = 0x40404040;
        ColorOp[1] = Add; ColorArg1[1] = Current; ColorArg2[1] = Constant;
        AlphaOp[1] = SelectArg1; AlphaArg1[1] = Current;
        ColorOp[2] = Disable;
    }
    pass Save < string Script = "RenderColorTarget0=Prev; Draw=Buffer;"; >
    {
        VertexShader = NULL; PixelShader = NULL;
        Texture[0] = <Acc>; MinFilter[0] = Point; MagFilter[0] = Point;
        ColorOp[0] = SelectArg1; ColorArg1[0] = Texture;
        AlphaOp[0] = SelectArg1; AlphaArg1[0] = Texture;
    }
    pass Show < string Script = "RenderColorTarget0=; Draw=Buffer;"; >
    {
        VertexShader = NULL; PixelShader = NULL;
        Texture[0] = <Acc>; MinFilter[0] = Point; MagFilter[0] = Point;
        ColorOp[0] = SelectArg1; ColorArg1[0] = Texture;
        AlphaOp[0] = SelectArg1; AlphaArg1[0] = Texture;
    }
}
