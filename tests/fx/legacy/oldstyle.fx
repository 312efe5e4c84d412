//-----------------------------------------------------------------------------
// (test fixture in the style of early DirectX 9 SDK / ATI RenderMonkey exports)
//-----------------------------------------------------------------------------
string XFile = "sphere.x";
string description = "Blinn with out-parameter entry points";
int BCLR = 0xff202080;

#pragma pack_matrix(row_major)

uniform float4x4 matWorldViewProj : WORLDVIEWPROJECTION;
uniform extern float4 vColor : COLOR0 = { 0.8f, 0.6f, .4f, 1.0f };
static const float weights[3] = { 0.25f, 0.5f, 0.25f };
bool bUseWeights < string UIName = "Use weights?"; > = true;
float fAmount : register(c10) = 1e-0f;

texture2D tWhite;
sampler2D sWhite : register(s0) = sampler_state
{
    Texture = <tWhite>;
    MinFilter = Anisotropic;
    MagFilter = Linear;
    MipFilter = Linear;
    MaxAnisotropy = 8;
    AddressU = Wrap; AddressV = Wrap;
};

void mainVS(in float4 inPos : POSITION,
            in float2 inUV : TEXCOORD0,
            out float4 outPos : POSITION,
            out float2 outUV : TEXCOORD0,
            out float4 outColor : COLOR0)
{
    outPos = mul(inPos, matWorldViewProj);
    outUV = inUV;
    outColor = vColor;
}

void mainPS(in float2 uv : texcoord0, in float4 col : color0, out float4 oC0 : color0)
{
    float s = 0;
    [unroll] for (int i = 0; i < 3; i++)
        s += weights[i];
    [branch] if (bUseWeights)
        oC0 = col * s * fAmount;
    else
        oC0 = float4(0, 0, 0, 1);
    clip(oC0.a - 0.5f);
    oC0.a = 1.0f;
}

technique Blinn
<
    string Script = "Pass=p0;";
>
{
    pass p0
    {
        VertexShader = compile vs_1_1 mainVS();
        PixelShader  = compile ps_2_a mainPS();
        AlphaBlendEnable = true;
        SrcBlend = SrcAlpha;
        DestBlend = InvSrcAlpha;
        BlendOp = Add;
        ColorWriteEnable = RED | GREEN | BLUE | ALPHA;
        ZFunc = LessEqual;
        FillMode = Solid;
        CullMode = CCW;
    }
}
