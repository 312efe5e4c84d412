/*
 * squarewave.fx - a procedural square-wave texture (seed section 5.2, figures 12 and 13).
 *
 *   result = step(fmod(u * freq, 1), 0.5)
 *
 * fmod truncates toward zero (x - y*trunc(x/y)); step(a, x) = (x >= a) ? 1 : 0, so a texel is
 * white where the fractional part of u*freq is at most 0.5. std_PS is the seed listing verbatim.
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=SquareWave;";
> = 0.8;

float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

float freq <
    string UIName = "Frequency";
    string UIWidget = "slider";
    float UIMin = 1.0;
    float UIMax = 30.0;
    float UIStep = 1.0;
> = 5.0;

struct vertexInput {
    float4 position : POSITION;
    float4 UV : TEXCOORD0;
};

struct vertexOutput {
    float4 hposition : POSITION;
    float2 UV : TEXCOORD0;
};

vertexOutput std_VS(vertexInput IN) {
    vertexOutput OUT;
    OUT.hposition = mul(IN.position, matWVP);
    OUT.UV = IN.UV.xy;
    return OUT;
}

float4 std_PS(vertexOutput IN) : COLOR {
    float result = IN.UV.x;
    result = result * freq;
    result = fmod( result, 1 );
    result = step( result, 0.5 );
    return float4(result.xxx, 1);
}

technique SquareWave {
    pass p0 {
        VertexShader = compile vs_2_0 std_VS();
        PixelShader = compile ps_2_0 std_PS();
    }
}
