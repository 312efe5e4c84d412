#include <include\Quad.fxh>
#include "include\\Quad.fxh"
#include "shared.fxh"
DECLARE_QUAD_TEX(gSceneTex, gSceneSamp, "A8R8G8B8")
float Which = WHICH;
