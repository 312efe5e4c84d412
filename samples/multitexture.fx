/*
 * multitexture.fx - multi-texturing by alpha (seed section 5.1, equation 6, figure 11).
 *
 *   MT[1] = T[1];   MT[n] = T[n] * a(T[n]) + MT[n-1] * (1 - a(T[n]))
 *
 * A terrain (tex1) is combined with a road (tex2, alpha = road mask) and then with the
 * inaccessible area of the map (tex3, alpha = mask), with lerp. std_PS is the seed listing
 * verbatim: lerp() of two float4 assigned to a float3 truncates implicitly (HLSL warning X3206).
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=MultiTexture;";
> = 0.8;

float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

texture tex1 : DIFFUSE <
    string ResourceName = "textures/terrain.png";
    string ResourceType = "2D";
    string UIName = "Terrain (tex1)";
>;

texture tex2 <
    string ResourceName = "textures/road.png";
    string ResourceType = "2D";
    string UIName = "Road (tex2, alpha = mask)";
>;

texture tex3 <
    string ResourceName = "textures/blocked.png";
    string ResourceType = "2D";
    string UIName = "Blocked area (tex3, alpha = mask)";
>;

sampler2D tex1sampler = sampler_state {
    Texture = <tex1>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Wrap;
    AddressV = Wrap;
};

sampler2D tex2sampler = sampler_state {
    Texture = <tex2>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Clamp;
    AddressV = Clamp;
};

sampler2D tex3sampler = sampler_state {
    Texture = <tex3>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Clamp;
    AddressV = Clamp;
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
    OUT.UV = IN.UV.xy;
    return OUT;
}

float4 std_PS(vertex2fragment IN) : COLOR {
    //leitura dos 3 texels
    float4 texel1 = tex2D(tex1sampler, IN.UV);
    float4 texel2 = tex2D(tex2sampler, IN.UV);
    float4 texel3 = tex2D(tex3sampler, IN.UV);
    //combinação das 3 texturas com base no canal alpha
    float3 result = lerp( texel1, texel2, texel2.a );
    result = lerp( result, texel3, texel3.a );
    return float4(result, texel1.a);
}

technique MultiTexture {
    pass p0 {
        VertexShader = compile vs_2_0 std_VS();
        PixelShader = compile ps_2_0 std_PS();
    }
}
