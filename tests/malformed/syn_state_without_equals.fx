float4 PS() : COLOR { return 1; }
technique T {
    pass P {
        ZEnable true;
    }
}
