"""The output merger of the float64 reference: target formats, blending, depth and alpha tests.

Input:  fragment colours (N, 4) float64, stored target values, D3D9 render states (the
        effective ``fxc.runtime.states.RenderState`` values), a ``FormatInfo``.
Output: the values a target holds after the write.
Invariants: the rules below are the runtime's (D3D9 blend factors and operations, GL's source
        clamp), each written once here for the reference; a unorm target never holds a value
        outside [0, 1].

Rules: unorm formats clamp to [0, 1] (the format's meaning, also in the ideal mode) and, when
emulated, round to their step; float formats keep the value or, emulated, round to fp16/fp32
(nearest even). GL clamps the source colour of unorm targets before blending. Blend factors and
operations are D3D9's (D3DBLEND, D3DBLENDOP; BOTHSRCALPHA/BOTHINVSRCALPHA expanded as the
runtime does; SeparateAlphaBlendEnable selects the alpha factors).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

from fxc.runtime.formats import FormatInfo
from fxc.runtime.states import as_bool, as_enum, color4


def unorm_bits(fmt: FormatInfo) -> int | None:
    if fmt.dtype == "f1":
        return 8
    if fmt.dtype == "nu2":
        return 16
    return None


def store(values: np.ndarray, fmt: FormatInfo, emulate: bool) -> np.ndarray:
    """What a target of ``fmt`` holds after writing ``values``: unorm formats clamp to [0, 1]
    (always: that is the format's meaning) and, emulated, round to their step; float formats
    keep the value or, emulated, round to fp16/fp32."""
    v = np.asarray(values, np.float64)
    bits = unorm_bits(fmt)
    if bits is not None:
        v = np.clip(np.nan_to_num(v, nan=0.0), 0.0, 1.0)
        if emulate:
            scale = float((1 << bits) - 1)
            v = np.rint(v * scale) / scale
        return v
    if emulate:
        with np.errstate(all="ignore"):
            v = v.astype(np.float16 if fmt.dtype == "f2" else np.float32).astype(np.float64)
    return v


def readback(img: np.ndarray, fmt: FormatInfo) -> np.ndarray:
    """A target as glReadPixels(RGBA) returns it: channels the format lacks read (0, 0, 1)."""
    out = img.copy()
    c = fmt.components
    if c < 4:
        out[..., c:3] = 0.0
        out[..., 3] = 1.0
    return out


# --------------------------------------------------------------------------------------------
# Blending (D3D9 D3DBLEND / D3DBLENDOP)


def _factor(name: str, src: np.ndarray, dst: np.ndarray, const: np.ndarray,
            alpha: bool) -> np.ndarray:
    one = np.ones_like(src)
    sa, da = src[:, 3:4], dst[:, 3:4]
    table = {
        "ZERO": 0 * one, "ONE": one, "SRCCOLOR": src, "INVSRCCOLOR": 1 - src,
        "SRCALPHA": sa * one, "INVSRCALPHA": (1 - sa) * one, "DESTALPHA": da * one,
        "INVDESTALPHA": (1 - da) * one, "DESTCOLOR": dst, "INVDESTCOLOR": 1 - dst,
        "BLENDFACTOR": const * one, "INVBLENDFACTOR": (1 - const) * one,
    }
    if name == "SRCALPHASAT":
        f = np.minimum(sa, 1 - da) * one
        f[:, 3] = 1.0
        return f
    return table.get(name, one)


def _op(name: str, s: np.ndarray, d: np.ndarray, fs: np.ndarray, fd: np.ndarray) -> np.ndarray:
    if name == "SUBTRACT":
        return s * fs - d * fd
    if name == "REVSUBTRACT":
        return d * fd - s * fs
    if name == "MIN":
        return np.minimum(s, d)
    if name == "MAX":
        return np.maximum(s, d)
    return s * fs + d * fd


def enum(v: Any) -> str:
    return as_enum(v).replace("_", "")


def blend(states: dict[str, Any], src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    s_, d_ = enum(states["SrcBlend"]), enum(states["DestBlend"])
    if s_ == "BOTHSRCALPHA":
        s_, d_ = "SRCALPHA", "INVSRCALPHA"
    elif s_ == "BOTHINVSRCALPHA":
        s_, d_ = "INVSRCALPHA", "SRCALPHA"
    op = enum(states["BlendOp"])
    if as_bool(states["SeparateAlphaBlendEnable"]):
        sa, da, opa = enum(states["SrcBlendAlpha"]), enum(states["DestBlendAlpha"]), \
            enum(states["BlendOpAlpha"])
    else:
        sa, da, opa = s_, d_, op
    const = np.array(color4(states["BlendFactor"]), np.float64)[None, :]
    rgb = _op(op, src, dst, _factor(s_, src, dst, const, False), _factor(d_, src, dst, const, False))
    a = _op(opa, src, dst, _factor(sa, src, dst, const, True), _factor(da, src, dst, const, True))
    out = rgb.copy()
    out[:, 3] = a[:, 3]
    return out


def _never(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.zeros(np.shape(a), bool)


def _always(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.ones(np.shape(a), bool)


# D3DCMPFUNC as numpy comparisons of (fragment value, stored value).
CMP: dict[str, Callable[[np.ndarray, np.ndarray], np.ndarray]] = {
    "NEVER": _never, "LESS": np.less, "EQUAL": np.equal, "LESSEQUAL": np.less_equal,
    "GREATER": np.greater, "NOTEQUAL": np.not_equal, "GREATEREQUAL": np.greater_equal,
    "ALWAYS": _always}


def srgb_encode(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c >= 0.0031308, 1.055 * np.power(c, 1.0 / 2.4) - 0.055, c * 12.92)
