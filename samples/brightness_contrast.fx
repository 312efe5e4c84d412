/*
 * brightness_contrast.fx - a radiometric transform as a post-process (seed section 7.1, eq. 7,
 * figure 23):
 *
 *   f = (f - 0.5) * contrast + 0.5        (the line tilts about (0.5, 0.5))
 *   f = f + brightness                    (the line moves up or down)
 *
 * per RGB channel; the A8R8G8B8 frame buffer saturates the result to [0,1].
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=Main;";
> = 0.8;

#include "include/Quad.fxh"

float4 ClearColor <
    string UIWidget = "color";
    string UIName = "Clear (Bg) Color";
> = {0.0, 0.0, 0.0, 1.0};

float ClearDepth < string UIWidget = "None"; > = 1.0;

DECLARE_QUAD_TEX(ScnMap, ScnSamp, "A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

float Brightness <
    string UIName = "Brightness";
    string UIWidget = "slider";
    float UIMin = -1.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.1;

float Contrast <
    string UIName = "Contrast";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 4.0;
    float UIStep = 0.05;
> = 1.5;

float4 BrightnessContrastPS(QuadVertexOutput IN) : COLOR
{
    float4 color = tex2D(ScnSamp, IN.UV);
    color.rgb = (color.rgb - 0.5) * Contrast + 0.5;
    color.rgb = color.rgb + Brightness;
    return color;
}

technique Main <
    string Script =
        "RenderColorTarget0=ScnMap;"
        "RenderDepthStencilTarget=DepthBuffer;"
        "ClearSetColor=ClearColor;"
        "ClearSetDepth=ClearDepth;"
        "Clear=Color;"
        "Clear=Depth;"
        "ScriptExternal=color;"
        "Pass=PostPass;";
> {
    pass PostPass <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 BrightnessContrastPS();
    }
}
