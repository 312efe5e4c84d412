/*
 * texturing.fx - texture access through a sampler (seed section 5, figure 10).
 *
 * One texture, two sampler configurations: Point (no filtering) and Linear. Applied to a
 * magnified high-frequency image (a 1-texel checker) they give hard blocks vs. smooth ramps.
 * Technique "LinearFilter" is the seed listing's tex1sampler; "PointFilter" uses the same shaders with a
 * point-filtered sampler (chosen by a uniform sampler argument of std_PS).
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=LinearFilter;";
> = 0.8;

float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

float uvScale <
    string UIName = "UV Repeat";
    string UIWidget = "slider";
    float UIMin = 0.125;
    float UIMax = 8.0;
    float UIStep = 0.125;
> = 1.0;

//definição da textura
texture tex1 : DIFFUSE <
    string ResourceName = "textures/stripes_hf.png";
    string ResourceType = "2D";
    string UIName = "Texture";
>;

//configuração do sampler para a textura utilizada
sampler2D tex1sampler = sampler_state {
    Texture = <tex1>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Wrap;
    AddressV = Wrap;
};

// figure 10 (a): no filtering
sampler2D tex1samplerPoint = sampler_state {
    Texture = <tex1>;
    MinFilter = Point;
    MipFilter = Point;
    MagFilter = Point;
    AddressU = Wrap;
    AddressV = Wrap;
};

struct app2vertex {
    float4 position : POSITION;
    float4 UV : TEXCOORD0;
};

struct vertex2fragment {
    float4 hposition : POSITION;
    float2 UV : TEXCOORD0;
};

vertex2fragment std_VS(app2vertex IN) {
    vertex2fragment OUT;
    OUT.hposition = mul(IN.position, matWVP);
    OUT.UV = IN.UV.xy * uvScale;
    return OUT;
}

float4 std_PS(vertex2fragment IN, uniform sampler2D texSampler) : COLOR {
    //utilizando função de acesso ao sampler já configurado
    float4 textel1 = tex2D(texSampler, IN.UV);
    float3 result = textel1.rgb;
    return float4(result, textel1.a);
}

technique LinearFilter {
    pass p0 {
        VertexShader = compile vs_2_0 std_VS();
        PixelShader = compile ps_2_0 std_PS(tex1sampler);
    }
}

technique PointFilter {
    pass p0 {
        VertexShader = compile vs_2_0 std_VS();
        PixelShader = compile ps_2_0 std_PS(tex1samplerPoint);
    }
}
