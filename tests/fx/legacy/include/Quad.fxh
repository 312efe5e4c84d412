/* (test fixture header in the style of the NVIDIA Shader Library's include/Quad.fxh) */
#ifndef _H_QUAD_
#define _H_QUAD_

#ifndef QUAD_REAL
#define QUAD_REAL half
#define QUAD_REAL2 half2
#define QUAD_REAL3 half3
#define QUAD_REAL4 half4
#define QUAD_REAL3x3 half3x3
#define QUAD_REAL4x3 half4x3
#define QUAD_REAL3x4 half3x4
#define QUAD_REAL4x4 half4x4
#endif /* QUAD_REAL */

#define DECLARE_QUAD_TEX(TexName,SampName,PixFmt) texture TexName : RENDERCOLORTARGET < \
    float2 ViewportRatio = {1.0,1.0}; \
    int MipLevels = 1; \
    string Format = PixFmt ; \
    string UIWidget = "None"; \
>; \
sampler2D SampName = sampler_state { \
    texture = <TexName>; \
    AddressU = Clamp; \
    AddressV = Clamp; \
    MagFilter = Point; \
    MinFilter = Point; \
    MipFilter = None; };

#define DECLARE_QUAD_DEPTH_BUFFER(TexName,PixFmt) texture TexName : RENDERDEPTHSTENCILTARGET < \
    float2 ViewportRatio = {1.0,1.0}; \
    string Format = PixFmt ; \
    string UIWidget = "None"; \
>;

QUAD_REAL2 QuadScreenSize : VIEWPORTPIXELSIZE <
    string UIName="Screen Size";
    string UIWidget="None";
>;

struct QuadVertexOutput {
    QUAD_REAL4 Position	: POSITION;
    QUAD_REAL2 UV	: TEXCOORD0;
};

QuadVertexOutput ScreenQuadVS(
    QUAD_REAL3 Position : POSITION,
    QUAD_REAL3 TexCoord : TEXCOORD0
) {
    QuadVertexOutput OUT;
    OUT.Position = QUAD_REAL4(Position, 1);
    QUAD_REAL2 off = QUAD_REAL2(QuadTexOffset/(QuadScreenSize.x),QuadTexOffset/(QuadScreenSize.y));
    OUT.UV = QUAD_REAL2(TexCoord.xy+off);
    return OUT;
}

QUAD_REAL4 TexQuadPS(QuadVertexOutput IN,uniform sampler2D InputSampler) : COLOR
{
    QUAD_REAL4 texCol = tex2D(InputSampler, IN.UV);
    return texCol;
}

#endif /* _H_QUAD_ */
