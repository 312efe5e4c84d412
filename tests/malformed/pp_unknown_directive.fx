float a;
#incldue "common.fxh"
