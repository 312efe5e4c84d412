/* (test fixture in the style of NVIDIA post_* effects: a half-size ViewportRatio target
   between ScriptExternal=color and the frame, point-sampled through Quad.fxh) */
float Script : STANDARDSGLOBAL < string UIWidget = "none"; string ScriptClass = "scene";
    string ScriptOrder = "postprocess"; string ScriptOutput = "color";
    string Script = "Technique=Main;"; > = 0.8;
float QuadTexOffset = 0.5;
#include "include/Quad.fxh"
float4 ClearColor = {0,0,0,0};
float ClearDepth = 1;
texture SceneTexture : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "X8R8G8B8"; >;
sampler2D SceneSampler = sampler_state { texture = <SceneTexture>; AddressU = Clamp; AddressV = Clamp;
    MagFilter = Point; MinFilter = Point; MipFilter = None; };
texture HalfTex : RENDERCOLORTARGET < float2 ViewportRatio = {0.5, 0.5}; string Format = "A8R8G8B8"; >;
sampler2D HalfSampler = sampler_state { texture = <HalfTex>; AddressU = Clamp; AddressV = Clamp;
    MagFilter = Point; MinFilter = Point; MipFilter = None; };
texture DepthBuffer : RENDERDEPTHSTENCILTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "D24S8"; >;
float4 downPS(QuadVertexOutput IN) : COLOR { return tex2D(SceneSampler, IN.UV); }
float4 upPS(QuadVertexOutput IN) : COLOR { return float4(1 - tex2D(HalfSampler, IN.UV).rgb, 1); }
technique Main < string Script =
    "RenderColorTarget0=SceneTexture;"
    "RenderDepthStencilTarget=DepthBuffer;"
    "ClearSetColor=ClearColor;" "ClearSetDepth=ClearDepth;" "Clear=Color;" "Clear=Depth;"
    "ScriptExternal=color;"
    "Pass=Down;" "Pass=Up;"; >
{
    pass Down < string Script = "RenderColorTarget0=HalfTex; Draw=Buffer;"; >
    { VertexShader = compile vs_2_0 ScreenQuadVS(); ZEnable = false;
      PixelShader = compile ps_2_0 downPS(); }
    pass Up < string Script = "RenderColorTarget0=; RenderDepthStencilTarget=; Draw=Buffer;"; >
    { VertexShader = compile vs_2_0 ScreenQuadVS(); ZEnable = false;
      PixelShader = compile ps_2_0 upPS(); }
}
