/* A growing byte buffer: what the native client builds its key parts, names and request in.

Input:  bytes appended (put), C strings, decimal integers.
Output: b->p, always NUL-ended after its b->n bytes (so a buffer of text is a C string too);
        the caller frees b->p. A zeroed buf is an empty one.
Invariants: out of memory is fallback()'s (client.h): the client then runs Python, which has
        nothing to undo, since nothing is sent before the request is whole.
*/
#ifndef FXC_NATIVE_BUF_H
#define FXC_NATIVE_BUF_H

#include <stddef.h>

typedef struct { char *p; size_t n, cap; } buf;

void put(buf *b, const void *s, size_t n);
void puts_(buf *b, const char *s);
void putll(buf *b, long long v);
void putull(buf *b, unsigned long long v);

#endif
