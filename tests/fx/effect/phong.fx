// The seed tutorial's Phong effect (section 4.1).
float4x4 matW : World;
float4x4 matV : View;
float4x4 matVI : ViewInverse;
float4x4 matWV : WorldView;
float4x4 matWVP : WorldViewProjection;

float3 ambientLightColor;
float3 lightPosition;
float3 lightColor = {1.0, 1.0, 1.0};

float3 materialColor < string UIName = "Colour"; string UIWidget = "Color"; > = {0.8, 0.2, 0.2};
float materialKd < float UIMin = 0; float UIMax = 1; > = 0.7;
float materialKs = 0.3;
float materialShininess = 32;
float unusedThing = 5;

struct a2v
{
    float4 position    : POSITION;
    float3 normal      : NORMAL;
};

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
    OUT.hposition = mul(IN.position, matWVP);
    OUT.normal = mul(IN.normal, (float3x3)matWV);
    float4 worldPosition = mul(IN.position, matW);
    float3 eyePosition = matVI[3].xyz;
    OUT.eyeVec = mul(eyePosition - worldPosition.xyz, (float3x3)matV);
    OUT.lightVec = mul(lightPosition - worldPosition.xyz, (float3x3)matV);
    return OUT;
}

float4 LightingPS(v2f IN) : COLOR0
{
    float3 normal = normalize(IN.normal);
    float3 lightVec = normalize(IN.lightVec);
    float3 eyeVec = normalize(IN.eyeVec);
    float3 reflectLight = reflect(-lightVec, normal);
    float diffuseInt = saturate(dot(normal, lightVec));
    float specularInt = saturate(dot(eyeVec, reflectLight));
    specularInt = pow(specularInt, materialShininess);
    float3 diffuseColor = diffuseInt * materialKd * lightColor;
    float3 specularColor = specularInt * materialKs * lightColor;
    float4 finalColor;
    finalColor.rgb = specularColor + materialColor * (ambientLightColor + diffuseColor);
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
