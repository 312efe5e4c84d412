float a, b = 1;
static const float PI = 3.14159;
uniform extern shared volatile float ux;
groupshared float gs[64];
row_major float4x4 RM;
column_major matrix<float, 3, 4> CM;
vector<float, 4> v4;
vector vv;
matrix mm;
unorm float un;
Texture2D<float4> tex : register(t0);
SamplerState samp : register(s0);
SamplerComparisonState cmp;
Buffer<float4> buf;
Texture2DMS<float4, 4> msTex;
TextureCube cubeT;
Texture2DArray<float> arrT;
float2 arr[4][2];
float open[];
float4 packed : packoffset(c1.y);
float4x4 wvp : WORLDVIEWPROJECTION : register(c0);
typedef float4 color;
typedef float3 vec3arr[2];
typedef struct { float q; } TS;
struct { float x; } anonVar;
struct Pt { float2 p : TEXCOORD0; nointerpolation float4 c : COLOR0; linear centroid float w; float m[2], n; } pt1, pt2;
color tint = {1, 0.5, 0.25, 1};
float3 nested[2] = { {1, 2, 3}, {4, 5, 6}, };
string str = "a" "b\n";
texture tex1 : DIFFUSE < string ResourceName = "x.dds"; float2 Dim = {256, 256}; int E = Foo; bool B = true; >;
sampler2D s1 = sampler_state { Texture = <tex1>; MinFilter = Linear; AddressU = Wrap; };
sampler s2 = sampler_state { texture = (tex1); };
sampler3D s3;
samplerCUBE s4;
SamplerState s5 { Filter = MIN_MAG_MIP_LINEAR; AddressU[0] = Clamp; };
BlendState AdditiveBlend { BlendEnable[0] = TRUE; SrcBlend = SRC_ALPHA; DestBlend = ONE; };

float4 f(in float a1, out float b1, inout float c1, uniform float d1 = 1.0, const float e1 : TEXCOORD0) : COLOR
{
    b1 = a1; c1 += d1;
    return e1;
}
float proto(float, float);
float none(void);
inline static float inl(float x) { return x; }

VertexShader vs = compile vs_2_0 f(1, true);
PixelShader ps[2] = { compile ps_2_0 f(1), compile ps_2_0 f(2) };

[numthreads(8, 8, 1)]
void CS(uint3 id : SV_DispatchThreadID) {}

[maxvertexcount(3)]
void GS(triangle float4 p[3] : SV_Position, inout TriangleStream<float4> stream) { stream.Append(p[0]); }

float4 PS(float2 uv : TEXCOORD0, float4 vpos : VPOS) : SV_Target
{
    float4 acc = 0;
    [unroll(4)] for (int i = 0, j = 1; i < 4; i++, j++) { acc += i; }
    [loop] while (acc.x > 0) { acc.x -= 1; if (acc.y) break; else continue; }
    [branch] if (uv.x < 0.5) acc = 1; else if (uv.y) acc = 2;
    [flatten] if (true) {}
    do { acc *= 2; } while (acc.x < 10);
    [fastopt] for (;;) { break; }
    [allow_uav_condition] [unroll] for (int k = 0; k < 2; ++k) ;
    switch (i) { case 0: case 1: acc = 3; break; default: discard; }
    float3 v = (float3)acc;
    Pt z = (Pt)0;
    float3 sw = 1.0.xxx + 1.xx.xxy + 2.f + 1.h + .5 + 1e-3 + 1.5e+2f;
    int h = 0xFF + 017 + 10u + 3L;
    float m00 = RM._m00 + RM._11_22.x;
    float4 smp = tex.Sample(samp, uv) + tex.SampleLevel(samp, uv, 0);
    uint w1, h1; tex.GetDimensions(w1, h1);
    acc = a ? b : c1 ? 2 : 3;
    acc.x = a || b && !a | b ^ h & ~h == 1 != 0 < 1 > 2 <= 3 >= 4 << 1 >> 2 + 1 - 2 * 3 / 4 % 5;
    acc.y = -a + +b - --h + h++ - h--;
    acc = acc = acc;
    acc <<= 1; acc >>= 1; acc &= 1; acc |= 1; acc ^= 1; acc %= 2; acc /= 2; acc *= 2; acc -= 1;
    a, b;
    ;
    static const float k[2] = {1, 2};
    return float4(v, 1) + mul(acc, RM)[0];
}

technique T1 < string Script = "Pass=P0;"; >
{
    pass P0 < string Script = "Draw=Geometry;"; >
    {
        VertexShader = compile vs_2_0 f(1, true);
        PixelShader = asm { ps_1_1 tex t0 mov r0, t0 };
        Sampler[0] = (s1);
        Texture[0] = <tex1>;
        BlendEnable[0] = TRUE;
        CullMode = None;
        ZEnable = true;
        ZFunc = LessEqual;
        ColorWriteEnable = RED | GREEN;
        AlphaRef = 0x80;
        PointSize = 1.5;
        FogColor = {1, 0, 0, 1};
    }
    pass { VertexShader = NULL; PixelShader = (ps[0]); }
}
technique { pass {} }
technique11 T11
{
    pass P
    {
        SetVertexShader(CompileShader(vs_5_0, f(1)));
        SetGeometryShader(NULL);
        SetPixelShader(CompileShader(ps_5_0, PS()));
        SetBlendState(AdditiveBlend, float4(0, 0, 0, 0), 0xFFFFFFFF);
    }
};
fxgroup G < string x = "y"; > { technique11 A { pass P {} } technique11 B {} }
