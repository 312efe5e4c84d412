float4 VS(float4 p : POSITION) : POSITION { return p; }
technique T {
    pass P {
        VertexShader = compile ps_2_0 VS();
    }
}
