/*
 * blur.fx - separable blur as a post-process (seed sections 7 and 7.2.1, figures 29 and 30).
 *
 * The scene (ScriptExternal=color) is rendered into ScnMap; Blur_Horz filters it along x into
 * texture1, Blur_Vert filters that along y, and BlendPass writes the result to the frame buffer.
 * A 7-tap kernel applied along x then along y equals the 2-D filter of the outer product of the
 * weights (figure 29: O(n) taps per pixel instead of O(n^2)).
 *
 * Technique "Main" is the seed listing: one horizontal and one vertical pass.
 * Technique "Repeat" is figure 30: the two passes run Passes times (LoopByCount), each round
 * reading the previous round's result (Blur_Vert writes back into ScnMap), so the blur widens
 * without more taps per pass.
 *
 * Samples land on texel centres (Quad.fxh adds the D3D9 half-texel offset), so with
 * BlurWidth = 1 each tap reads exactly one texel; edges clamp.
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
DECLARE_QUAD_TEX(texture1, Samp1, "A8R8G8B8")
DECLARE_QUAD_TEX(texture2, Samp2, "A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

float BlurWidth <
    string UIName = "Blur Width (texels)";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 4.0;
    float UIStep = 0.25;
> = 1.0;

int Passes <
    string UIName = "Repetitions";
    string UIWidget = "slider";
    int UIMin = 1;
    int UIMax = 8;
    int UIStep = 1;
> = 3;

// 7-tap binomial-like weights (sum = 1), offsets -3..3 texels.
static const float weights[7] = {0.05f, 0.1f, 0.2f, 0.3f, 0.2f, 0.1f, 0.05f};

// One direction of the separable filter: Dir = (1,0) horizontal, (0,1) vertical.
float4 BlurPS(QuadVertexOutput IN, uniform sampler2D Src, uniform float2 Dir) : COLOR
{
    float2 texelStep = BlurWidth * Dir / ViewportPixelSize;
    float4 sum = 0;
    for (int i = 0; i < 7; i++) {
        sum += weights[i] * tex2D(Src, IN.UV + (i - 3) * texelStep);
    }
    return sum;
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
        "Pass=Blur_Horz;"
        "Pass=Blur_Vert;"
        "Pass=BlendPass;";
> {
    pass Blur_Horz <
        string Script = "RenderColorTarget=texture1;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 BlurPS(ScnSamp, float2(1.0, 0.0));
    }
    pass Blur_Vert <
        string Script = "RenderColorTarget=texture2;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 BlurPS(Samp1, float2(0.0, 1.0));
    }
    pass BlendPass <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 TexQuadPS(Samp2);
    }
}

technique Repeat <
    string Script =
        "RenderColorTarget0=ScnMap;"
        "RenderDepthStencilTarget=DepthBuffer;"
        "ClearSetColor=ClearColor;"
        "ClearSetDepth=ClearDepth;"
        "Clear=Color;"
        "Clear=Depth;"
        "ScriptExternal=color;"
        "LoopByCount=Passes;"
            "Pass=Blur_Horz;"
            "Pass=Blur_Vert;"
        "LoopEnd;"
        "Pass=BlendPass;";
> {
    pass Blur_Horz <
        string Script = "RenderColorTarget0=texture1;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 BlurPS(ScnSamp, float2(1.0, 0.0));
    }
    pass Blur_Vert <
        string Script = "RenderColorTarget0=ScnMap;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 BlurPS(Samp1, float2(0.0, 1.0));
    }
    pass BlendPass <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 TexQuadPS(ScnSamp);
    }
}
