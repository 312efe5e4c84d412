// Quad.fxh in the style of NVIDIA's FX Composer samples.
#ifndef _QUAD_FXH
#define _QUAD_FXH

#define DECLARE_QUAD_TEX(TexName, SampName, PixFmt) texture TexName : RENDERCOLORTARGET < \
    float2 ViewPortRatio = {1,1}; string Format = PixFmt; >; \
    sampler2D SampName = sampler_state { texture = <TexName>; };

float4 QuadVS(float4 Pos : POSITION) : POSITION { return Pos; }

#endif /* _QUAD_FXH */
