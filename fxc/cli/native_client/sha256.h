/* SHA-256 (FIPS 180-4), so that the native client needs no library for handover.digest.

Input:  data[0:n].
Output: its lowercase hex digest, 64 digits and a NUL, into out[65] (hashlib's hexdigest).
Invariants: tests/cli/test_native_client.py compares the client's server names, made with it,
        to Python's in many environments (different lengths of input, padding in one block
        or two).
*/
#ifndef FXC_NATIVE_SHA256_H
#define FXC_NATIVE_SHA256_H

#include <stddef.h>

void sha256_hex(const char *data, size_t n, char out[65]);

#endif
