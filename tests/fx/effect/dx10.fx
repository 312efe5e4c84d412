// D3D10/11 style: state objects, Set*Shader(CompileShader(...)), fxgroup, pack_matrix.
#pragma pack_matrix(row_major)
float4x4 WorldViewProj : WORLDVIEWPROJECTION;
#pragma pack_matrix(column_major)
float4x4 World : WORLD;
column_major float4x4 ViewExplicit;
row_major float3x3 Normals;
float4 Tint = float4(1, 0.5, 0.25, 1);
static const float Scale = 2.0;
const float Bias = 0.5;
static float3 Derived = Tint.rgb * Scale;

cbuffer PerFrame
{
    float Time : TIME;
    float2 Offsets[2] = { {0, 1}, {2, 3} };
};

Texture2D<float4> DiffuseTex < string ResourceName = "diffuse.png"; >;
TextureCube EnvTex;
SamplerState LinearSampler { Filter = MIN_MAG_MIP_LINEAR; AddressU = Wrap; AddressV = D3D10_TEXTURE_ADDRESS_CLAMP; BorderColor = float4(0, 0, 0, 1); };

BlendState AlphaBlend
{
    AlphaToCoverageEnable = FALSE;
    BlendEnable[0] = TRUE;
    SrcBlend = SRC_ALPHA;
    DestBlend = INV_SRC_ALPHA;
    BlendOp = ADD;
    RenderTargetWriteMask[0] = 0x0F;
};
DepthStencilState NoDepth { DepthEnable = FALSE; DepthWriteMask = ZERO; DepthFunc = LESS_EQUAL; };
RasterizerState NoCull { CullMode = NONE; FillMode = SOLID; FrontCounterClockwise = true; };

float4 VS(float4 p : POSITION) : SV_Position { return mul(p, WorldViewProj) * Scale; }
float4 Shade(float2 uv) { return DiffuseTex.Sample(LinearSampler, uv) * Tint; }
float4 PS(float4 p : SV_Position) : SV_Target { return Shade(p.xy) + Time; }
float4 PS2(float4 p : SV_Position) : SV_Target { return float4(Derived, 1) + Bias; }

technique10 Main10
{
    pass
    {
        SetVertexShader(CompileShader(vs_4_0, VS()));
        SetGeometryShader(NULL);
        SetPixelShader(CompileShader(ps_4_0, PS()));
        SetBlendState(AlphaBlend, float4(0, 0, 0, 0), 0xFFFFFFFF);
        SetDepthStencilState(NoDepth, 0);
        SetRasterizerState(NoCull);
    }
}

fxgroup Extra
{
    technique11 Plain
    {
        pass P0
        {
            SetVertexShader(CompileShader(vs_5_0, VS()));
            SetPixelShader(CompileShader(ps_5_0, PS2()));
        }
    }
}

technique11
{
    pass { SetVertexShader(CompileShader(vs_5_0, VS())); SetPixelShader(CompileShader(ps_5_0, PS2())); }
}
