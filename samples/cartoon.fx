/*
 * cartoon.fx - cartoon (toon) rendering (seed section 8.2, figures 32, 33 and 34).
 *
 * Figure 34 in three steps, driven by the technique Script:
 * 1. Geometry passes: ToonPass draws the object with quantised lighting into ToonMap;
 *    NormalDepthPass draws its view-space normal (n*0.5+0.5) and linear depth (alpha) into
 *    NormDepthMap.
 * 2. EdgePass (full screen): a difference filter on the normal and depth maps marks edges
 *    (silhouettes from depth jumps, creases from normal jumps) into EdgeMap.
 * 3. CompositePass (full screen): the toon colour with the edges drawn in EdgeColor.
 *
 * Quantisation (figure 33): the diffuse intensity d = saturate(N.L) is mapped to
 *   tone = lerp(ShadowTone, 1, min(floor(d * (Tones + 1)), Tones) / Tones)
 * With Tones = 1 and ShadowTone = 0.7 that is figure 33's mapping: 0.7 below d = 0.5, 1.0 above.
 * With Tones = 3 the thresholds are d = 0.25, 0.5, 0.75 and the levels are 4 steps from
 * ShadowTone to 1. Technique "Phong" is figure 32's left image (plain per-pixel lighting).
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "sceneorobject";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=Toon;";
> = 0.8;

#include "include/Quad.fxh"

// Matrix
float4x4 matW : World < string UIWidget = "None"; >;
float4x4 matWV : WorldView < string UIWidget = "None"; >;
float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;
float4x4 matVI : ViewInverse < string UIWidget = "None"; >;

float3 lightPosition : Position <
    string Object = "PointLight0";
    string Space = "World";
    string UIName = "Light Position";
> = {2.0f, 2.0f, -3.0f};

float3 lightColor : Diffuse <
    string Object = "PointLight0";
    string UIName = "Light Color";
    string UIWidget = "Color";
> = {1.0f, 1.0f, 1.0f};

float3 materialColor : Diffuse <
    string UIName = "Material Color";
    string UIWidget = "Color";
> = {0.9f, 0.5f, 0.1f};

int Tones <
    string UIName = "Tones";
    string UIWidget = "slider";
    int UIMin = 1;
    int UIMax = 8;
    int UIStep = 1;
> = 3;

float ShadowTone <
    string UIName = "Darkest Tone";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.05;
> = 0.7;

float3 EdgeColor <
    string UIName = "Edge Color";
    string UIWidget = "Color";
> = {0.0f, 0.0f, 0.0f};

float NormalThreshold <
    string UIName = "Normal Edge Threshold";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 2.0;
    float UIStep = 0.05;
> = 0.6;

float DepthThreshold <
    string UIName = "Depth Edge Threshold";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.05;

float DepthRange <
    string UIName = "Depth Range (view units)";
    float UIMin = 1.0;
    float UIMax = 100.0;
    float UIStep = 1.0;
> = 10.0;

float4 ClearColor <
    string UIWidget = "color";
    string UIName = "Background";
> = {0.2, 0.2, 0.25, 1.0};

// Background of the normal/depth map: normal (0,0,-1) facing the eye, depth 1 (far).
float4 ClearNormDepth < string UIWidget = "None"; > = {0.5, 0.5, 0.0, 1.0};

float ClearDepth < string UIWidget = "None"; > = 1.0;

DECLARE_QUAD_TEX(ToonMap, ToonSamp, "A8R8G8B8")
DECLARE_QUAD_TEX(NormDepthMap, NormDepthSamp, "A16B16G16R16F")
DECLARE_QUAD_TEX(EdgeMap, EdgeSamp, "A8R8G8B8")
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

struct a2v
{
    float4 position : POSITION;
    float3 normal   : NORMAL;
};

struct v2f
{
    float4 hposition : POSITION;
    float3 normal    : TEXCOORD1;
    float3 lightVec  : TEXCOORD2;
    float3 eyeVec    : TEXCOORD3;
    float  depth     : TEXCOORD4;
};

v2f GeometryVS(a2v IN)
{
    v2f OUT;
    OUT.hposition = mul(IN.position, matWVP);
    float3 worldPosition = mul(IN.position, matW).xyz;
    OUT.normal = mul(IN.normal, (float3x3)matW);            // world space
    OUT.lightVec = lightPosition - worldPosition;
    OUT.eyeVec = matVI[3].xyz - worldPosition;
    OUT.depth = mul(IN.position, matWV).z / DepthRange;     // linear view depth
    return OUT;
}

// Figure 33: quantise the lighting intensity into Tones steps.
float quantize(float d)
{
    float n = (float)Tones;
    float level = min(floor(d * (n + 1.0)), n) / n;
    return lerp(ShadowTone, 1.0, level);
}

float4 ToonPS(v2f IN) : COLOR0
{
    float3 normal = normalize(IN.normal);
    float3 lightVec = normalize(IN.lightVec);
    float diffuseInt = saturate(dot(normal, lightVec));
    float tone = quantize(diffuseInt);
    return float4(materialColor * lightColor * tone, 1.0);
}

float4 PhongPS(v2f IN) : COLOR0
{
    float3 normal = normalize(IN.normal);
    float3 lightVec = normalize(IN.lightVec);
    float3 eyeVec = normalize(IN.eyeVec);
    float diffuseInt = saturate(dot(normal, lightVec));
    float specularInt = pow(saturate(dot(eyeVec, reflect(-lightVec, normal))), 32.0);
    float3 color = materialColor * lightColor * (0.1 + 0.9 * diffuseInt) + 0.5 * specularInt * lightColor;
    return float4(color, 1.0);
}

float4 NormalDepthPS(v2f IN) : COLOR0
{
    float3 normal = normalize(IN.normal);
    return float4(normal * 0.5 + 0.5, saturate(IN.depth));
}

// Differences of the normal and depth maps across the pixel (left-right, up-down).
float4 EdgePS(QuadVertexOutput IN) : COLOR
{
    float2 texel = 1.0 / ViewportPixelSize;
    float4 l = tex2D(NormDepthSamp, IN.UV - float2(texel.x, 0));
    float4 r = tex2D(NormDepthSamp, IN.UV + float2(texel.x, 0));
    float4 u = tex2D(NormDepthSamp, IN.UV - float2(0, texel.y));
    float4 d = tex2D(NormDepthSamp, IN.UV + float2(0, texel.y));
    float3 dnx = (r.xyz - l.xyz) * 2.0;                    // back to [-1,1] units
    float3 dny = (d.xyz - u.xyz) * 2.0;
    float normalEdge = sqrt(dot(dnx, dnx) + dot(dny, dny));
    float depthEdge = abs(r.w - l.w) + abs(d.w - u.w);
    float edge = max(step(NormalThreshold, normalEdge), step(DepthThreshold, depthEdge));
    return float4(edge.xxx, 1.0);
}

float4 CompositePS(QuadVertexOutput IN) : COLOR
{
    float3 toon = tex2D(ToonSamp, IN.UV).rgb;
    float edge = tex2D(EdgeSamp, IN.UV).r;
    return float4(lerp(toon, EdgeColor, edge), 1.0);
}

technique Toon <
    string Script =
        "Pass=ToonPass;"
        "Pass=NormalDepthPass;"
        "Pass=EdgePass;"
        "Pass=CompositePass;";
> {
    pass ToonPass <
        string Script = "RenderColorTarget0=ToonMap;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "ClearSetColor=ClearColor;"
                        "ClearSetDepth=ClearDepth;"
                        "Clear=Color;"
                        "Clear=Depth;"
                        "Draw=Geometry;";
    > {
        ZEnable = true;
        ZWriteEnable = true;
        ZFunc = LessEqual;
        CullMode = None;
        AlphaBlendEnable = false;
        VertexShader = compile vs_2_0 GeometryVS();
        PixelShader = compile ps_2_0 ToonPS();
    }
    pass NormalDepthPass <
        string Script = "RenderColorTarget0=NormDepthMap;"
                        "RenderDepthStencilTarget=DepthBuffer;"
                        "ClearSetColor=ClearNormDepth;"
                        "ClearSetDepth=ClearDepth;"
                        "Clear=Color;"
                        "Clear=Depth;"
                        "Draw=Geometry;";
    > {
        ZEnable = true;
        ZWriteEnable = true;
        ZFunc = LessEqual;
        CullMode = None;
        AlphaBlendEnable = false;
        VertexShader = compile vs_2_0 GeometryVS();
        PixelShader = compile ps_2_0 NormalDepthPS();
    }
    pass EdgePass <
        string Script = "RenderColorTarget0=EdgeMap;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        CullMode = None;
        AlphaBlendEnable = false;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 EdgePS();
    }
    pass CompositePass <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        CullMode = None;
        AlphaBlendEnable = false;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 CompositePS();
    }
}

technique Phong
{
    pass p0
    {
        ZEnable = true;
        ZWriteEnable = true;
        CullMode = None;
        VertexShader = compile vs_2_0 GeometryVS();
        PixelShader = compile ps_2_0 PhongPS();
    }
}
