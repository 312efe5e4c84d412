#include "shared.fxh"
#include <only_b.fxh>
float Which = WHICH; float B = ONLY_B;
