#define N 0
#if 4 / N
float a;
#endif
