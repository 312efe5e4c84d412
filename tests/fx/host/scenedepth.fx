// A post effect whose scene (ScriptExternal, drawn by the host) is depth-tested by a later
// pass: Over draws white at depth 0.5 where the scene left a depth behind it, then Out
// copies ScnMap to the frame buffer. What Over covers shows where the scene's depth lies.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
                                 string ScriptOutput = "color"; string Script = "Technique=T;"; > = 0.8;
texture ScnMap : RENDERCOLORTARGET < float2 ViewportRatio = {1, 1}; string Format = "A32B32G32R32F"; >;
sampler ScnS = sampler_state { texture = <ScnMap>; MinFilter = Point; MagFilter = Point;
                               AddressU = Clamp; AddressV = Clamp; };
float4 ClearC = {0, 0, 0, 0};
float ClearD = 1.0;
struct V { float4 p : POSITION; float2 uv : TEXCOORD0; };
float2 VP : VIEWPORTPIXELSIZE;
V VS(float4 p : POSITION, float2 uv : TEXCOORD0) { V o; o.p = p; o.uv = uv + 0.5 / VP; return o; }
V MidVS(float4 p : POSITION, float2 uv : TEXCOORD0) { V o; o.p = float4(p.xy, 0.5, 1); o.uv = uv; return o; }
float4 WhitePS(V i) : COLOR { return float4(1, 1, 1, 1); }
float4 CopyPS(V i) : COLOR { return tex2D(ScnS, i.uv); }
technique T < string Script = "RenderColorTarget0=ScnMap; ClearSetColor=ClearC; ClearSetDepth=ClearD;"
                              "Clear=Color; Clear=Depth; ScriptExternal=color; Pass=Over; Pass=Out;"; > {
    pass Over < string Script = "Draw=Buffer;"; > {
        ZEnable = true; ZFunc = Less; ZWriteEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 MidVS(); PixelShader = compile ps_3_0 WhitePS(); }
    pass Out < string Script = "RenderColorTarget0=; Draw=Buffer;"; > {
        ZEnable = false; CullMode = None;
        VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 CopyPS(); }
}
