/* marshal (Python/marshal.c), as far as the native client's messages need it.

Input:  the writer: values appended to a buf (the request handover._request sends: str,
        int, bool, and the list, tuple and dict headers the caller writes around them); the
        reader: one message body the server sent (marshal.dumps of a dict).
Output: the writer: marshal.loads gives back the values (TYPE_UNICODE for str, any valid
        UTF-8); the reader: the top-level dict's items, each a val that keeps only what
        handover.py looks at (None, bool, int, str; for anything else, whether it is truthy).
Invariants: the reader refuses (returns 0 for) what marshal.loads would not load and what it
        does not know, and never reads past the body: the client then runs Python (before
        the go) or says the server went away (after it). References (FLAG_REF, 'r') take
        their index before their items, as marshal's do.
*/
#ifndef FXC_NATIVE_MARSHAL_H
#define FXC_NATIVE_MARSHAL_H

#include <stddef.h>
#include <stdint.h>

#include "buf.h"

/* ---- the writer ---- */
void m_int32(buf *b, int32_t v);                    /* a little-endian count or length */
void m_str(buf *b, const char *s, size_t n);        /* a str of n UTF-8 bytes */
void m_cstr(buf *b, const char *s);
void m_int(buf *b, long v);
void m_bool(buf *b, int v);

/* ---- the reader ---- */
/* A decoded value of the server's messages: only what handover.py looks at is kept. */
enum { V_NONE, V_BOOL, V_INT, V_STR, V_OTHER };
typedef struct {
    int kind;
    long long i;                    /* V_BOOL, V_INT */
    const unsigned char *s;         /* V_STR: UTF-8 bytes, in the message */
    uint32_t n;                     /* V_STR: length; V_OTHER: nonzero when truthy */
} val;

#define MAX_ITEMS 32
typedef struct {
    const unsigned char *p, *end;
    val refs[256];
    int nrefs;
    int depth;
    int nitems;                     /* the top-level dict's items */
    val keys[MAX_ITEMS], vals[MAX_ITEMS];
} reader;

/* The top-level dict of a message body into r (its items); 0 when it is not one. */
int r_message(reader *r, const unsigned char *body, size_t n);
/* The last value of `key` in the message (a dict keeps the last of equal keys), or NULL. */
const val *r_get(const reader *r, const char *key);
int truthy(const val *v);           /* Python's bool(v); NULL (no such key) is false */
int is_int(const val *v);           /* an int or a bool */

#endif
