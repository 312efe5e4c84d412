"""fxc.sema.scalar (the folder's numpy-free conversions) computes what fxc.sema.rules and numpy
compute, on every base pair and on values chosen where the rules have edges."""
from __future__ import annotations

import math
import random

import numpy as np
import pytest

from fxc.sema import rules as R
from fxc.sema import scalar as S

BASES = ["bool", "int", "uint", "half", "float", "double"]
EDGES = [0, 1, -1, 7, 2**31 - 1, -2**31, 2**32 - 1, True, False, 0.5, -0.5, 2.5, -2.5, 0.1, 1e10,
         -1e10, 3.4e38, 3.5e38, -3.5e38, 1e-46, 1e300, float("nan"), float("inf"), float("-inf"),
         -0.0, 16777217.0, 4294967295.5, -2147483648.7]


def _same(a: object, b: object) -> bool:
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a):
        return math.isnan(b)
    return a == b and type(a) is type(b) and \
        (not isinstance(a, float) or math.copysign(1, a) == math.copysign(1, b))  # type: ignore[arg-type]


def _values(base: str) -> list[object]:
    """EDGES as values of ``base`` (what a Const of that base holds), as numpy makes them."""
    out = []
    for v in EDGES:
        try:
            with np.errstate(all="ignore"):
                out.append(np.array(v, dtype=R.dtype(base)).item())
        except (OverflowError, ValueError):
            pass                       # not a value of this base
    return out


@pytest.mark.parametrize("src", BASES)
@pytest.mark.parametrize("dst", BASES)
def test_convert_matches_rules(src: str, dst: str) -> None:
    for v in _values(src):
        with np.errstate(all="ignore"):
            want = R.convert(np.array(v, dtype=R.dtype(src)), dst).item()
        got = S.convert(v, src, dst)  # type: ignore[arg-type]
        assert _same(want, got), (src, dst, v, want, got)


@pytest.mark.parametrize("base", ["int", "uint"])
@pytest.mark.parametrize("op", ["+", "-", "*", "/", "%"])
def test_int_fold_matches_rules(base: str, op: str) -> None:
    """The numpy-free integer fold gives rules.binary(fold=True)'s answer: signed exact or
    INT_MIN out of range, unsigned wrapping, division truncating (a zero divisor is left to
    the numpy path, which raises)."""
    vals = _values(base)
    for a in vals:
        for b in vals:
            if op in ("/", "%") and b == 0:
                assert S.int_fold(op, int(a), int(b), base) is None
                continue
            want = R.binary(op, np.array(a, dtype=R.dtype(base)), np.array(b, dtype=R.dtype(base)),
                            base, fold=True).item()
            assert S.int_fold(op, int(a), int(b), base) == want, (op, base, a, b)


@pytest.mark.parametrize("base", BASES)
@pytest.mark.parametrize("op", ["-", "+", "!", "~"])
def test_unary_matches_rules(base: str, op: str) -> None:
    for v in _values(base):
        arr = np.array(v, dtype=R.dtype(base))
        try:
            want = R.unary(op, arr, base)
        except TypeError:
            with pytest.raises(TypeError):
                S.unary(op, v, base)  # type: ignore[arg-type]
            continue
        got, gbase = S.unary(op, v, base)  # type: ignore[arg-type]
        assert _same(want.item(), got), (op, base, v, want, got)
        # the result's base is the dtype rules gives it (so the next conversion agrees)
        assert R.dtype(gbase) == want.dtype or (gbase == "half" and want.dtype == np.float32)


def _float32_samples() -> list[float]:
    rng = random.Random(12)
    bits = [rng.getrandbits(32) for _ in range(4000)]
    vals = [float(np.uint32(b).view(np.float32)) for b in bits]
    for k in range(-149, 128):          # powers of two and their neighbours: the uneven gaps
        p = np.float32(2.0) ** k
        vals += [float(p), float(np.nextafter(p, np.float32(0))),
                 float(np.nextafter(p, np.float32(np.inf)))]
    vals += [float(np.float32(round(rng.uniform(-10, 10), rng.randint(0, 6))))
             for _ in range(2000)]
    vals += [0.1, 1 / 3, 1e-4, 9.99999e-5, 999999.94, 1e6, 1234567.0, 1e7, 1e16, 3.4028235e38,
             2.0 ** -12, -0.0]
    return [float(np.float32(v)) for v in vals if math.isfinite(float(np.float32(v)))]


def test_f32_rounds_as_numpy() -> None:
    rng = random.Random(5)
    for v in [rng.uniform(-1e39, 1e39) for _ in range(2000)] + [rng.uniform(-2, 2)
                                                                for _ in range(2000)] + EDGES:
        with np.errstate(all="ignore"):
            want = float(np.float32(v))
        assert _same(want, S.f32(float(v))), v


def _digits(text: str) -> tuple[str, int]:
    """(significant digits, decimal exponent of the first) of a decimal text."""
    mant, _, e = text.lower().partition("e")
    whole, _, frac = mant.lstrip("-").partition(".")
    digits = (whole + frac).lstrip("0")
    lead = len(whole.lstrip("0")) - 1 if whole.lstrip("0") else \
        -(len(frac) - len(frac.lstrip("0"))) - 1
    return digits.rstrip("0"), lead + int(e or 0)


def test_f32_str_has_numpys_shortest_digits() -> None:
    # numpy's Dragon4 in "unique" mode: the fewest digits that read back, the nearest of them
    bad = []
    for v in [x for x in _float32_samples() if x != 0]:   # zero: test_f32_str_form
        ours = S.f32_str(v)
        want = np.format_float_scientific(np.float32(v), unique=True, trim="-")
        if _digits(ours) != _digits(want) or float(np.float32(float(ours))) != v or \
                ours.startswith("-") != (math.copysign(1, v) < 0):
            bad.append((v, want, ours))
    assert not bad, bad[:5]


@pytest.mark.parametrize("v, text", [
    (0.1, "0.1"), (1.0, "1.0"), (-0.0, "-0.0"), (100.0, "100.0"), (0.00011, "0.00011"),
    (999999.94, "999999.94"), (1e6, "1e+06"), (1234567.0, "1.234567e+06"), (1e-4, "1e-04"),
    (2.0 ** -12, "0.00024414062"), (3.4028235e38, "3.4028235e+38"), (1e-45, "1e-45")])
def test_f32_str_form(v: float, text: str) -> None:
    # positional for 1e-4 <= |x| < 1e6, else scientific: str(numpy.float32) in numpy 2, which
    # wrote the GLSL goldens before the folder stopped importing numpy
    assert S.f32_str(float(np.float32(v))) == text


def test_f32_plain_kept_per_value_is_the_plain_rule():
    """``f32_plain`` keeps its answers per value: the kept answer is the computed one, and
    0.0/-0.0 (equal keys) and NaN (no key) are never answered from the memo."""
    import math
    values = [0.1, 1.0, 0.5, 1 / 3, 3.4028235677973366e38, 1e39, -1e39, 1e-45, 123456.789]
    for v in values + values:
        assert repr(S.f32_plain(v)) == repr(S._f32_plain(v))
    for z in (0.0, -0.0, 0.0, -0.0):
        assert math.copysign(1.0, S.f32_plain(z)) == math.copysign(1.0, z)
    assert math.isnan(S.f32_plain(math.nan))
    assert S.f32_plain(0.1) == 0.1 and S.f32_plain(1 / 3) == 0.33333334
