/*********************************************************************NVMH3****
(test fixture in the style of the NVIDIA Shader Library "post_glow" effects)
% An environment-mapped object drawn into a ViewportRatio target, then
% composited with a brightened copy of itself.
******************************************************************************/

#ifndef FXCOMPOSER_VERSION
#define FXCOMPOSER_VERSION 180
#endif

float QuadTexOffset = 0.5;
#include "include/Quad.fxh"

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "sceneorobject";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=Glow;";
> = 0.8;

float4 ClearColor <string UIWidget = "color"; string UIName = "Background";> = {0,0,0,0};
float ClearDepth <string UIWidget = "none";> = 1.0;

DECLARE_QUAD_TEX(SceneTexture,SceneSampler,"A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer,"D24S8")

float4x4 WorldITXf : WorldInverseTranspose < string UIWidget="None"; >;
float4x4 WvpXf : WorldViewProjection < string UIWidget="None"; >;
float4x4 WorldXf : World < string UIWidget="None"; >;
float4x4 ViewIXf : ViewInverse < string UIWidget="None"; >;

float Glowness <
    string UIName = "Glow Strength";
    string UIWidget = "slider";
    float UIMin = 0.0f; float UIMax = 2.0f; float UIStep = 0.1f;
> = 0.5f;

textureCUBE EnvTexture : ENVIRONMENT <
    string ResourceName = "default_reflection.dds";
    string UIName = "Environment";
    string ResourceType = "Cube";
>;

samplerCUBE EnvSampler = sampler_state {
    Texture = <EnvTexture>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Clamp;
    AddressV = Clamp;
    AddressW = Clamp;
};

struct appdata {
    float3 Position : POSITION;
    float4 Normal : NORMAL;
};

struct envOut {
    float4 HPosition : POSITION;
    float3 WorldNormal : TEXCOORD0;
    float3 WorldView : TEXCOORD1;
};

envOut envVS(appdata IN) {
    envOut OUT = (envOut)0;
    OUT.WorldNormal = mul(IN.Normal, WorldITXf).xyz;
    float4 Po = float4(IN.Position.xyz, 1);
    float3 Pw = mul(Po, WorldXf).xyz;
    OUT.WorldView = normalize(ViewIXf[3].xyz - Pw);
    OUT.HPosition = mul(Po, WvpXf);
    return OUT;
}

float4 envPS(envOut IN) : COLOR {
    float3 Nn = normalize(IN.WorldNormal);
    float3 Vn = normalize(IN.WorldView);
    float3 R = reflect(-Vn, Nn);
    return float4(texCUBE(EnvSampler, R).rgb, 1);
}

QUAD_REAL4 glowPS(QuadVertexOutput IN) : COLOR {
    QUAD_REAL4 c = tex2D(SceneSampler, IN.UV);
    return QUAD_REAL4(c.rgb * (1.0 + Glowness), 1.0);
}

technique Glow <
    string Script =
        "RenderColorTarget0=SceneTexture;"
        "RenderDepthStencilTarget=DepthBuffer;"
        "ClearSetColor=ClearColor;"
        "ClearSetDepth=ClearDepth;"
        "Clear=Color;"
        "Clear=Depth;"
        "Pass=Env;"
        "Pass=Composite;";
> {
    pass Env < string Script = "RenderColorTarget0=SceneTexture; Draw=Geometry;"; > {
        VertexShader = compile vs_2_0 envVS();
        ZEnable = true;
        ZWriteEnable = true;
        CullMode = None;
        PixelShader = compile ps_2_0 envPS();
    }
    pass Composite <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        VertexShader = compile vs_2_0 ScreenQuadVS();
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        PixelShader = compile ps_2_0 glowPS();
    }
}
