float Scale <
    string UIName = "Scale";
    float UIMin = ;
> = 1.0;
