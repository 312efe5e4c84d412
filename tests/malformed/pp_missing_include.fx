float4 Color = {1, 0, 0, 1};
#include "nothere.fxh"
float4 PS() : COLOR { return Color; }
