// A post chain over a procedural volume (a D3DX texture shader fills it with its own texel
// coordinates): pass 1 writes one slice of the volume, picked by a preshader (Slice * 2), into
// a render target; pass 2 mixes it with the input image. Technique/pass keywords in lower and
// mixed case, sampler_state spelled in capitals.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Chain;"; > = 0.8;
float Slice = 0.3125;
float2 ViewportSize : VIEWPORTPIXELSIZE;
texture Coords < string function = "fill_coords"; int width = 8, height = 8, depth = 4; >;
sampler3D CoordSamp = SAMPLER_STATE { Texture = <Coords>; MinFilter = Point; MagFilter = Point;
    MipFilter = None; AddressU = Clamp; AddressV = Clamp; AddressW = Clamp; };
texture SceneTex : RENDERCOLORTARGET < float2 ViewportRatio = {1, 1}; >;
sampler2D SceneSamp = sampler_state { Texture = <SceneTex>; MinFilter = Point; MagFilter = Point; };
texture SliceTex : RENDERCOLORTARGET < float2 ViewportRatio = {1, 1}; string Format = "A16B16G16R16F"; >;
sampler2D SliceSamp = sampler_state { Texture = <SliceTex>; MinFilter = Point; MagFilter = Point; };
float4 fill_coords(float3 p : POSITION) : COLOR { return float4(p, 1); }
struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };
VOut QuadVS(float3 p : POSITION, float2 uv : TEXCOORD0)
{
    VOut o;
    o.pos = float4(p, 1);
    o.uv = uv + 0.5 / ViewportSize;          // D3D9: texel centres
    return o;
}
float4 SlicePS(float2 uv : TEXCOORD0, uniform float z) : COLOR { return tex3D(CoordSamp, float3(uv, z)); }
float4 MixPS(float2 uv : TEXCOORD0) : COLOR
{
    return float4(tex2D(SceneSamp, uv).rgb * 0.5 + tex2D(SliceSamp, uv).rgb * 0.5, 1);
}
technique Chain < string Script = "RenderColorTarget0=SceneTex; ScriptExternal=color;"
    "RenderColorTarget0=SliceTex; Pass=Slice; RenderColorTarget0=; Pass=Mix;"; >
{
    PASS Slice < string Script = "Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = COMPILE vs_3_0 QuadVS();
        PixelShader = COMPILE ps_3_0 SlicePS(Slice * 2);
    }
    pass Mix < string Script = "Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 QuadVS();
        PixelShader = compile ps_3_0 MixPS();
    }
}
