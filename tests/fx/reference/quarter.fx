// Two passes through a quarter-size target (tests/analysis/test_reference.py): Down averages
// 2x2 texels of the input with one bilinear tap at the quarter texel's centre, Up stretches the
// quarter target back over the frame buffer with bilinear filtering.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Main;"; > = 0.8;

texture ScnMap : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A32B32G32R32F"; >;
sampler2D ScnSamp = sampler_state { Texture = <ScnMap>; AddressU = Clamp; AddressV = Clamp;
    MinFilter = Linear; MagFilter = Linear; MipFilter = None; };
texture Quarter : RENDERCOLORTARGET < float2 ViewportRatio = {0.25, 0.25}; string Format = "A32B32G32R32F"; >;
sampler2D QuarterSamp = sampler_state { Texture = <Quarter>; AddressU = Clamp; AddressV = Clamp;
    MinFilter = Linear; MagFilter = Linear; MipFilter = None; };

float2 ViewportPixelSize : VIEWPORTPIXELSIZE;

struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };

VOut QuadVS(float4 pos : POSITION, float2 uv : TEXCOORD0, uniform float scale)
{
    VOut o;
    o.pos = pos;
    // D3D9: the pixel centre is at uv = i / W; half a texel of the target moves it to the centre.
    o.uv = uv + 0.5 / (ViewportPixelSize * scale);
    return o;
}

float4 CopyPS(VOut i) : COLOR { return tex2D(ScnSamp, i.uv); }
float4 UpPS(VOut i) : COLOR { return tex2D(QuarterSamp, i.uv); }

technique Main < string Script = "RenderColorTarget0=ScnMap; ScriptExternal=color;"
                                 "Pass=Down; Pass=Up;"; >
{
    pass Down < string Script = "RenderColorTarget0=Quarter; Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 QuadVS(0.25);
        PixelShader = compile ps_3_0 CopyPS();
    }
    pass Up < string Script = "RenderColorTarget0=; Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 QuadVS(1.0);
        PixelShader = compile ps_3_0 UpPS();
    }
}
