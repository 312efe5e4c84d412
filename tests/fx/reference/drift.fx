// A value carried round after round through 8-bit targets (tests/analysis/test_rounds.py):
// each round Add writes A * Gain + Bias into B and Back copies B into A. In float64 the red
// channel climbs 0.3/255 a round, but an 8-bit A rounds it back every round (a fade that never
// happens); green climbs 0.7/255 and rounds up to a whole step; blue contracts towards 0.5.
// Rounds: LoopByCount=Rounds from the clear colour; Feedback: one round per frame, A never
// cleared (targets keep their contents from frame to frame, starting at 0).
float Script : STANDARDSGLOBAL < string ScriptClass = "scene"; string ScriptOrder = "postprocess";
    string ScriptOutput = "color"; string Script = "Technique=Rounds;"; > = 0.8;

texture A : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A8R8G8B8"; >;
sampler2D ASamp = sampler_state { Texture = <A>; AddressU = Clamp; AddressV = Clamp;
    MinFilter = Point; MagFilter = Point; MipFilter = None; };
texture B : RENDERCOLORTARGET < float2 ViewportRatio = {1.0, 1.0}; string Format = "A8R8G8B8"; >;
sampler2D BSamp = sampler_state { Texture = <B>; AddressU = Clamp; AddressV = Clamp;
    MinFilter = Point; MagFilter = Point; MipFilter = None; };

float4 Start = {0.4, 0.2, 0.6, 1.0};
float3 Gain = {1.0, 1.0, 0.9};
float3 Bias = {0.0011764706, 0.0027450980, 0.05};     // 0.3/255, 0.7/255, 0.05
int Rounds = 3;

struct VOut { float4 pos : POSITION; float2 uv : TEXCOORD0; };
VOut QuadVS(float4 pos : POSITION, float2 uv : TEXCOORD0) { VOut o; o.pos = pos; o.uv = uv; return o; }

// Every pixel holds the same value, so where a tap lands does not matter.
float4 AddPS(VOut i) : COLOR { float4 c = tex2D(ASamp, i.uv); return float4(c.rgb * Gain + Bias, 1); }
float4 BackPS(VOut i) : COLOR { return tex2D(BSamp, i.uv); }
float4 ShowPS(VOut i) : COLOR { return tex2D(ASamp, i.uv); }

#define PASSES \
    pass Add < string Script = "RenderColorTarget0=B; Draw=Buffer;"; > { \
        ZEnable = false; CullMode = None; \
        VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 AddPS(); } \
    pass Back < string Script = "RenderColorTarget0=A; Draw=Buffer;"; > { \
        ZEnable = false; CullMode = None; \
        VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 BackPS(); } \
    pass Show < string Script = "RenderColorTarget0=; Draw=Buffer;"; > { \
        ZEnable = false; CullMode = None; \
        VertexShader = compile vs_3_0 QuadVS(); PixelShader = compile ps_3_0 ShowPS(); }

technique Rounds < string Script = "RenderColorTarget0=A; ClearSetColor=Start; Clear=Color;"
                                   "LoopByCount=Rounds; Pass=Add; Pass=Back; LoopEnd;"
                                   "Pass=Show;"; >
{ PASSES }

technique Feedback < string Script = "Pass=Add; Pass=Back; Pass=Show;"; >
{ PASSES }
