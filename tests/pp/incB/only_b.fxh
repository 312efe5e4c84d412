#define ONLY_B 3
