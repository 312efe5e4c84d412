#include "cycle_a.fxh"
