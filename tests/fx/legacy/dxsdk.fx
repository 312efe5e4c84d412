//--------------------------------------------------------------------------------------
// (test fixture in the style of a DirectX SDK sample effect, e.g. BasicHLSL.fx)
// Vertex shader arrays indexed by a uniform, shared parameters, registers, half types.
//--------------------------------------------------------------------------------------

//--------------------------------------------------------------------------------------
// Global variables
//--------------------------------------------------------------------------------------
shared float4x4 g_mWorldViewProjection : WORLDVIEWPROJECTION;  // World * View * Projection matrix
shared float    g_fTime : TIME;                                 // App's time in seconds
float4 g_MaterialDiffuseColor : register(c0) = float4(0.25f, 0.5f, 0.75f, 1.0f);
half4  g_vTint = half4(1.0h, 0.5h, 0.25h, 1.0h);
int    g_nNumLights = 1;
int    iIndex = 0;

texture g_MeshTexture;
sampler MeshTextureSampler =
sampler_state
{
    Texture = <g_MeshTexture>;
    MipFilter = LINEAR;
    MinFilter = LINEAR;
    MagFilter = LINEAR;
    AddressU = Border;
    AddressV = Border;
    BorderColor = 0xFFFF0000;
};

//--------------------------------------------------------------------------------------
// Vertex shader output structure
//--------------------------------------------------------------------------------------
struct VS_OUTPUT
{
    float4 Position   : POSITION;   // vertex position
    float4 Diffuse    : COLOR0;     // vertex diffuse color
    float2 TextureUV  : TEXCOORD0;  // vertex texture coords
};

//--------------------------------------------------------------------------------------
// This shader computes standard transform and lighting
//--------------------------------------------------------------------------------------
VS_OUTPUT RenderSceneVS( float4 vPos : POSITION,
                         float3 vNormal : NORMAL,
                         float2 vTexCoord0 : TEXCOORD0,
                         uniform int nNumLights )
{
    VS_OUTPUT Output;
    Output.Position = mul(vPos, g_mWorldViewProjection);
    if( nNumLights == 1 )
        Output.Diffuse = g_MaterialDiffuseColor;
    else
        Output.Diffuse = float4(1.0f, 1.0f, 1.0f, 1.0f) - g_MaterialDiffuseColor;
    Output.Diffuse.a = 1.0f;
    Output.TextureUV = vTexCoord0;
    return Output;
}

//--------------------------------------------------------------------------------------
// Pixel shader output structure
//--------------------------------------------------------------------------------------
struct PS_OUTPUT
{
    float4 RGBColor : COLOR0;  // Pixel color
};

PS_OUTPUT RenderScenePS( VS_OUTPUT In )
{
    PS_OUTPUT Output;
    half4 tint = g_vTint;
    Output.RGBColor = In.Diffuse * (float4)tint;
    return Output;
}

VertexShader vsArray[2] = { compile vs_2_0 RenderSceneVS(1),
                            compile vs_2_0 RenderSceneVS(2) };

//--------------------------------------------------------------------------------------
// Renders scene
//--------------------------------------------------------------------------------------
technique RenderSceneWithTexture1Light
{
    pass P0
    {
        VertexShader = (vsArray[iIndex]);
        PixelShader  = compile ps_2_0 RenderScenePS();
        CullMode = NONE;
    }
}

technique RenderSceneWithTexture2Light
{
    pass P0
    {
        VertexShader = (vsArray[1]);
        PixelShader  = compile ps_2_0 RenderScenePS();
        CullMode = NONE;
    }
}
