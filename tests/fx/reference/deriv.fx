// Derivatives and texture levels of detail (tests/analysis/test_derivatives.py): one full-screen
// pass whose pixel shader MODE picks what it writes. uv is (x + 0.5) / W at pixel x (at SM3 the
// D3D9 half-pixel rule moves the quad by half a pixel; the vertex shader moves uv back to the centre).
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Main;"; > = 0.8;

#ifndef MODE
#define MODE 0
#endif
#ifndef MIPF
#define MIPF Point
#endif
// ddx_fine/ddy_fine/ddx_coarse/ddy_coarse (MODE 2, 3) exist from shader model 5 only: those
// modes compile the pass at SM5, which has no half-pixel offset (the quad covers the pixels'
// centres as drawn), the others at SM3.
#if MODE == 2 || MODE == 3
#define SM5 1
#define VS_PROFILE vs_5_0
#define PS_PROFILE ps_5_0
#else
#define SM5 0
#define VS_PROFILE vs_3_0
#define PS_PROFILE ps_3_0
#endif

float2 ViewportPixelSize : VIEWPORTPIXELSIZE;
float K = 1.0;                    // uv scale: minification by K where the texture is the viewport's size
float2 Gx = {0.0, 0.0};           // tex2Dgrad's explicit gradients
float2 Gy = {0.0, 0.0};
float Bias = 0.0;                 // tex2Dbias's w
float Level = 0.0;                // tex2Dlod's w

texture MipTex < string ResourceName = "mips.exr"; >;
sampler2D MipSamp = sampler_state { Texture = <MipTex>; AddressU = Wrap; AddressV = Wrap;
    MinFilter = Point; MagFilter = Point; MipFilter = MIPF; };

struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };

VOut QuadVS(float4 pos : POSITION, float2 uv : TEXCOORD0)
{
    VOut o;
    o.pos = pos;
#if SM5
    o.uv = uv;
#else
    o.uv = uv + 0.5 / ViewportPixelSize;
#endif
    return o;
}

float4 MainPS(VOut i) : COLOR
{
    float2 f = i.uv * i.uv;
    float p = i.uv.x * i.uv.y;
#if MODE == 0
    return float4(f, p, 1.0);
#elif MODE == 1
    return float4(ddx(f), ddy(f));
#elif MODE == 2
    return float4(ddx(p), ddy(p), ddx_fine(p), ddy_fine(p));
#elif MODE == 3
    return float4(fwidth(p), ddx_coarse(p), ddy_coarse(p), 1.0);
#elif MODE == 4
    return tex2D(MipSamp, i.uv * K);
#elif MODE == 5
    return tex2Dgrad(MipSamp, i.uv, Gx, Gy);
#elif MODE == 6
    return tex2Dbias(MipSamp, float4(i.uv * K, 0.0, Bias));
#elif MODE == 7
    return tex2Dlod(MipSamp, float4(i.uv, 0.0, Level));
#elif MODE == 9
    // discard the top-left pixel of every quad, then derivatives of a value computed after
    // it: the discarded pixel goes on as a helper lane, so its neighbours' ddx/ddy read it.
    // (q is assigned, not declared, after it: a stopped lane would keep q = 0.)
    float2 px = floor(i.uv * ViewportPixelSize);
    float q = 0.0;
    if (all(frac(px * 0.5) == 0.0))
        discard;
    q = p * p + p;
    return float4(ddx(q), ddy(q), fwidth(q), q);
#else
    // ddx of a texture read: the level changes across the frame (K * uv * uv minifies more
    // to the right and down), and the derivatives see the texels.
    float4 t = tex2D(MipSamp, K * f);
    return float4(t.rg, ddx(t.r) * 8.0, ddy(f.y) * 16.0);
#endif
}

technique Main
{
    pass P
    {
        ZEnable = false; CullMode = None;
        VertexShader = compile VS_PROFILE QuadVS();
        PixelShader = compile PS_PROFILE MainPS();
    }
}
