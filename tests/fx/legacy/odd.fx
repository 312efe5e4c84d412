/* (test fixture: odd-but-legal syntax seen in hand-written FX Composer-era effects) */
#ifndef FXCOMPOSER_VERSION
#define FXCOMPOSER_VERSION 180
#endif

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=Technique?Simple:Textured;";
> = 0.8;

string ParamID = "0x003";

float4x4 WvpXf : WorldViewProjection < string UIWidget="None"; >;

#if FXCOMPOSER_VERSION >= 180
float3 FlatColor < string UIWidget = "Color"; > = {0.2f, 0.4f, 0.6f};
#else
float3 FlatColor = {1, 0, 0};
#endif

texture tex < string ResourceName = ""; >;
sampler2D s = sampler_state { Texture = (tex); };

struct Inner {
    float2 uv : TEXCOORD0;
};
struct VOut {
    float4 pos : POSITION;
    Inner inner;
};

VOut vmain(float3 p : POSITION, float2 uv : TEXCOORD0)
{
    VOut o;
    o.pos = mul(float4(p, 1), WvpXf);
    o.inner.uv = uv;
    return o;
}

float4 main(float2 uv : TEXCOORD0) : COLOR
{
    return float4(FlatColor, 1);
}

float4 mainTex(float2 uv : TEXCOORD0) : COLOR
{
    return tex2D(s, uv) * float4(FlatColor, 1);
}

technique Simple
{
    pass
    {
        zenable = false;
        cullmode = none;
        alphablendenable = false;
        VertexShader = compile vs_2_0 vmain();
        PixelShader = compile ps_2_0 main();
    }
}

technique Textured
{
    pass p0
    {
        zenable = true;
        VertexShader = compile vs_2_0 vmain();
        PixelShader = compile ps_2_0 mainTex();
    }
}
