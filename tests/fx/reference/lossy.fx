// A planted precision loss in the second of three passes (tests/analysis/test_reference.py):
// Copy is exact, Lossy computes sqrt(x*x + Big*Big) - Big (= x*x / (2 Big) to first order;
// float32 has a step of 1 at Big*Big = 9e6, so it cancels to 0 or a step of sqrt near 3000,
// 2.4e-4), Show copies the result out. All targets are float32: only arithmetic differs.
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Main;"; > = 0.8;

texture A : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A32B32G32R32F"; >;
sampler2D ASamp = sampler_state { Texture = <A>; AddressU = Clamp; AddressV = Clamp; };
texture B : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A32B32G32R32F"; >;
sampler2D BSamp = sampler_state { Texture = <B>; AddressU = Clamp; AddressV = Clamp; };
texture C : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A32B32G32R32F"; >;
sampler2D CSamp = sampler_state { Texture = <C>; AddressU = Clamp; AddressV = Clamp; };

float Big = 3000.0;
float2 ViewportPixelSize : VIEWPORTPIXELSIZE;

struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };
VOut QuadVS(float4 pos : POSITION, float2 uv : TEXCOORD0)
{
    VOut o;
    o.pos = pos;
    o.uv = uv + 0.5 / ViewportPixelSize;
    return o;
}

float4 CopyPS(VOut i) : COLOR { return tex2D(ASamp, i.uv); }
float4 LossyPS(VOut i) : COLOR
{
    float4 x = tex2D(BSamp, i.uv);
    return float4(sqrt(x.rgb * x.rgb + Big * Big) - Big, x.a);
}
float4 ShowPS(VOut i) : COLOR { return tex2D(CSamp, i.uv); }

technique Main < string Script = "RenderColorTarget0=A; ScriptExternal=color;"
                                 "Pass=Copy; Pass=Lossy; Pass=Show;"; >
{
    pass Copy < string Script = "RenderColorTarget0=B; Draw=Buffer;"; >
    { ZEnable = false; VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 CopyPS(); }
    pass Lossy < string Script = "RenderColorTarget0=C; Draw=Buffer;"; >
    { ZEnable = false; VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 LossyPS(); }
    pass Show < string Script = "RenderColorTarget0=; Draw=Buffer;"; >
    { ZEnable = false; VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 ShowPS(); }
}
