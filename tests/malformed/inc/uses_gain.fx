float Gain = GAIN;
