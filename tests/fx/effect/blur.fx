// The seed tutorial's post-process blur (section 7): scripts verbatim from the listing.
float Script : STANDARDSGLOBAL <
    string ScriptClass = "scene";
    string ScriptOrder = "postprocess";
    string ScriptOutput = "color";
    string Script = "Technique=Main?Main10;";
> = 0.8;

float4 ClearColor < string UIWidget = "color"; > = {0, 0, 0, 1};
float ClearDepth < string UIWidget = "none"; > = 1.0;
float2 ViewportSize : VIEWPORTPIXELSIZE;

texture ScnMap : RENDERCOLORTARGET <
    float2 ViewportRatio = {1.0, 1.0};
    int MipLevels = 1;
    string Format = "X8R8G8B8";
    string UIWidget = "None";
>;
texture texture1 : RenderColorTarget < float2 ViewPortRatio = {0.5, 0.5}; string Format = "D3DFMT_a16b16g16r16f"; >;
texture DepthBuffer : RENDERDEPTHSTENCILTARGET < int2 Dimensions = {256, 128}; string format = "D24S8"; >;

sampler ScnSamp = sampler_state {
    texture = <ScnMap>;
    AddressU = CLAMP; AddressV = Clamp;
    MinFilter = LINEAR; MagFilter = D3DTEXF_LINEAR; MipFilter = None;
};
sampler2D Tex1Samp = sampler_state { Texture = (texture1); MinFilter = Point; MagFilter = Point; };

struct QuadVertex { float4 pos : POSITION; float2 uv : TEXCOORD0; };

QuadVertex QuadVS(float4 pos : POSITION, float2 uv : TEXCOORD0)
{
    QuadVertex o;
    o.pos = pos;
    o.uv = uv + 0.5 / ViewportSize;
    return o;
}

float4 blur(sampler2D s, float2 uv, float2 step)
{
    return (tex2D(s, uv - step) + tex2D(s, uv) + tex2D(s, uv + step)) / 3.0;
}

float4 HorzPS(QuadVertex i) : COLOR { return blur(ScnSamp, i.uv, float2(1.0 / ViewportSize.x, 0)); }
float4 VertPS(QuadVertex i) : COLOR { return blur(Tex1Samp, i.uv, float2(0, 1.0 / ViewportSize.y)); }
float4 BlendPS(QuadVertex i) : COLOR { return tex2D(ScnSamp, i.uv) * 0.5 + tex2D(Tex1Samp, i.uv) * 0.5; }

technique Main < string Script =
    "RenderColorTarget0=ScnMap;"
    "RenderDepthStencilTarget=DepthBuffer;"
    "ClearColor=ClearColor;"
    "ClearSetDepth=ClearDepth;"
    "Clear=Color;"
    "Clear=Depth;"
    "ScriptExternal=color;"
    "Pass=Blur_Horz;"
    "Pass=Blur_Vert;"
    "Pass=BlendPass;"; > {
    pass Blur_Horz
        < string Script = "RenderColorTarget=texture1;"
            "RenderDepthStencilTarget=DepthBuffer;"
            "Draw=Buffer;"; > {
        ZEnable = false; CullMode = None; AlphaBlendEnable = FALSE;
        VertexShader = compile vs_2_0 QuadVS();
        PixelShader = compile ps_2_0 HorzPS();
    }
    pass Blur_Vert < string Script = "RenderColorTarget0=ScnMap; Draw=Buffer;"; > {
        zenable = FALSE; cullmode = D3DCULL_NONE;
        VertexShader = compile vs_2_0 QuadVS();
        PixelShader = compile ps_2_0 VertPS();
    }
    pass BlendPass
        < string Script= "RenderColorTarget0="
            "RenderDepthStencilTarget="
            "Draw=Buffer;"; > {
        ZEnable = False; ZWriteEnable = false; AlphaBlendEnable = true;
        SrcBlend = SrcAlpha; DestBlend = INVSRCALPHA; ColorWriteEnable = RED | GREEN | BLUE;
        VertexShader = compile vs_2_0 QuadVS();
        PixelShader = compile ps_2_0 BlendPS();
    }
}
