technique T {
    pass P {
        PixelShader = asm {
            ps_1_1
            mov r0, c0
        };
    }
}
