/*
 * normalmap.fx - tangent-space normal mapping (seed section 6.1, figures 19 and 20).
 *
 * The vertex shader builds the tangent basis (tangent, binormal, normal) in world space and
 * expresses the view and light vectors in it; the pixel shader reads the perturbed normal from
 * the normal map (stored n*0.5+0.5) and runs phongShading with it. Technique "TextureOnly" is
 * figure 20's right half: the same colour map with the unperturbed normal (0,0,1).
 *
 * As in the seed listing only n.xy are expanded from [0,1] to [-1,1]; n.z stays as stored
 * (in [0.5,1]) and phongShading normalizes, which softens the bumps a little.
 * (The seed samples a "cone_map", the relief map its cone-step-mapping effect shares with this
 * one; here the sampler is called normal_map.)
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=NormalMapping;";
> = 0.8;

// Matrix
float4x4 matW : World < string UIWidget = "None"; >;
float4x4 matVI : ViewInverse < string UIWidget = "None"; >;
float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

// Light
float3 lightPos : Position <
    string Object = "PointLight0";
    string Space = "World";
    string UIName = "Light Position";
> = {2.0f, 2.0f, -3.0f};

float3 lightColor : Diffuse <
    string Object = "PointLight0";
    string UIName = "Light Color";
    string UIWidget = "Color";
> = {1.0f, 1.0f, 1.0f};

float3 ambientLightColor : Ambient <
    string UIName = "Ambient Light";
    string UIWidget = "Color";
> = {0.15f, 0.15f, 0.15f};

// Material
float materialKd <
    string UIName = "Diffuse (Kd)";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.9f;

float materialKs <
    string UIName = "Specular (Ks)";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 1.0;
    float UIStep = 0.01;
> = 0.4f;

float materialShininess <
    string UIName = "Shininess";
    string UIWidget = "slider";
    float UIMin = 1.0;
    float UIMax = 128.0;
    float UIStep = 1.0;
> = 24.0f;

float2 uvTile <
    string UIName = "UV Repeat";
    float UIMin = 1.0;
    float UIMax = 16.0;
    float UIStep = 1.0;
> = {4.0f, 2.0f};

texture colorTexture : DIFFUSE <
    string ResourceName = "textures/bricks_diffuse.png";
    string ResourceType = "2D";
    string UIName = "Color Map";
>;

texture normalTexture : NORMAL <
    string ResourceName = "textures/bricks_normal.png";
    string ResourceType = "2D";
    string UIName = "Normal Map";
>;

sampler2D color_map = sampler_state {
    Texture = <colorTexture>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Wrap;
    AddressV = Wrap;
};

sampler2D normal_map = sampler_state {
    Texture = <normalTexture>;
    MinFilter = Linear;
    MipFilter = Linear;
    MagFilter = Linear;
    AddressU = Wrap;
    AddressV = Wrap;
};

struct a2v
{
    float4 position : POSITION;
    float2 uv0      : TEXCOORD0;
    float3 normal   : NORMAL;
    float3 tangent  : TANGENT;
    float3 binormal : BINORMAL;
};

struct v2f
{
    float4 hposition : POSITION;
    float2 uv0       : TEXCOORD0;
    float3 eyeVec    : TEXCOORD1;
    float3 lightVec  : TEXCOORD2;
};

v2f NormalMapVS(a2v IN)
{
    v2f OUT;
    OUT.hposition = mul(IN.position, matWVP);
    OUT.uv0 = IN.uv0 * uvTile;
    float3 vertexPos = mul(IN.position, matW).xyz;

    // Tangent space (Tangent, binormal, normal)
    float3x3 tangentMap = float3x3(IN.tangent, IN.binormal, IN.normal);
    tangentMap = transpose(mul(tangentMap, (float3x3)matW));

    // View and Light vector
    float3 eyeVec = vertexPos - matVI[3].xyz;
    OUT.eyeVec = mul(eyeVec, tangentMap);
    float3 lightVec = lightPos - vertexPos;
    OUT.lightVec = mul(lightVec, tangentMap);
    return OUT;
}

// Phong with the normal n, the vector to the light l and the vector to the eye v.
float4 phongShading(float3 n, float3 l, float3 v, float3 color)
{
    n = normalize(n);
    float3 r = reflect(-l, n);
    float diffuseInt = saturate(dot(n, l));
    float specularInt = pow(saturate(dot(v, r)), materialShininess);
    float3 result = color * (ambientLightColor + diffuseInt * materialKd * lightColor)
                  + specularInt * materialKs * lightColor;
    return float4(result, 1.0f);
}

float4 NormalMapPS(v2f IN) : COLOR0
{
    float2 uv0 = IN.uv0;

    // View and Light vector
    float3 v = normalize(IN.eyeVec);
    float3 l1 = normalize(IN.lightVec);

    // Diffuse and Normal texture
    float3 color = tex2D(color_map, uv0).xyz;
    float3 n = tex2D(normal_map, uv0).xyz;
    n.xy = n.xy * 2.0 - 1.0;
    return phongShading(n, l1, -v, color);
}

float4 TextureOnlyPS(v2f IN) : COLOR0
{
    float3 v = normalize(IN.eyeVec);
    float3 l1 = normalize(IN.lightVec);
    float3 color = tex2D(color_map, IN.uv0).xyz;
    return phongShading(float3(0.0f, 0.0f, 1.0f), l1, -v, color);
}

technique NormalMapping
{
    pass p0
    {
        VertexShader = compile vs_2_0 NormalMapVS();
        PixelShader = compile ps_2_0 NormalMapPS();
    }
}

technique TextureOnly
{
    pass p0
    {
        VertexShader = compile vs_2_0 NormalMapVS();
        PixelShader = compile ps_2_0 TextureOnlyPS();
    }
}
