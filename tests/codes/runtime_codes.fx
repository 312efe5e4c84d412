// Fixture for tests/test_codes.py: runtime codes E0617, W0604, W0605 and numerics E0561.
// "Fixed" has a pass with no shaders (fixed-function T&L): it cannot run on GL 3.3 core.
// "Good" has a shader pass that also sets LastPixel, a D3D9 state GL has no equivalent for.
float4x4 WorldViewProjection : WORLDVIEWPROJECTION;

float Script : STANDARDSGLOBAL <
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string Script = "Technique=Fixed:Good;";
> = 0.8;

float4 VS(float4 pos : POSITION) : POSITION
{
    return mul(pos, WorldViewProjection);
}

float4 PS() : COLOR0
{
    return float4(0.25, 0.5, 0.75, 1.0);
}

technique Fixed
{
    pass P0
    {
        ZEnable = TRUE;
    }
}

technique Good
{
    pass P0
    {
        LastPixel = FALSE;
        VertexShader = compile vs_3_0 VS();
        PixelShader = compile ps_3_0 PS();
    }
}
