struct VSOut {
    float4 pos : POSITION;
    float2 uv : TEXCOORD0
};
