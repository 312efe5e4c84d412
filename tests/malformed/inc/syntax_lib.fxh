float Helper(float x) {
    return x * 2
}
