#define LEVEL 2
#if LEVEL > (1 +
float a;
#endif
