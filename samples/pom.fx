/*
 * pom.fx - parallax occlusion mapping (seed section 6, [Tatarchuk 06]; shading as section 6.1).
 *
 * The surface is the top of a height field (height map: 1 = top, 0 = HeightScale below it).
 * In tangent space the view ray that meets the polygon at uv goes down by -dir.z per unit of
 * dir; at depth d (0 at the top, 1 at the bottom) it is at uv + d * HeightScale * dir.xy/-dir.z.
 * The pixel shader marches NumSteps equal depth steps along it with tex2Dgrad (explicit
 * gradients of the undisplaced uv: no mip seams inside the dynamic loop, which is why tex2D
 * cannot be used there in ps_3_0), finds the first step below the height field, intersects the
 * two last samples linearly and shades the displaced uv with the normal map and Phong.
 */

float Script : STANDARDSGLOBAL <
    string UIWidget = "none";
    string ScriptClass = "object";
    string ScriptOrder = "standard";
    string ScriptOutput = "color";
    string Script = "Technique=POM;";
> = 0.8;

float4x4 matW : World < string UIWidget = "None"; >;
float4x4 matVI : ViewInverse < string UIWidget = "None"; >;
float4x4 matWVP : WorldViewProjection < string UIWidget = "None"; >;

float3 lightPos : Position <
    string Object = "PointLight0";
    string Space = "World";
    string UIName = "Light Position";
> = {2.0f, 3.0f, -2.0f};

float3 lightColor : Diffuse <
    string Object = "PointLight0";
    string UIName = "Light Color";
    string UIWidget = "Color";
> = {1.0f, 1.0f, 1.0f};

float3 ambientLightColor : Ambient <
    string UIName = "Ambient Light";
    string UIWidget = "Color";
> = {0.15f, 0.15f, 0.15f};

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
> = 0.3f;

float materialShininess <
    string UIName = "Shininess";
    string UIWidget = "slider";
    float UIMin = 1.0;
    float UIMax = 128.0;
    float UIStep = 1.0;
> = 24.0f;

float HeightScale <
    string UIName = "Height Scale (uv units)";
    string UIWidget = "slider";
    float UIMin = 0.0;
    float UIMax = 0.2;
    float UIStep = 0.005;
> = 0.06;

int NumSteps <
    string UIName = "Search Steps";
    string UIWidget = "slider";
    int UIMin = 4;
    int UIMax = 64;
    int UIStep = 1;
> = 24;

float2 uvTile <
    string UIName = "UV Repeat";
    float UIMin = 1.0;
    float UIMax = 16.0;
    float UIStep = 1.0;
> = {2.0f, 2.0f};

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

texture heightTexture : HEIGHT <
    string ResourceName = "textures/bricks_height.png";
    string ResourceType = "2D";
    string UIName = "Height Map";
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

sampler2D height_map = sampler_state {
    Texture = <heightTexture>;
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

v2f POMVS(a2v IN)
{
    v2f OUT;
    OUT.hposition = mul(IN.position, matWVP);
    OUT.uv0 = IN.uv0 * uvTile;
    float3 vertexPos = mul(IN.position, matW).xyz;

    // Tangent space (Tangent, binormal, normal), as normalmap.fx
    float3x3 tangentMap = float3x3(IN.tangent, IN.binormal, IN.normal);
    tangentMap = transpose(mul(tangentMap, (float3x3)matW));

    float3 eyeVec = vertexPos - matVI[3].xyz;       // eye -> surface
    OUT.eyeVec = mul(eyeVec, tangentMap);
    float3 lightVec = lightPos - vertexPos;         // surface -> light
    OUT.lightVec = mul(lightVec, tangentMap);
    return OUT;
}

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

float4 POMPS(v2f IN) : COLOR0
{
    float3 dir = normalize(IN.eyeVec);
    float3 l1 = normalize(IN.lightVec);
    float2 dx = ddx(IN.uv0);
    float2 dy = ddy(IN.uv0);

    // uv shift per unit of depth along the ray (dir.z < 0 for a visible surface)
    float2 maxOffset = dir.xy / max(-dir.z, 0.05) * HeightScale;
    float stepSize = 1.0 / (float)NumSteps;

    float prevDepth = 0.0;                  // ray depth of the previous sample
    float prevSurface = 1.0 - tex2Dgrad(height_map, IN.uv0, dx, dy).r;   // height-field depth there
    float hitDepth = 1.0;
    float rayDepth = 0.0;
    for (int i = 0; i < NumSteps; i++) {
        rayDepth += stepSize;
        float surface = 1.0 - tex2Dgrad(height_map, IN.uv0 + rayDepth * maxOffset, dx, dy).r;
        if (rayDepth >= surface) {
            // intersect the ray with the segment between the last two samples
            float before = prevSurface - prevDepth;   // > 0: ray above the surface
            float after = rayDepth - surface;         // >= 0: ray below it
            hitDepth = prevDepth + stepSize * before / max(before + after, 1e-5);
            break;
        }
        prevDepth = rayDepth;
        prevSurface = surface;
    }

    float2 uv = IN.uv0 + hitDepth * maxOffset;
    float3 color = tex2Dgrad(color_map, uv, dx, dy).xyz;
    float3 n = tex2Dgrad(normal_map, uv, dx, dy).xyz * 2.0 - 1.0;
    return phongShading(n, l1, -dir, color);
}

technique POM
{
    pass p0
    {
        VertexShader = compile vs_3_0 POMVS();
        PixelShader = compile ps_3_0 POMPS();
    }
}
