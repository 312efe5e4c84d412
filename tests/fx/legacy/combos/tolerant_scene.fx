// A scene effect as FX Composer loaded it even when its script was out of date: a render
// target and a clear colour that no longer exist, Clear=Depth0, a loop counted by a bool and
// one by an undeclared parameter, a Pass= naming a removed pass, a RenderPort. Each is a
// located warning; what remains draws the tinted ramp.
float Script : STANDARDSGLOBAL < string ScriptClass = "sceneorobject"; string ScriptOrder = "standard";
    string ScriptOutput = "color"; string Script = "Technique=Main;"; > = 0.8;
bool bEnabled = true;
float4 gTint = {0.9, 0.6, 0.3, 1.0};
float gExposure = 0.5;
float4 PS(float2 uv : TEXCOORD0, uniform float exposure) : COLOR
{
    return float4(gTint.rgb * exposure * uv.x, 1);
}
technique Main < string Script = "RenderPort=Left; ClearSetColor=OldClearColour; Clear=Color;"
    "Clear=Depth0; LoopByCount=bEnabled; Pass=Draw; LoopEnd; LoopByCount=NoSuchCount; Pass=Draw;"
    "LoopEnd; Pass=Removed;"; >
{
    pass Draw < string Script = "RenderColorTarget0=OldTarget; Draw=Buffer;"; >
    {
        ZEnable = false; CullMode = None;
        PixelShader = compile ps_2_0 PS(gExposure * 2);
    }
}
