#define WHICH 0
