/*
 * greyscale.fx - grey levels from HSV and YIQ (seed section 7.1, equations 8 and 9, figure 26).
 *
 *   HSV_Max:   grey = V = max(r, g, b)
 *   HSV_Mean:  grey = (r + g + b) / 3
 *   YIQ:       [Y I Q] = RGBtoYIQ [R G B]; I and Q are scaled by IQScale (0 = grey) and the
 *              result goes back to RGB with YIQtoRGB, so IQScale = 0 gives R = G = B = Y.
 *
 * The grey level is finally multiplied by TintColor ("combinar uma cor a intensidade
 * calculada"); white leaves it grey.
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=YIQ;";
> = 0.8;

#include "include/Quad.fxh"

float4 ClearColor <
    string UIWidget = "color";
    string UIName = "Clear (Bg) Color";
> = {0.0, 0.0, 0.0, 1.0};

float ClearDepth < string UIWidget = "None"; > = 1.0;

DECLARE_QUAD_TEX(ScnMap, ScnSamp, "A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

float3 TintColor <
    string UIName = "Tint";
    string UIWidget = "Color";
> = {1.0, 1.0, 1.0};

float IQScale <
    string UIName = "Colour (I, Q) kept";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.0;

// Equation 9 (rows as printed: Y, I, Q).
static const float3x3 RGBtoYIQ = {
    0.299,     0.587,     0.114,
    0.595716, -0.274453, -0.321263,
    0.211456, -0.522591,  0.311135
};

static const float3x3 YIQtoRGB = {
    1.0,  0.9563,  0.6210,
    1.0, -0.2721, -0.6474,
    1.0, -1.1070,  1.7046
};

float4 HSVMaxPS(QuadVertexOutput IN) : COLOR
{
    float4 color = tex2D(ScnSamp, IN.UV);
    float grey = max(color.r, max(color.g, color.b));
    return float4(grey * TintColor, color.a);
}

float4 HSVMeanPS(QuadVertexOutput IN) : COLOR
{
    float4 color = tex2D(ScnSamp, IN.UV);
    float grey = (color.r + color.g + color.b) / 3.0;
    return float4(grey * TintColor, color.a);
}

float4 YIQPS(QuadVertexOutput IN) : COLOR
{
    float4 color = tex2D(ScnSamp, IN.UV);
    float3 yiq = mul(RGBtoYIQ, color.rgb);     // column vector: M * [R G B]
    yiq.yz *= IQScale;
    float3 rgb = mul(YIQtoRGB, yiq);
    return float4(rgb * TintColor, color.a);
}

#define GREY_TECHNIQUE(Name, PS) \
technique Name < \
    string Script = \
        "RenderColorTarget0=ScnMap;" \
        "RenderDepthStencilTarget=DepthBuffer;" \
        "ClearSetColor=ClearColor;" \
        "ClearSetDepth=ClearDepth;" \
        "Clear=Color;" \
        "Clear=Depth;" \
        "ScriptExternal=color;" \
        "Pass=PostPass;"; \
> { \
    pass PostPass < \
        string Script = "RenderColorTarget0=;" \
                        "RenderDepthStencilTarget=;" \
                        "Draw=Buffer;"; \
    > { \
        ZEnable = false; \
        ZWriteEnable = false; \
        AlphaBlendEnable = false; \
        CullMode = None; \
        VertexShader = compile vs_2_0 ScreenQuadVS(); \
        PixelShader = compile ps_2_0 PS(); \
    } \
}

GREY_TECHNIQUE(HSV_Max, HSVMaxPS)
GREY_TECHNIQUE(HSV_Mean, HSVMeanPS)
GREY_TECHNIQUE(YIQ, YIQPS)
