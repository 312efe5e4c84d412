/* A growing byte buffer (buf.h says what it keeps). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "buf.h"
#include "client.h"

void put(buf *b, const void *s, size_t n) {
    if (b->n + n + 1 > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->n + n + 1) cap *= 2;
        char *p = realloc(b->p, cap);
        if (!p) fallback("out of memory");
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
    b->p[b->n] = 0;
}

void puts_(buf *b, const char *s) { put(b, s, strlen(s)); }

void putll(buf *b, long long v) {
    char t[32];
    put(b, t, (size_t)snprintf(t, sizeof t, "%lld", v));
}

void putull(buf *b, unsigned long long v) {
    char t[32];
    put(b, t, (size_t)snprintf(t, sizeof t, "%llu", v));
}
