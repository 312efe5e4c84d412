// DirectX SDK-style layering: an HLSL pass draws the base colour, then a fixed-function pass
// (the HLSL vertex shader kept, PixelShader = NULL, texture stage states) adds the vertex
// colour times the texture factor with additive blending.
float4x4 WVP : WORLDVIEWPROJECTION;
float3 kBase = {0.2, 0.1, 0.05};
struct VOut { float4 pos : POSITION; float4 col : COLOR0; };
VOut VS(float4 p : POSITION) { VOut o; o.pos = mul(p, WVP); o.col = float4(0.5, 0.25, 1.0, 1.0); return o; }
float4 PS() : COLOR { return float4(kBase, 1); }
technique Layered
{
    pass Base
    {
        VertexShader = compile vs_2_0 VS();
        PixelShader = compile ps_2_0 PS();
    }
    pass Glaze
    {
        VertexShader = compile vs_2_0 VS();
        PixelShader = NULL;
        AlphaBlendEnable = true; SrcBlend = One; DestBlend = One; ZFunc = LessEqual;
        TextureFactor = 0xff404040;
        ColorOp[0] = Modulate; ColorArg1[0] = Diffuse; ColorArg2[0] = TFactor;
        AlphaOp[0] = SelectArg1; AlphaArg1[0] = TFactor;
        ColorOp[1] = Disable;
    }
}
