// MME shared shading include (found by base name: the effect names it by another machine's path)
float3 ToonShade(float3 base, float ndotl) { return base * (ndotl > 0.5 ? 1.0 : 0.6); }
