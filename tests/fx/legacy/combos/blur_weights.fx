// A post-process blur as shader libraries wrote them: the kernel a const array bound as a
// compile argument, the sample spacing a preshader (an expression of two parameters D3DX
// computed on the CPU), texel-centre offsets from ViewportPixelSize (Quad.fxh style), a global
// the pixel shader writes (D3D9: a per-pixel copy) and a tolerant script (Clear=Depth0).
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Blur;"; > = 0.8;
float2 ViewportSize : VIEWPORTPIXELSIZE;
float gRadius = 1.0;
float gScale = 2.0;
const float kWeights[5] = {0.0625, 0.25, 0.375, 0.25, 0.0625};
float gTaps = 5;
texture SceneTex : RENDERCOLORTARGET < float2 ViewportRatio = {1, 1}; >;
sampler2D SceneSamp = sampler_state { Texture = <SceneTex>; MinFilter = Point; MagFilter = Point;
    AddressU = Clamp; AddressV = Clamp; };
struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };
VOut QuadVS(float3 p : POSITION, float2 uv : TEXCOORD0)
{
    VOut o;
    o.pos = float4(p, 1);
    o.uv = uv + 0.5 / ViewportSize;          // D3D9: texel centres
    return o;
}
float4 BlurPS(float2 uv : TEXCOORD0, uniform float w[5], uniform float spacing) : COLOR
{
    float3 sum = 0;
    gTaps = 0;
    for (int i = 0; i < 5; i++) {
        float2 o = float2((i - 2) * spacing / ViewportSize.x, 0);
        sum += tex2D(SceneSamp, uv + o).rgb * w[i];
        gTaps += 1;
    }
    return float4(sum * (gTaps / 5), 1);
}
technique Blur < string Script = "RenderColorTarget0=SceneTex; Clear=Depth0; ScriptExternal=color;"
    "RenderColorTarget0=; Pass=H;"; >
{
    pass H < string Script = "Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 QuadVS();
        PixelShader = compile ps_3_0 BlurPS(kWeights, gRadius * gScale * 0.5);
    }
}
