"""``fxc.sema.rules`` on one Python value, without numpy: the constant folder's common cases.

Input:  a Python ``bool``/``int``/``float`` holding a value of an HLSL base (``bool``, ``int``,
        ``uint``, ``half``, ``float``, ``double``), and the base to convert it to.
Output: the Python value ``rules.convert(numpy.array(v, dtype(src)), dst).item()`` gives, and
        ``str(numpy.float32(x))`` as text (``f32_str``), and the float32 value of a float as
        the shortest decimal that reads back as it (``f32_plain``: ``0.1``, kept per value).

Why: most constants a compile folds are literals, ``{ }`` lists and constructors of them, and
numpy's import costs more than the rest of a small compile's front end. These functions
compute the same values as ``rules`` (tests/sema/test_scalar.py compares them on many values,
and on every float32 power of two, where the shortest text is hardest), so the folder uses
them first and reaches for numpy only for operators and intrinsics.

Invariants:
- ``f32(x)`` rounds to nearest, ties to even, as a C ``(float)`` cast and numpy do; a value
  past float32's range becomes +-inf (numpy's result; ``struct`` would raise).
- Results have numpy's ``.item()`` types: bool for bool, int for int/uint, float otherwise.
"""
from __future__ import annotations

import functools
import math
import struct

FLOAT_BASES = ("half", "float", "double")
_F32 = struct.Struct("<f")
_INT_RANGE = {"int": (-2**31, 2**31 - 1), "uint": (0, 2**32 - 1)}


def f32(x: float) -> float:
    """``x`` rounded to float32, as a Python float."""
    try:
        return float(_F32.unpack(_F32.pack(x))[0])
    except OverflowError:               # rounds past FLT_MAX: numpy gives inf
        return math.copysign(math.inf, x)


def convert(v: bool | int | float, src: str, dst: str) -> bool | int | float:
    """A value of base ``src`` converted to base ``dst`` (``rules.convert``'s rules)."""
    if dst == "bool":
        return bool(v != 0)
    if dst in _INT_RANGE:
        if src in FLOAT_BASES:
            x = float(v)
            lo, hi = _INT_RANGE[dst]
            if math.isnan(x):
                return 0
            if math.isinf(x):
                return hi if x > 0 else lo
            return max(lo, min(hi, math.trunc(x)))
        u = int(v) & 0xFFFFFFFF         # int <-> uint (and bool) keep the low 32 bits
        return u if dst == "uint" or u < 2**31 else u - 2**32
    if dst == "double":
        return float(v)
    return f32(float(v))


def int_fold(op: str, a: int, b: int, base: str) -> int | None:
    """``a op b`` for folding, on int or uint scalars (``rules.binary(..., fold=True)``'s
    rules): signed ``+ - *`` exact, INT_MIN out of range (d3dcompiler); uint wraps; ``/``
    and ``%`` truncate toward zero (INT_MIN / -1 wraps back to INT_MIN). None for a zero
    divisor and the operators this twin does not cover (the numpy path decides those)."""
    if op not in ("+", "-", "*", "/", "%") or base not in ("int", "uint"):
        return None
    if op in ("/", "%"):
        if b == 0:
            return None
        q = abs(a) // abs(b) * (1 if (a < 0) == (b < 0) else -1)
        r = q if op == "/" else a - b * q
        return r & 0xFFFFFFFF if base == "uint" else int(convert(r, "uint", "int"))
    r = a + b if op == "+" else (a - b if op == "-" else a * b)
    if base == "uint":
        return r & 0xFFFFFFFF
    return r if -2**31 <= r <= 2**31 - 1 else -2**31


def unary(op: str, v: bool | int | float, base: str) -> tuple[bool | int | float, str]:
    """``op v`` on a value of ``base``: the result and its base (``rules.unary``'s rules:
    bool operands of ``-``/``~`` compute in int). TypeError for ``~`` on a float."""
    if op == "!":
        return v == 0, "bool"
    if base == "bool" and op in ("-", "~"):
        v, base = int(v), "int"
    if op == "+":
        return v, base
    if op == "-":
        if base in FLOAT_BASES:
            return -v, base
        return convert(-int(v), "int", base), base        # wraps: -INT_MIN == INT_MIN
    if op == "~":
        if base in FLOAT_BASES:
            raise TypeError("'~' on a float")
        return convert(~int(v), "int", base), base
    raise ValueError(f"unary operator '{op}'")


def f32_str(x: float) -> str:
    """``str(numpy.float32(x))`` for a finite float32 value ``x``: the fewest significant
    digits that read back as the same float32 (of those, the nearest to ``x``), positional
    for 1e-4 <= |x| < 1e16 (``0.1``, ``1.0``, ``123456.0``), else scientific (``1e-05``,
    ``1.5e+16``)."""
    if x == 0:
        return "-0.0" if math.copysign(1.0, x) < 0 else "0.0"
    digits, exp = _shortest(abs(x))
    sign = "-" if x < 0 else ""
    if 1e-4 <= abs(x) < 1e6:
        if exp >= 0:
            whole = digits[:exp + 1].ljust(exp + 1, "0")
            frac = digits[exp + 1:] or "0"
        else:
            whole, frac = "0", "0" * (-exp - 1) + digits
        return f"{sign}{whole}.{frac}"
    mant = digits[0] + ("." + digits[1:] if len(digits) > 1 else "")
    return f"{sign}{mant}e{'+' if exp >= 0 else '-'}{abs(exp):02d}"


# Pure in ``x``, and the same few values (1.0, 0.5, a pass's constants) come back in every
# effect a process compiles; a miss tries up to 27 formattings. ``x`` > 0, so 0.0 and -0.0
# (equal keys) never meet here.
@functools.lru_cache(maxsize=4096)
def _shortest(x: float) -> tuple[str, int]:
    """(significant digits without trailing zeros, decimal exponent of the first) of the
    shortest decimal that rounds back to float32 ``x`` > 0; of several of that length, the
    nearest to ``x`` (numpy's Dragon4 "unique" mode). The correctly rounded n-digit decimal
    (Python's formatting, ties to even) is the nearest of its length, so it is tried first;
    next to a power of two (where the gap below is half the gap above) it can miss while its
    neighbour on the other side of ``x`` rounds back, so the neighbours are tried next (the
    one on its own side cannot: it is further out than it)."""
    for n in range(1, 10):
        m, _, e = f"{x:.{n - 1}e}".partition("e")
        exp = int(e)
        base = int(m.replace(".", ""))
        for c in (base, base - 1, base + 1):
            if c > 0 and f32(float(f"{c}e{exp - n + 1}")) == x:
                text = str(c)
                # a neighbour of 99..9 may have n + 1 digits (100..0): the exponent moves up
                return text.rstrip("0") or "0", exp + len(text) - n
    raise ValueError(f"{x!r} is not a float32 value")


def f32_plain(x: float) -> float:
    """A float32 value as the shortest decimal that reads back as it (0.1, not 0.100000001)."""
    if x == 0 or x != x:
        return _f32_plain(x)     # 0.0 and -0.0 are equal keys, and NaN is no key: not kept
    return _f32_plain_kept(x)


def _f32_plain(x: float) -> float:
    f = f32(x)
    if not math.isfinite(f):
        return f
    s = float(f32_str(f))
    return s if f32(s) == f else f


# Pure in ``x``: every float component of every initial value, annotation and state value
# the effect model folds (fxc.sema.consteval.evaluate) comes here, and the same few (0.0,
# 1.0, 0.5 ...) come back in every effect a process builds.
_f32_plain_kept = functools.lru_cache(maxsize=4096)(_f32_plain)
