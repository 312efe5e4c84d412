float4 Color <
    string UIName = "Colour;
> = {1, 0, 0, 1};
