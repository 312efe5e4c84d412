/*
 * bloom.fx - bloom as a post-process (seed section 8.1, figures 22 and 31).
 *
 * 1. BrightPass: a threshold on the scene's luminance Y, written to a target 1/4 of the frame
 *    buffer size (ViewportRatio 0.25): bright = c * saturate((Y - BloomThreshold) / (1 - BloomThreshold)).
 *    Each quarter-size texel samples the scene between four full-size texels (a 2x2 box
 *    filter through bilinear filtering).
 * 2. BlurH / BlurV: the 7-tap separable blur of blur.fx on the quarter-size targets.
 * 3. Composite: SceneIntensity * scene + BloomIntensity * blurred bright parts (the quarter-size
 *    map is magnified with bilinear filtering), written to the frame buffer.
 *
 * Two macros make the cost/accuracy trade-off explicit (`fxc tradeoff`; their defaults are the
 * seed's values): BLOOM_SCALE, the bloom targets' size as a fraction of the frame buffer (0.25),
 * and BLOOM_TAPS, the blur's taps (7; 5 and 3 keep the middle of the kernel, renormalised).
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=Bloom;";
> = 0.8;

#include "include/Quad.fxh"

float4 ClearColor <
    string UIWidget = "color";
    string UIName = "Clear (Bg) Color";
> = {0.0, 0.0, 0.0, 1.0};

float ClearDepth < string UIWidget = "None"; > = 1.0;

DECLARE_QUAD_TEX(ScnMap, ScnSamp, "A8R8G8B8")
#ifndef BLOOM_SCALE
#define BLOOM_SCALE 0.25
#endif
#ifndef BLOOM_TAPS
#define BLOOM_TAPS 7
#endif

DECLARE_SIZED_QUAD_TEX(BloomMap1, Bloom1Samp, "A8R8G8B8", BLOOM_SCALE)
DECLARE_SIZED_QUAD_TEX(BloomMap2, Bloom2Samp, "A8R8G8B8", BLOOM_SCALE)
DECLARE_QUAD_DEPTH_BUFFER(DepthBuffer, "D24S8")

float BloomThreshold <
    string UIName = "Bright Threshold";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 0.99;
    float UIStep = 0.01;
> = 0.7;

float BloomIntensity <
    string UIName = "Bloom Intensity";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 4.0;
    float UIStep = 0.05;
> = 1.0;

float SceneIntensity <
    string UIName = "Scene Intensity";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 2.0;
    float UIStep = 0.05;
> = 0.8;

#if BLOOM_TAPS == 7
static const float weights[7] = {0.05f, 0.1f, 0.2f, 0.3f, 0.2f, 0.1f, 0.05f};
#elif BLOOM_TAPS == 5
static const float weights[5] = {0.1f / 0.9f, 0.2f / 0.9f, 0.3f / 0.9f, 0.2f / 0.9f, 0.1f / 0.9f};
#elif BLOOM_TAPS == 3
static const float weights[3] = {0.2f / 0.7f, 0.3f / 0.7f, 0.2f / 0.7f};
#else
#error BLOOM_TAPS must be 3, 5 or 7
#endif

// Threshold on the luminance (the Y of YIQ), so that only bright spots bloom, not every
// saturated colour; the colour of the bright spot is kept.
float4 BrightPassPS(QuadVertexOutput IN) : COLOR
{
    float3 c = tex2D(ScnSamp, IN.UV).rgb;
    float luminance = dot(c, float3(0.299, 0.587, 0.114));
    float3 bright = c * saturate((luminance - BloomThreshold) / (1.0 - BloomThreshold));
    return float4(bright, 1.0);
}

// Dir is one texel of the quarter-size target along x or y.
float4 BloomBlurPS(QuadVertexOutput IN, uniform sampler2D Src, uniform float2 Dir) : COLOR
{
    float2 texelStep = Dir / (ViewportPixelSize * BLOOM_SCALE);
    float4 sum = 0;
    for (int i = 0; i < BLOOM_TAPS; i++) {
        sum += weights[i] * tex2D(Src, IN.UV + (i - BLOOM_TAPS / 2) * texelStep);
    }
    return sum;
}

float4 CompositePS(QuadVertexOutput IN) : COLOR
{
    float4 scene = tex2D(ScnSamp, IN.UV);
    float3 bloom = tex2D(Bloom1Samp, IN.UV).rgb;
    return float4(SceneIntensity * scene.rgb + BloomIntensity * bloom, scene.a);
}

technique Bloom <
    string Script =
        "RenderColorTarget0=ScnMap;"
        "RenderDepthStencilTarget=DepthBuffer;"
        "ClearSetColor=ClearColor;"
        "ClearSetDepth=ClearDepth;"
        "Clear=Color;"
        "Clear=Depth;"
        "ScriptExternal=color;"
        "Pass=BrightPass;"
        "Pass=BlurH;"
        "Pass=BlurV;"
        "Pass=Composite;";
> {
    pass BrightPass <
        string Script = "RenderColorTarget0=BloomMap1;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScaledQuadVS(BLOOM_SCALE);
        PixelShader = compile ps_2_0 BrightPassPS();
    }
    pass BlurH <
        string Script = "RenderColorTarget0=BloomMap2;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScaledQuadVS(BLOOM_SCALE);
        PixelShader = compile ps_2_0 BloomBlurPS(Bloom1Samp, float2(1.0, 0.0));
    }
    pass BlurV <
        string Script = "RenderColorTarget0=BloomMap1;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScaledQuadVS(BLOOM_SCALE);
        PixelShader = compile ps_2_0 BloomBlurPS(Bloom2Samp, float2(0.0, 1.0));
    }
    pass Composite <
        string Script = "RenderColorTarget0=;"
                        "RenderDepthStencilTarget=;"
                        "Draw=Buffer;";
    > {
        ZEnable = false;
        ZWriteEnable = false;
        AlphaBlendEnable = false;
        CullMode = None;
        VertexShader = compile vs_2_0 ScreenQuadVS();
        PixelShader = compile ps_2_0 CompositePS();
    }
}
