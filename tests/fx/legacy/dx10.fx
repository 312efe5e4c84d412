//--------------------------------------------------------------------------------------
// (test fixture in the style of a DirectX 10 SDK sample effect)
//--------------------------------------------------------------------------------------
cbuffer cbPerObject
{
    float4x4 g_mWorldViewProj : WORLDVIEWPROJECTION;
    float4   g_vColor = float4(0.5f, 0.25f, 1.0f, 1.0f);
};

cbuffer cbConstant
{
    float    g_fScale = 0.5f;
};

Texture2D<float4> g_txDiffuse;

SamplerState samLinear
{
    Filter = MIN_MAG_MIP_LINEAR;
    AddressU = Wrap;
    AddressV = Wrap;
};

BlendState NoBlending
{
    AlphaToCoverageEnable = FALSE;
    BlendEnable[0] = FALSE;
};

DepthStencilState EnableDepth
{
    DepthEnable = TRUE;
    DepthWriteMask = ALL;
    DepthFunc = LESS_EQUAL;
};

RasterizerState NoCull
{
    CullMode = NONE;
};

struct VS_INPUT
{
    float4 Pos : POSITION;
    float2 Tex : TEXCOORD0;
};

struct PS_INPUT
{
    float4 Pos : SV_POSITION;
    float2 Tex : TEXCOORD0;
};

PS_INPUT VS( VS_INPUT input )
{
    PS_INPUT output = (PS_INPUT)0;
    output.Pos = mul( input.Pos, g_mWorldViewProj );
    output.Tex = input.Tex;
    return output;
}

float4 PS( PS_INPUT input ) : SV_Target
{
    uint w, h;
    g_txDiffuse.GetDimensions(w, h);
    // texel (0,0) through Load; the size folds into a factor that is 1 for any texture
    float4 t = g_txDiffuse.Load(int3(0, 0, 0));
    float k = (w > 0 && h > 0) ? 1.0f : 0.0f;
    return float4(g_vColor.rgb * g_fScale * k, 1.0f) + 0.0f * t;
}

technique10 Render
{
    pass P0
    {
        SetVertexShader( CompileShader( vs_4_0, VS() ) );
        SetGeometryShader( NULL );
        SetPixelShader( CompileShader( ps_4_0, PS() ) );
        SetBlendState( NoBlending, float4( 0.0f, 0.0f, 0.0f, 0.0f ), 0xFFFFFFFF );
        SetDepthStencilState( EnableDepth, 0 );
        SetRasterizerState( NoCull );
    }
}
