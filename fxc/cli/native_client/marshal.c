/* marshal's writer and reader for the native client (marshal.h says what each keeps). */
#include <string.h>

#include "marshal.h"

/* ---- the writer ---- */

void m_int32(buf *b, int32_t v) {
    unsigned char t[4] = {(unsigned char)v, (unsigned char)(v >> 8), (unsigned char)(v >> 16),
                          (unsigned char)(v >> 24)};
    put(b, t, 4);
}

void m_str(buf *b, const char *s, size_t n) {    /* TYPE_UNICODE: any valid UTF-8 */
    put(b, "u", 1);
    m_int32(b, (int32_t)n);
    put(b, s, n);
}

void m_cstr(buf *b, const char *s) { m_str(b, s, strlen(s)); }

void m_int(buf *b, long v) { put(b, "i", 1); m_int32(b, (int32_t)v); }

void m_bool(buf *b, int v) { put(b, v ? "T" : "F", 1); }

/* ---- the reader ---- */

static int r_u32(reader *r, uint32_t *out) {
    if (r->end - r->p < 4) return 0;
    *out = (uint32_t)r->p[0] | (uint32_t)r->p[1] << 8 | (uint32_t)r->p[2] << 16 |
           (uint32_t)r->p[3] << 24;
    r->p += 4;
    return 1;
}

/* One object; 0 for what marshal would not load or this reader does not know. */
static int r_object(reader *r, val *out) {
    if (r->p >= r->end || ++r->depth > 64) return 0;
    int code = *r->p++;
    int flag = code & 0x80;
    code &= 0x7f;
    int slot = -1;
    if (flag) {                 /* FLAG_REF: the index is taken before any item is read */
        if (r->nrefs >= (int)(sizeof r->refs / sizeof r->refs[0])) return 0;
        slot = r->nrefs++;
        r->refs[slot] = (val){V_OTHER, 0, NULL, 1};
    }
    val v = {V_OTHER, 0, NULL, 1};
    uint32_t n;
    switch (code) {
    case 'N': v.kind = V_NONE; break;
    case 'F': v.kind = V_BOOL; v.i = 0; break;
    case 'T': v.kind = V_BOOL; v.i = 1; break;
    case 'i':
        if (!r_u32(r, &n)) return 0;
        v.kind = V_INT; v.i = (int32_t)n;
        break;
    case 'l': {                 /* TYPE_LONG: a signed count of 15-bit digits */
        if (!r_u32(r, &n)) return 0;
        int32_t count = (int32_t)n;
        uint32_t digits = count < 0 ? (uint32_t)-(int64_t)count : (uint32_t)count;
        if (digits > 4 || r->end - r->p < 2 * (long)digits) return 0;
        long long x = 0;
        for (uint32_t k = 0; k < digits; k++) {
            unsigned d = r->p[2 * k] | r->p[2 * k + 1] << 8;
            if (d > 0x7fff) return 0;
            x |= (long long)d << (15 * k);
        }
        r->p += 2 * digits;
        v.kind = V_INT; v.i = count < 0 ? -x : x;
        break;
    }
    case 'z': case 'Z':         /* short ASCII, interned or not */
        if (r->p >= r->end) return 0;
        n = *r->p++;
        goto str;
    case 'a': case 'A': case 'u': case 't':
        if (!r_u32(r, &n)) return 0;
    str:
        if ((uint32_t)(r->end - r->p) < n) return 0;
        v.kind = V_STR; v.s = r->p; v.n = n;
        r->p += n;
        break;
    case 's':                   /* bytes */
        if (!r_u32(r, &n) || (uint32_t)(r->end - r->p) < n) return 0;
        r->p += n;
        v.n = n != 0;
        break;
    case 'g':                   /* a binary float: truthy unless zero */
        if (r->end - r->p < 8) return 0;
        { double d; memcpy(&d, r->p, 8); v.n = d != 0.0; }
        r->p += 8;
        break;
    case '(': case '[': case '<': case '>': case ')': {
        if (code == ')') {
            if (r->p >= r->end) return 0;
            n = *r->p++;
        } else if (!r_u32(r, &n)) return 0;
        if (n > (uint32_t)(r->end - r->p)) return 0;    /* each item is a byte at least */
        for (uint32_t k = 0; k < n; k++) {
            val item;
            if (!r_object(r, &item)) return 0;
        }
        v.n = n != 0;
        break;
    }
    case '{': {
        int top = r->depth == 1;
        uint32_t count = 0;
        for (;;) {
            if (r->p >= r->end) return 0;
            if (*r->p == '0') { r->p++; break; }     /* TYPE_NULL ends it */
            val k, x;
            if (!r_object(r, &k) || !r_object(r, &x)) return 0;
            if (top) {
                if (r->nitems >= MAX_ITEMS) return 0;
                r->keys[r->nitems] = k;
                r->vals[r->nitems++] = x;
            }
            count++;
        }
        v.n = count != 0;
        break;
    }
    case 'r': {
        if (!r_u32(r, &n) || n >= (uint32_t)r->nrefs) return 0;
        v = r->refs[n];
        break;
    }
    default:
        return 0;
    }
    if (slot >= 0) r->refs[slot] = v;
    *out = v;
    r->depth--;
    return 1;
}

int r_message(reader *r, const unsigned char *body, size_t n) {
    memset(r, 0, sizeof *r);
    r->p = body;
    r->end = body + n;
    if (n == 0 || (body[0] & 0x7f) != '{') return 0;
    val v;
    return r_object(r, &v);
}

const val *r_get(const reader *r, const char *key) {
    size_t n = strlen(key);
    for (int k = r->nitems - 1; k >= 0; k--)
        if (r->keys[k].kind == V_STR && r->keys[k].n == n && !memcmp(r->keys[k].s, key, n))
            return &r->vals[k];
    return NULL;
}

int truthy(const val *v) {
    if (!v) return 0;
    switch (v->kind) {
    case V_NONE: return 0;
    case V_BOOL: case V_INT: return v->i != 0;
    default: return v->n != 0;
    }
}

int is_int(const val *v) { return v && (v->kind == V_INT || v->kind == V_BOOL); }
