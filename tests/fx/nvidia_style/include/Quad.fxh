/*********************************************************************NVMH3****
$Revision$

Copyright NVIDIA Corporation 2007
(test fixture in the style of the NVIDIA Shader Library's include/Quad.fxh)

% Header file with lots of useful macros, types, and functions for use
% with textures and render-to-texture effects in both DirectX9 and DirectX10

******************************************************************************/

#ifndef _H_QUAD_
#define _H_QUAD_

#ifndef QUAD_REAL
#define QUAD_REAL float
#define QUAD_REAL2 float2
#define QUAD_REAL3 float3
#define QUAD_REAL4 float4
#define QUAD_REAL3x3 float3x3
#define QUAD_REAL4x3 float4x3
#define QUAD_REAL3x4 float3x4
#define QUAD_REAL4x4 float4x4
#endif /* QUAD_REAL */

#ifndef FXCOMPOSER_VERSION	/* for very old versions */
#define FXCOMPOSER_VERSION 180
#endif /* FXCOMPOSER_VERSION */

// Standard texture declarations: render targets are sized as a ratio of the viewport.
#define DECLARE_QUAD_TEX(TexName,SampName,PixFmt) \
texture TexName : RENDERCOLORTARGET < \
    float2 ViewPortRatio = {1.0,1.0}; \
    int MipLevels = 1; \
    string Format = PixFmt ; \
    string UIWidget = "None"; \
>; \
sampler2D SampName = sampler_state { \
    texture = <TexName>; \
    AddressU = Clamp; \
    AddressV = Clamp; \
    MagFilter = Linear; \
    MinFilter = Linear; \
    MipFilter = Point; };

#define DECLARE_SIZED_QUAD_TEX(TexName,SampName,PixFmt,Multiple) \
texture TexName : RENDERCOLORTARGET < \
    float2 ViewPortRatio = {Multiple,Multiple}; \
    int MipLevels = 1; \
    string Format = PixFmt ; \
    string UIWidget = "None"; \
>; \
sampler2D SampName = sampler_state { \
    texture = <TexName>; \
    AddressU = Clamp; \
    AddressV = Clamp; \
    MagFilter = Linear; \
    MinFilter = Linear; \
    MipFilter = Point; };

#define DECLARE_QUAD_DEPTH_BUFFER(TexName,PixFmt) \
texture TexName : RENDERDEPTHSTENCILTARGET < \
    float2 ViewPortRatio = {1.0,1.0}; \
    string Format = PixFmt; \
    string UIWidget = "None"; \
>;

// Viewport size and the D3D9 half-texel offset.
QUAD_REAL2 QuadScreenSize : VIEWPORTPIXELSIZE <
    string UIName="Screen Size";
    string UIWidget="None";
>;

#if FXCOMPOSER_VERSION < 180
#define NO_TEXEL_OFFSET
#endif

#ifdef NO_TEXEL_OFFSET
#define TEXEL_OFFSET 0.0
#else
#define TEXEL_OFFSET 0.5
#endif

QUAD_REAL QuadTexelOffset <
    string UIName = "Texel Alignment Offset";
    string UIWidget = "None";
> = TEXEL_OFFSET;

struct QuadVertexOutput {
    QUAD_REAL4 Position	: POSITION;
    QUAD_REAL2 UV	: TEXCOORD0;
};

// Vertex shader: the texel offset arrives as an argument, so DX10 (vs_4_0) can pass zero.
QuadVertexOutput ScreenQuadVS2(
    QUAD_REAL3 Position : POSITION,
    QUAD_REAL3 TexCoord : TEXCOORD0,
    uniform QUAD_REAL2 TexelOffsets
) {
    QuadVertexOutput OUT;
    OUT.Position = QUAD_REAL4(Position, 1);
    OUT.UV = QUAD_REAL2(TexCoord.xy + TexelOffsets);
    return OUT;
}

QuadVertexOutput ScreenQuadVS(
    QUAD_REAL3 Position : POSITION,
    QUAD_REAL3 TexCoord : TEXCOORD0
) {
    QuadVertexOutput OUT;
    OUT.Position = QUAD_REAL4(Position, 1);
    OUT.UV = QUAD_REAL2(TexCoord.xy + QuadTexelOffset / QuadScreenSize);
    return OUT;
}

QUAD_REAL4 TexQuadPS(QuadVertexOutput IN, uniform sampler2D InputSampler) : COLOR
{
    return tex2D(InputSampler, IN.UV);
}

// DX10 state objects used by the Main10 techniques.
RasterizerState DisableCulling
{
    CullMode = NONE;
};

DepthStencilState DepthEnabling
{
    DepthEnable = TRUE;
};

DepthStencilState DepthDisabling {
    DepthEnable = FALSE;
    DepthWriteMask = ZERO;
};

BlendState DisableBlend
{
    BlendEnable[0] = FALSE;
};

#endif /* _H_QUAD_ */

/***************************** eof ***/
