// An effect as D3D8-era tools wrote them: FX keywords in capitals, an assembly-shader technique
// first (fxc cannot run it: W0580, the technique is invalid) and a fixed-function fallback the
// global script picks next, lit by a directional light along the view direction.
float Script : STANDARDSGLOBAL < string ScriptClass = "object"; string Script = "Technique=Asm?Fixed;"; > = 0.8;
float4x4 matWorld : WORLD;
float4x4 matView : VIEW;
float4x4 matProj : PROJECTION;
float4 gMaterial = {0.6, 0.4, 0.2, 1.0};
TECHNIQUE Asm
{
    PASS P0
    {
        VertexShaderConstant[0] = <matWorld>;
        VERTEXSHADER = asm { vs_1_1
            dcl_position v0
            m4x4 oPos, v0, c0   ; transform
        };
        PIXELSHADER = asm { ps_1_1
            mov r0, c0          ; flat colour
        };
    }
}
TECHNIQUE Fixed
{
    PASS P0
    {
        WORLDTRANSFORM[0] = <matWorld>;
        VIEWTRANSFORM = <matView>;
        PROJECTIONTRANSFORM = <matProj>;
        LIGHTING = TRUE;
        AMBIENT = 0xff333333;
        MATERIALDIFFUSE = <gMaterial>;
        MATERIALAMBIENT = {1.0, 1.0, 1.0, 1.0};
        LIGHTENABLE[0] = TRUE;
        LIGHTTYPE[0] = DIRECTIONAL;
        LIGHTDIRECTION[0] = {0.0, 0.0, 1.0};
        LIGHTDIFFUSE[0] = {1.0, 1.0, 1.0, 1.0};
        COLOROP[0] = SELECTARG1;
        COLORARG1[0] = DIFFUSE;
        ALPHAOP[0] = SELECTARG1;
        ALPHAARG1[0] = DIFFUSE;
        VERTEXSHADER = NULL;
        PIXELSHADER = NULL;
    }
}
