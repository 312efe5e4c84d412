#if 0
float a;
#else
float b;
  #else
float c;
#endif
