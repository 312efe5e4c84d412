#define SQ(x) ((x) * (x))
float a = SQ(2;
