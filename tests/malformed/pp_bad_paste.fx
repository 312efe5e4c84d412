#define JOIN(a, b) a ## b
float JOIN(x, +) = 1;
