/*********************************************************************NVMH3****
$Revision$

Copyright NVIDIA Corporation 2007
(test fixture written in the style of the NVIDIA Shader Library's post_* effects)

% Desaturate the scene and tint it, as a post-process, with a DirectX9
% technique "Main" and a DirectX10 technique "Main10" side by side.

keywords: DirectX10 image_processing
date: 070301

******************************************************************************/

#ifndef FXCOMPOSER_VERSION	/* for very old versions */
#define FXCOMPOSER_VERSION 180
#endif /* FXCOMPOSER_VERSION */

#include <include\\Quad.fxh>

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=Main?Main10;";
> = 0.8;

// color and depth used for full-screen clears

float4 gClearColor <
    string UIWidget = "Color";
    string UIName = "Background";
> = {0,0,0,0};

float gClearDepth <string UIWidget = "none";> = 1.0;

#define CLEAR_STATE "ClearSetColor=gClearColor;" \
    "ClearSetDepth=gClearDepth;" \
    "Clear=Color;" \
    "Clear=Depth;"

/************* TWEAKABLES **************/

float3 gTintColor <
    string UIName = "Tint";
    string UIWidget = "Color";
> = {1.0f, 0.8f, 0.5f};

float gDesat <
    string UIName = "Desaturation";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.5f;

/************* RENDER TARGETS **************/

DECLARE_QUAD_TEX(gSceneTexture,gSceneSampler,"A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

/************* SHADER **************/

QUAD_REAL4 tintPS(QuadVertexOutput IN,
    uniform sampler2D SceneSampler,
    uniform QUAD_REAL3 TintColor,
    uniform QUAD_REAL Desat
) : COLOR
{
    QUAD_REAL4 texCol = tex2D(SceneSampler, IN.UV);
    QUAD_REAL grey = dot(texCol.rgb, QUAD_REAL3(0.299, 0.587, 0.114));
    QUAD_REAL3 result = lerp(texCol.rgb, grey.xxx, Desat) * TintColor;
    return QUAD_REAL4(result, texCol.a);
}

/************* TECHNIQUES **************/

#if FXCOMPOSER_VERSION >= 180

technique10 Main10 <
    string Script =
    "RenderColorTarget0=gSceneTexture;"
    "RenderDepthStencilTarget=DepthBuffer;"
        CLEAR_STATE
    "ScriptExternal=color;"
    "Pass=PostP0;";
> {
    pass PostP0 <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        SetVertexShader( CompileShader( vs_4_0, ScreenQuadVS2(float2(0.0, 0.0)) ) );
        SetGeometryShader( NULL );
        SetPixelShader( CompileShader( ps_4_0, tintPS(gSceneSampler, gTintColor, gDesat) ) );
        SetRasterizerState(DisableCulling);
        SetDepthStencilState(DepthDisabling, 0);
        SetBlendState(DisableBlend, float4( 0.0f, 0.0f, 0.0f, 0.0f ), 0xFFFFFFFF);
    }
}

#endif /* FXCOMPOSER_VERSION >= 180 */

technique Main <
    string Script =
    "RenderColorTarget0=gSceneTexture;"
    "RenderDepthStencilTarget=DepthBuffer;"
        CLEAR_STATE
    "ScriptExternal=color;"
    "Pass=PostP0;";
> {
    pass PostP0 <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        VertexShader = compile vs_3_0 ScreenQuadVS();
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        PixelShader = compile ps_3_0 tintPS(gSceneSampler, gTintColor, gDesat);
    }
}

/***************************** eof ***/
