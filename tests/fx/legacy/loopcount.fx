/* (test fixture: an FX Composer SAS script that repeats a pass with LoopByCount) */
float Script : STANDARDSGLOBAL < string UIWidget = "none"; string ScriptClass = "object";
    string ScriptOrder = "standard"; string ScriptOutput = "color";
    string Script = "Technique=Main;"; > = 0.8;
float4x4 WvpXf : WorldViewProjection;
int nPasses < string UIName = "Passes"; int UIMin = 0; int UIMax = 8; > = 3;
float4 ClearColor = {0, 0, 0, 1};
float ClearDepth = 1.0;
float4 vs(float4 p : POSITION) : POSITION { return mul(p, WvpXf); }
float4 ps() : COLOR { return float4(0.125, 0.0625, 0.25, 1); }
technique Main < string Script =
    "RenderColorTarget0=;"
    "ClearSetColor=ClearColor;"
    "ClearSetDepth=ClearDepth;"
    "Clear=Color;"
    "Clear=Depth;"
    "LoopByCount=nPasses;"
    "Pass=Accum;"
    "LoopEnd=;"; >
{
    pass Accum < string Script = "Draw=Geometry;"; >
    {
        VertexShader = compile vs_2_0 vs();
        PixelShader = compile ps_2_0 ps();
        AlphaBlendEnable = true; SrcBlend = One; DestBlend = One;
        ZEnable = false; CullMode = None;
    }
}
