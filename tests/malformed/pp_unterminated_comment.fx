float4 Color = {1, 0, 0, 1};
/* this comment
   never ends
float4 PS() : COLOR { return Color; }
