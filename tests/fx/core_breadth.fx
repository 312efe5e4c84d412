#define NUM 5
float4x4 WorldViewProj : WORLDVIEWPROJECTION < string UIWidget = "None"; >;
float4x3 Bones[20];
static const float Weights[NUM] = { 0.1, 0.2, 0.4, 0.2, 0.1 };
static const float2 Offs[2] = { float2(1, 0), { 0, 1 } };
bool UseTex = true;
int Mode = 1;
half4 Tint = { 1, 0.5, 0.25, 1 };
texture DiffTex < string ResourceName = "a.png"; >;
sampler2D DiffSamp = sampler_state { texture = <DiffTex>; MinFilter = Linear; MagFilter = Linear; };
struct Light { float3 dir; float4 color; };
Light L;
cbuffer PerFrame { float Time; float3 Wind; };
struct VSIN { float4 pos : POSITION; float3 normal : NORMAL; float2 uv : TEXCOORD0; float4 idx : BLENDINDICES; };
struct VSOUT { float4 hpos : POSITION; float2 uv : TEXCOORD0; float3 n : TEXCOORD1; float4 extra[2] : TEXCOORD2; };
void VSOutParams(in float4 p : POSITION, in float2 uv : TEXCOORD0, out float4 oPos : POSITION, out float2 oUv : TEXCOORD0)
{
    oPos = mul(p, WorldViewProj);
    oUv = uv;
}
VSOUT VSSkin(VSIN IN)
{
    VSOUT o = (VSOUT)0;
    float3 p = mul(IN.pos, Bones[(int)IN.idx.x]);
    o.hpos = mul(float4(p, 1), WorldViewProj);
    o.n = normalize(mul(IN.normal, (float3x3)Bones[(int)IN.idx.x]));
    o.uv = IN.uv;
    o.extra[0] = 1; o.extra[1] = float4(Wind, Time);
    return o;
}
float3 shade(float3 n, Light l) { return saturate(dot(n, -l.dir)) * l.color.rgb; }
float4 PSMain(VSOUT IN, uniform int passes) : COLOR0
{
    float4 c = 0;
    [unroll] for (int i = 0, j = 2; i < NUM; i++, j--) {
        c += tex2D(DiffSamp, IN.uv + Offs[i % 2] * j * 0.01) * Weights[i];
    }
    int k = 0;
    while (k < passes) { c.rgb *= 0.9; k++; }
    do { c.a = 1; } while (false);
    switch (Mode) { case 0: c.r = 1; break; case 1: c.g = 1; break; default: break; }
    if (UseTex) c *= Tint;
    c.rgb += shade(IN.n, L);
    c.rgb = pow(c.rgb, 1 / 2.2);
    c.xyz = lerp(c.xyz, IN.extra[1].xyz, 0.5);
    float3x3 m = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
    c.rgb = mul(c.rgb, m);
    float r = c.r > 0.5 ? 1 : 0;
    c.r = r;
    return c;
}
technique Skin { pass P0 { VertexShader = compile vs_3_0 VSSkin(); PixelShader = compile ps_3_0 PSMain(2); ZEnable = true; } }
technique OutP { pass P0 { VertexShader = compile vs_2_0 VSOutParams(); PixelShader = compile ps_2_0 PSMain(1); } }

Texture2D Tex10; SamplerState Samp10 { Filter = MIN_MAG_MIP_LINEAR; AddressU = Wrap; };
struct V10 { float4 pos : SV_Position; float2 uv : TEXCOORD0; };
V10 VS10(float3 p : POSITION, float2 uv : TEXCOORD0, uint id : SV_VertexID) { V10 o; o.pos = float4(p, 1); o.uv = uv + id * 0; return o; }
float4 PS10(V10 i) : SV_Target { uint w, h; Tex10.GetDimensions(w, h); return Tex10.Sample(Samp10, i.uv) + Tex10.SampleLevel(Samp10, i.uv, 0) / w; }
technique10 T10 { pass P0 { SetVertexShader(CompileShader(vs_4_0, VS10())); SetGeometryShader(NULL); SetPixelShader(CompileShader(ps_4_0, PS10())); } }
