// A MikuMikuEffect object effect: material colours from "Geometry" (the model's material, not
// a light), a CONTROLOBJECT accessory's transparency (Tr) and size (Si), an
// OFFSCREENRENDERTARGET declared for a second view, a shared include written with
// backslashes and angle brackets for another machine, case-insensitive FX keywords.
#include <D:\MMD\Effects\Common\shading.fxh>
float4x4 WorldViewProjMatrix : WORLDVIEWPROJECTION;
float4x4 WorldMatrix : WORLD;
float3 LightDirection : DIRECTION < string Object = "Light"; >;
float4 MaterialDiffuse : DIFFUSE < string Object = "Geometry"; > = {0.6, 0.3, 0.9, 1.0};
float3 MaterialAmbient : AMBIENT < string Object = "Geometry"; > = {0.1, 0.1, 0.1};
float AcsTr : CONTROLOBJECT < string name = "(self)"; string item = "Tr"; > = 0.5;
float AcsSi : CONTROLOBJECT < string name = "(self)"; string item = "Si"; > = 10.0;
texture ReflectRT : OFFSCREENRENDERTARGET < string Description = "reflection"; int Width = 32;
    int Height = 32; float4 ClearColor = {0, 0, 0, 0}; float ClearDepth = 1.0;
    string DefaultEffect = "self = hide; * = main.fx;"; >;
sampler ReflectView = sampler_state { texture = <ReflectRT>; MinFilter = LINEAR; MagFilter = LINEAR; };
struct VS_OUTPUT { float4 Pos : POSITION; float3 Normal : TEXCOORD1; };
VS_OUTPUT Object_VS(float4 Pos : POSITION, float3 Normal : NORMAL)
{
    VS_OUTPUT Out;
    Out.Pos = mul(Pos, WorldViewProjMatrix);
    Out.Normal = normalize(mul(Normal, (float3x3)WorldMatrix));
    return Out;
}
float4 Object_PS(VS_OUTPUT IN, uniform bool useToon) : COLOR0
{
    float ndotl = saturate(dot(normalize(IN.Normal), float3(0, 0, -1)));
    float3 c = MaterialAmbient + MaterialDiffuse.rgb * ndotl;
    if (useToon) c = ToonShade(c, ndotl);
    return float4(c * (AcsSi * 0.1), MaterialDiffuse.a * AcsTr);
}
Technique MainTec < string MMDPass = "object"; bool UseTexture = false; >
{
    Pass DrawObject
    {
        AlphaBlendEnable = FALSE;
        VertexShader = Compile vs_2_0 Object_VS();
        PixelShader = Compile ps_2_0 Object_PS(true);
    }
}
