// Phong lighting (seed tutorial, section 4)
// Matrices
// -----
float4x4 matW : World;
float4x4 matV : View;
float4x4 matVI : ViewInverse;
float4x4 matWV : WorldView;
float4x4 matWVP : WorldViewProjection;

// Light
// -----
float3 ambientLightColor;
float3 lightPosition;
float3 lightColor;

// Material
// -----
float3 materialColor;
float materialKd;
float materialKs;
float materialShininess;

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
    OUT.normal = mul(IN.normal, matWV);

    // Calculate light and eye vectors
    float4 worldPosition = mul(IN.position, matW);

    float3 eyePosition = matVI[3].xyz;
    OUT.eyeVec = mul(eyePosition - worldPosition, matV);
    OUT.lightVec = mul(lightPosition - worldPosition, matV);

    return OUT;
}

float4 LightingPS(v2f IN): COLOR0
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
