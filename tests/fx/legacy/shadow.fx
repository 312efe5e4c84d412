/*********************************************************************NVMH3****
(test fixture in the style of the NVIDIA Shader Library "shadowSpot" effects)
% Render depth from the light into a R32F target, then read it back.
******************************************************************************/

#ifndef FXCOMPOSER_VERSION
#define FXCOMPOSER_VERSION 180
#endif

#define SHADOW_SIZE 64

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "sceneorobject";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=Technique?Shadowed:Unshadowed;";
> = 0.8;

float4 ClearColor <
    string UIWidget = "color";
    string UIName = "Background";
> = {0.0, 0.0, 0.0, 1.0};

float ClearDepth <string UIWidget = "none";> = 1.0;

float4 ShadowClearColor <
    string UIWidget = "none";
> = {1, 1, 1, 0.0};

texture ShadMap : RENDERCOLORTARGET <
    float2 Dimensions = {SHADOW_SIZE, SHADOW_SIZE};
    string Format = "R32F";
    string UIWidget = "None";
>;
sampler ShadSampler = sampler_state {
    texture = <ShadMap>;
    AddressU = CLAMP;
    AddressV = CLAMP;
    MipFilter = NONE;
    MinFilter = POINT;
    MagFilter = POINT;
};

texture ShadDepthTarget : RENDERDEPTHSTENCILTARGET <
    float2 Dimensions = {SHADOW_SIZE, SHADOW_SIZE};
    string Format = "D24S8";
    string UIWidget = "None";
>;

float4x4 WorldXf : World < string UIWidget="None"; >;
float4x4 WvpXf : WorldViewProjection < string UIWidget="None"; >;

float DepthScale <
    string UIName = "Depth scale";
    string UIWidget = "slider";
    float UIMin = 0.0; float UIMax = 1.0; float UIStep = 0.01;
> = 0.25;

float3 LitColor <string UIWidget = "Color";> = {1.0, 0.5, 0.25};

struct ShadowAppData {
    float3 Position : POSITION;
};

struct ShadowVertexOutput {
    float4 HPosition : POSITION;
    float4 LP : TEXCOORD0;
};

ShadowVertexOutput shadVS(ShadowAppData IN, uniform float4x4 ShadowViewProjXf)
{
    ShadowVertexOutput OUT = (ShadowVertexOutput)0;
    float4 Po = float4(IN.Position.xyz, (float)1.0);
    float4 Pl = mul(Po, ShadowViewProjXf);
    OUT.HPosition = Pl;
    OUT.LP = Pl;
    return OUT;
}

float4 shadPS(ShadowVertexOutput IN) : COLOR
{
    // "depth" written as colour: the z/w of the projected point, scaled
    return float4(DepthScale.xxx, 1);
}

float4 useShadPS(ShadowVertexOutput IN) : COLOR
{
    float2 uv = float2(0.5, 0.5);
    float stored = tex2D(ShadSampler, uv).x;
    return float4(LitColor * stored, 1);
}

float4 unshadPS(ShadowVertexOutput IN) : COLOR
{
    return float4(LitColor, 1);
}

technique Shadowed <
    string Script = "Pass=MakeShadow;"
                    "Pass=UseShadow;";
> {
    pass MakeShadow <
        string Script = "RenderColorTarget0=ShadMap;"
                        "RenderDepthStencilTarget=ShadDepthTarget;"
                        "RenderPort=SpotLight0;"
                        "ClearSetColor=ShadowClearColor;"
                        "ClearSetDepth=ClearDepth;"
                        "Clear=Color;"
                        "Clear=Depth;"
                        "Draw=geometry;";
    > {
        VertexShader = compile vs_3_0 shadVS(WvpXf);
        ZEnable = true;
        ZWriteEnable = true;
        ZFunc = LessEqual;
        CullMode = None;
        PixelShader = compile ps_3_0 shadPS();
    }
    pass UseShadow <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "RenderPort=;"
                        "ClearSetColor=ClearColor;"
                        "ClearSetDepth=ClearDepth;"
                        "Clear=Color;"
                        "Clear=Depth;"
                        "Draw=geometry;";
    > {
        VertexShader = compile vs_3_0 shadVS(WvpXf);
        ZEnable = true;
        ZWriteEnable = true;
        ZFunc = LessEqual;
        CullMode = None;
        PixelShader = compile ps_3_0 useShadPS();
    }
}

technique Unshadowed <
    string Script = "Pass=p0;";
> {
    pass p0 <
        string Script = "Draw=geometry;";
    > {
        VertexShader = compile vs_3_0 shadVS(WvpXf);
        ZEnable = true;
        ZWriteEnable = true;
        CullMode = None;
        PixelShader = compile ps_3_0 unshadPS();
    }
}
