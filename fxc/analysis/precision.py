"""Where float32 evaluation loses precision against float64, attributed to source expressions.

Input:  two ``Interpreter.record`` maps of the same entry run on the same (float32-exact)
        inputs, one by a float32 interpreter and one by a float64 interpreter, and a bit
        threshold N.
Output: ``Finding`` per source expression that is the ORIGIN of a loss: on some lane its
        float32 value lost more than N bits against float64 while none of its direct operands
        (sub-expressions) had lost more than N bits there. So ``1 - cos(x)`` is reported at the
        subtraction (cos(x) itself is accurate), and what the lost bits then flow into is not
        reported again. ``fxc.analysis.stable_forms`` gives the standard stable rewrite.
Invariants: a loss is reported once, at its origin (no direct operand over N bits on that lane),
        on each lane's first evaluation of the expression; both maps come from runs on the same
        inputs.

Bits lost on a lane: ``24 + log2(err / scale)`` clipped to [0, 24], with err the largest
component difference and scale the largest |component| of the float64 value (norm-wise, so a
vector's tiny component does not count as a loss of the vector); 24 = float32's significand.
Where float64 is below ``TINY`` and float32 is not (float64 0, float32 0.87: a branch or a
saturate went the other way) the scale is float32's and every bit is lost; both below ``TINY``
(float32 underflow of what is zero for shading) count as 0.
A float32 NaN/Inf where float64 is finite loses all 24 bits: it is a loss where float64's
value fits float32 (``length`` of a 1e38 vector, ``normalize`` of a 1e-38 one, ``acos`` of a
dot that rounded to 1 + 2^-23) or where ``stable_forms`` has a guard for its overflow
(``exp``); a result beyond float32's range (1e38 * 2) is a range issue, left to the NaN/Inf
report. An operand that is NaN/Inf in one precision only taints what uses it (a NaN that
``saturate`` turns into 0 is not reported again at the saturate), except at an intrinsic with
a domain (pow, sqrt, log, acos, asin): there a float32-only NaN from finite arguments is
reported even when rounding upstream pushed the argument out of the domain (``pow`` of a tiny
negative), because the clamp belongs at the call.
Not reported at: ``acos``/``asin`` of an argument clamped into [-1, 1] (``clamp(c, -1, 1)``,
``saturate``: the stable form itself, ``stable_forms.clamped_to_domain``), plain names, swizzles and indexing (selections: their value was computed,
and reported, elsewhere; a swizzle of a vector's cancelled components is missed), calls of user
functions (the loss is reported inside), and discontinuous functions (floor, step, texture
sampling, ...: an operand rounding difference flips their result without any arithmetic
instability). Values are compared at each lane's first evaluation of the expression (the first
loop iteration, the first call of a helper).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from fxc.analysis import stable_forms as _forms
from fxc.analysis.interp_track import Recorded
from fxc.front import ast
from fxc.sema.check import CheckedModule, FuncSym
from fxc.sema.consteval import NotConstant, evaluate

SIGNIFICAND = 24
FLT_MIN = float(np.finfo(np.float32).tiny)
FLT_MAX = float(np.finfo(np.float32).max)
# Values below this are zero for any shading purpose: float32 underflow there is not reported.
TINY = 1e-30
DISCONTINUOUS = {"floor", "ceil", "round", "trunc", "step", "sign", "any", "all", "clip"}


@dataclass(slots=True)
class Finding:
    expr: Any
    lanes: np.ndarray        # (N,) lanes where this expression is the origin of a loss
    bits: np.ndarray         # (N,) bits lost by this expression on each lane
    float32: np.ndarray      # (N, k)
    float64: np.ndarray      # (N, k)


def bits_lost(a32: np.ndarray, a64: np.ndarray, floor: float = TINY) -> np.ndarray:
    """(N,) bits of float32 significand lost by ``a32`` against ``a64`` (both (N, k)).

    0 where either is NaN/Inf or both are below ``floor`` (underflow of what is zero for
    shading). Where the float64 value is below ``floor`` but float32's is not (float64 says 0,
    float32 0.87), every bit is lost: the scale is then float32's own magnitude."""
    with np.errstate(all="ignore"):
        fin = np.isfinite(a32).all(axis=1) & np.isfinite(a64).all(axis=1)
        s64 = np.abs(a64).max(axis=1)
        s32 = np.abs(a32.astype(np.float64)).max(axis=1)
        scale = np.where((s64 >= floor) & (s64 > 0), s64, np.maximum(s64, s32))
        err = np.abs(a32.astype(np.float64) - a64).max(axis=1)
        bits = np.clip(SIGNIFICAND + np.log2(err / scale), 0, SIGNIFICAND)
    return np.where(fin & (scale >= floor) & (scale > 0), np.nan_to_num(bits, nan=0.0), 0.0)


def kind_of(v32: np.ndarray, v64: np.ndarray) -> str:
    """How a loss shows on one lane (``stable_forms`` kinds): 'NaN' / 'Inf' (float32 only),
    'collapse' (float32 is 0 where float64 is not), else 'rounding'."""
    if np.isnan(v32).any():
        return "NaN"
    if np.isinf(v32).any():
        return "Inf"
    if not np.any(v32) and np.any(v64):
        return "collapse"
    return "rounding"


def _children(e: Any) -> list[Any]:
    out: list[Any] = []
    for f in dataclasses.fields(e):
        v = getattr(e, f.name)
        for x in (v if isinstance(v, (tuple, list)) else (v,)):
            if hasattr(x, "span") and dataclasses.is_dataclass(x):
                out.append(x)
    return out


def _const(cm: CheckedModule, e: Any) -> float | None:
    """``e``'s value where the checker folded it to one number (``-1``, ``1.0``), else None."""
    c = cm.consts.get(id(e))
    if c is None:        # the checker folds ints only: float literals by the one evaluator
        try:
            v = evaluate(e)
        except NotConstant:
            return None
        return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else None
    vals = set(c.values)
    if len(vals) != 1:
        return None
    v = next(iter(vals))
    # float constants are float32 (numpy) scalars, ints Python ints; a bool is not a bound
    return None if isinstance(v, (bool, np.bool_)) else float(v)


def _reportable(e: Any, cm: CheckedModule) -> bool:
    if isinstance(e, (ast.Ident, ast.MethodCall, ast.Member, ast.Index)):
        return False
    if isinstance(e, ast.Call):
        if isinstance(cm.calls.get(id(e)), FuncSym):
            return False
        if _forms.clamped_to_domain(e, lambda x: _const(cm, x)):
            return False
        return e.name not in DISCONTINUOUS and not e.name.startswith("tex")
    return True


def attribute(rec32: dict[int, Recorded], rec64: dict[int, Recorded], threshold: float,
              cm: CheckedModule) -> list[Finding]:
    """The expressions where a loss of more than ``threshold`` bits starts (module doc)."""
    lost: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    for k, r32 in rec32.items():
        r64 = rec64.get(k)
        if r64 is None or r64.value.shape != r32.value.shape:
            continue
        both = r32.have & r64.have
        fin32 = np.isfinite(r32.value).all(axis=1)
        fin64 = np.isfinite(r64.value).all(axis=1)
        # float32 NaN/Inf where float64 has a finite answer: every bit is lost
        bad32 = both & ~fin32 & fin64
        bits = np.where(both, bits_lost(r32.value, r64.value), 0.0)
        bits = np.where(bad32, float(SIGNIFICAND), bits)
        # an underflowed operand that a later product scales back up is still tainted
        raw = np.where(both, bits_lost(r32.value, r64.value, 0.0), 0.0)
        taint = (raw > threshold) | (both & (fin32 != fin64))
        lost[k] = (both, bits, taint, bad32, fin32)
    out: list[Finding] = []
    for k, (both, bits, _t, bad32, _f) in lost.items():
        e = rec32[k].expr
        over = both & (bits > threshold)
        if not over.any() or not _reportable(e, cm):
            continue
        name = e.name if isinstance(e, ast.Call) else ""
        with np.errstate(all="ignore"):
            fits = np.abs(rec64[k].value).max(axis=1) <= FLT_MAX
        # A float32-only Inf/NaN is a loss where float64's answer fits float32 (length of a
        # 1e38 vector is 1.7e38) or where a standard guard exists (exp overflow); otherwise it
        # is a range issue, the NaN/Inf table's.
        over &= ~bad32 | fits | _forms.overflow_guard(name)
        clean = np.ones_like(over)
        finite_args = np.ones_like(over)
        for c in _children(e):
            if id(c) in lost:
                clean &= ~lost[id(c)][2]
                finite_args &= lost[id(c)][4] | ~lost[id(c)][0]
        # An intrinsic with a domain (pow, sqrt, acos, ...) whose float32 result alone is NaN
        # from finite arguments is reported at the call even when rounding upstream put the
        # argument outside the domain: the clamp belongs there.
        dom = bad32 & finite_args if _forms.domain(name) is not None else np.zeros_like(over)
        over &= clean | dom
        if over.any():
            out.append(Finding(e, over, bits, rec32[k].value, rec64[k].value))
    return out


