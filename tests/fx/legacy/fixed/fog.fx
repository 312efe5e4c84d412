// Fixed-function fog over an unlit, vertex-coloured surface: FOGMODE and the table/vertex
// choice are set by the test's defines (D3DX effects were often compiled with such macros).
#ifndef FOGMODE
#define FOGMODE Linear
#endif
float4x4 mWorld : WORLD;
float4x4 mView : VIEW;
float4x4 mProj : PROJECTION;
float gFogStart = 1.5;
float gFogEnd = 4.0;
technique Fog
{
    pass P0
    {
        WorldTransform[0] = <mWorld>;
        ViewTransform = <mView>;
        ProjectionTransform = <mProj>;
        CullMode = None;
        ZEnable = false;
        Lighting = FALSE;
        FogEnable = TRUE;
#ifdef TABLE
        FogTableMode = FOGMODE;
#else
        FogVertexMode = FOGMODE;
        FogTableMode = None;
#endif
        FogColor = 0xff3366cc;
        FogStart = <gFogStart>;
        FogEnd = <gFogEnd>;
        FogDensity = 0.35;
        VertexShader = NULL;
        PixelShader = NULL;
    }
}
