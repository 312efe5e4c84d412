float Script : STANDARDSGLOBAL <
    string ScriptClass = "object";
    string Script = "Technique=Main;";
> = 0.8;
float4 PS() : COLOR { return 1; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
