/*
 * Quad.fxh - full-screen quad helpers for post-processing effects, in the style of the
 * NVIDIA Shader Library's include/Quad.fxh (FX Composer 1.8/2.x).
 *
 * Draw=Buffer draws a quad with POSITION in [-1,1] and TEXCOORD0 in [0,1] ((0,0) top-left).
 * D3D9 puts pixel centres at integer window coordinates, so the quad's UV at pixel i is i/W:
 * a texel *edge*. ScreenQuadVS adds half a texel (TexelOffsets = QuadTexelOffset /
 * ViewportPixelSize) so that UV lands on texel centres and a same-size render target is
 * copied 1:1 (see "Directly Mapping Texels to Pixels (Direct3D 9)").
 */
#ifndef _QUAD_FXH
#define _QUAD_FXH

#ifndef QUAD_REAL
#define QUAD_REAL float
#define QUAD_REAL2 float2
#define QUAD_REAL3 float3
#define QUAD_REAL4 float4
#endif

// Viewport size in pixels, set by the host.
QUAD_REAL2 ViewportPixelSize : VIEWPORTPIXELSIZE <
    string UIName = "Screen Size";
    string UIWidget = "None";
>;

// 0.5 for D3D9 texel-to-pixel mapping.
QUAD_REAL QuadTexelOffset <
    string UIName = "Texel Alignment Offset";
    string UIWidget = "None";
> = 0.5;

// A full-size render target (ViewportRatio 1) and a clamped, linear sampler reading it.
#define DECLARE_QUAD_TEX(TexName, SampName, PixFmt) \
texture TexName : RENDERCOLORTARGET < \
    float2 ViewportRatio = {1.0, 1.0}; \
    int MipLevels = 1; \
    string Format = PixFmt; \
    string UIWidget = "None"; \
>; \
sampler2D SampName = sampler_state { \
    Texture = <TexName>; \
    AddressU = Clamp; \
    AddressV = Clamp; \
    MinFilter = Linear; \
    MagFilter = Linear; \
    MipFilter = Point; \
};

// The same, at a fraction of the viewport size (e.g. 0.25 for a quarter-size target).
#define DECLARE_SIZED_QUAD_TEX(TexName, SampName, PixFmt, Multiple) \
texture TexName : RENDERCOLORTARGET < \
    float2 ViewportRatio = {Multiple, Multiple}; \
    int MipLevels = 1; \
    string Format = PixFmt; \
    string UIWidget = "None"; \
>; \
sampler2D SampName = sampler_state { \
    Texture = <TexName>; \
    AddressU = Clamp; \
    AddressV = Clamp; \
    MinFilter = Linear; \
    MagFilter = Linear; \
    MipFilter = Point; \
};

// A depth-stencil target the size of the viewport.
#define DECLARE_QUAD_DEPTH_BUFFER(TexName, PixFmt) \
texture TexName : RENDERDEPTHSTENCILTARGET < \
    float2 ViewportRatio = {1.0, 1.0}; \
    string Format = PixFmt; \
    string UIWidget = "None"; \
>;

struct QuadVertexOutput
{
    QUAD_REAL4 Position : POSITION;
    QUAD_REAL2 UV       : TEXCOORD0;
};

// Full-screen quad drawn into a target the size of the viewport.
QuadVertexOutput ScreenQuadVS(QUAD_REAL3 Position : POSITION, QUAD_REAL3 TexCoord : TEXCOORD0)
{
    QuadVertexOutput OUT;
    QUAD_REAL2 TexelOffsets = QuadTexelOffset / ViewportPixelSize;
    OUT.Position = QUAD_REAL4(Position, 1);
    OUT.UV = TexCoord.xy + TexelOffsets;
    return OUT;
}

// Full-screen quad drawn into a target TargetScale times the viewport (ViewportRatio).
QuadVertexOutput ScaledQuadVS(QUAD_REAL3 Position : POSITION, QUAD_REAL3 TexCoord : TEXCOORD0,
                              uniform QUAD_REAL TargetScale)
{
    QuadVertexOutput OUT;
    QUAD_REAL2 TexelOffsets = QuadTexelOffset / (ViewportPixelSize * TargetScale);
    OUT.Position = QUAD_REAL4(Position, 1);
    OUT.UV = TexCoord.xy + TexelOffsets;
    return OUT;
}

// Copy a texture to the current target.
QUAD_REAL4 TexQuadPS(QuadVertexOutput IN, uniform sampler2D InputSampler) : COLOR
{
    return tex2D(InputSampler, IN.UV);
}

#endif /* _QUAD_FXH */
