#line 0
float a;
