// A DirectX SDK-style fixed-function technique: transforms from parameters, two lights and a
// material, specular, the diffuse material from the vertex colour (D3DMCS_COLOR1), then a
// texture stage adding the specular colour through D3DTA_SPECULAR. No shaders at all.
float4x4 mWorld : WORLD;
float4x4 mView : VIEW;
float4x4 mProj : PROJECTION;
float3 gSunDir = {0.3, -0.4, 1.0};
float4 gLampColor = {0.9, 0.7, 0.4, 1.0};
float gPower = 12.0;

technique Lit
{
    pass P0
    {
        WorldTransform[0] = <mWorld>;
        ViewTransform = (mView);
        ProjectionTransform = <mProj>;
        CullMode = None;
        ZEnable = false;
        Lighting = TRUE;
        NormalizeNormals = TRUE;
        SpecularEnable = TRUE;
        Ambient = 0xff202020;
        DiffuseMaterialSource = Color1;
        MaterialAmbient = {0.5, 0.5, 0.5, 1.0};
        MaterialSpecular = {0.6, 0.6, 0.6, 1.0};
        MaterialEmissive = {0.05, 0.0, 0.1, 0.0};
        MaterialPower = <gPower>;
        LightEnable[0] = TRUE;
        LightType[0] = Directional;
        LightDirection[0] = <gSunDir>;
        LightDiffuse[0] = {0.8, 0.8, 0.8, 1.0};
        LightSpecular[0] = {1.0, 1.0, 1.0, 1.0};
        LightAmbient[0] = {0.1, 0.1, 0.1, 1.0};
        LightEnable[1] = TRUE;
        LightType[1] = Point;
        LightPosition[1] = {0.5, 0.5, -1.0};
        LightDiffuse[1] = <gLampColor>;
        LightSpecular[1] = {0.5, 0.5, 1.0, 1.0};
        LightRange[1] = 100.0;
        LightAttenuation0[1] = 0.5;
        LightAttenuation1[1] = 0.25;
        LightAttenuation2[1] = 0.125;
        LightEnable[2] = TRUE;
        LightType[2] = Spot;
        LightPosition[2] = {-1.0, 0.0, -0.5};
        LightDirection[2] = {1.0, 0.0, 1.0};
        LightDiffuse[2] = {0.0, 0.6, 0.0, 1.0};
        LightRange[2] = 100.0;
        LightAttenuation0[2] = 1.0;
        LightTheta[2] = 0.6;
        LightPhi[2] = 1.4;
        LightFalloff[2] = 2.0;
        ColorOp[0] = SelectArg1;
        ColorArg1[0] = Diffuse;
        AlphaOp[0] = SelectArg1;
        AlphaArg1[0] = Diffuse;
        ColorOp[1] = Disable;
        VertexShader = NULL;
        PixelShader = NULL;
    }
}
