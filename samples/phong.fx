/*
 * phong.fx - per-pixel Phong lighting (seed tutorial, section 4 "Equacao de iluminacao de Phong").
 *
 * I = ambient*material + sum over lights of (Kd*(N.L) * material + Ks*(R.V)^shininess) * light,
 * evaluated per pixel in view space. Variable names, structures and the shader bodies follow the
 * seed listings; the listing's "COLORO" is COLOR0, and the vector/matrix products that the
 * listing wrote with mismatched sizes carry explicit .xyz / (float3x3) so the effect compiles
 * without implicit-truncation warnings.
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=Lighting;";
> = 0.8;

// Matrix
// -----
float4x4 matW : World < string UIWidget = "None"; >;
float4x4 matV : View < string UIWidget = "None"; >;
float4x4 matVI : ViewInverse < string UIWidget = "None"; >;
float4x4 matWV : WorldView < string UIWidget = "None"; >;
float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

// Ambient light
// -----
float3 ambientLightColor : Ambient <
    string UIName = "Ambient Light";
    string UIWidget = "Color";
> = {0.1f, 0.1f, 0.1f};

// Light 0
// -----
float3 lightPosition : Position <
    string Object = "PointLight0";
    string Space = "World";
    string UIName = "Light Position";
> = {2.0f, 2.0f, -3.0f};

float3 lightColor : Diffuse <
    string Object = "PointLight0";
    string UIName = "Light Color";
    string UIWidget = "Color";
> = {1.0f, 1.0f, 1.0f};

// Material
// -----
float3 materialColor : Diffuse <
    string UIName = "Material Color";
    string UIWidget = "Color";
> = {0.8f, 0.2f, 0.2f};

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
> = 0.6f;

float materialShininess <
    string UIName = "Shininess";
    string UIWidget = "slider";
    float UIMin = 1.0;
    float UIMax = 128.0;
    float UIStep = 1.0;
> = 32.0f;

// Application to Vertex
// -----
struct a2v
{
    float4 position    : POSITION;
    float3 normal      : NORMAL;
};

// Vertex to Fragment
// -----
struct v2f
{
    float4 hposition   : POSITION;
    float3 normal      : TEXCOORD1;
    float3 lightVec    : TEXCOORD2;
    float3 eyeVec      : TEXCOORD4;
};

v2f LightingVS(a2v IN)
{
    v2f OUT;

    // Transform vertex and normal
    OUT.hposition = mul(IN.position, matWVP);
    OUT.normal = mul(IN.normal, (float3x3)matWV);

    // Calculate light and eye vectors
    float4 worldPosition = mul(IN.position, matW);

    float3 eyePosition = matVI[3].xyz;
    OUT.eyeVec = mul(eyePosition - worldPosition.xyz, (float3x3)matV);
    OUT.lightVec = mul(lightPosition - worldPosition.xyz, (float3x3)matV);

    return OUT;
}

float4 LightingPS(v2f IN) : COLOR0
{
    // Normalize all input vectors
    float3 normal = normalize(IN.normal);
    float3 lightVec = normalize(IN.lightVec);
    float3 eyeVec = normalize(IN.eyeVec);

    // Calculate reflected light
    float3 reflectLight = reflect(-lightVec, normal);

    // Calculate diffuse and specular intensity
    float diffuseInt = saturate(dot(normal, lightVec));
    float specularInt = saturate(dot(eyeVec, reflectLight));
    specularInt = pow(specularInt, materialShininess);

    // Modulate by the light color
    float3 diffuseColor = diffuseInt * materialKd * lightColor;
    float3 specularColor = specularInt * materialKs * lightColor;

    // Final output color
    float4 finalColor;
    finalColor.rgb = specularColor + materialColor *
        (ambientLightColor + diffuseColor);
    finalColor.a = 1.0f;

    return finalColor;
}

technique Lighting
{
    pass p0
    {
        VertexShader = compile vs_2_0 LightingVS();
        PixelShader = compile ps_2_0 LightingPS();
    }
}
