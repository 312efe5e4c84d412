"""The HLSL intrinsics and texture-object methods for ``fxc.analysis.interp``, in numpy.

Input:  the interpreter, the ``ast.Call``/``ast.MethodCall``, and the signature the checker
        chose (``intrinsics.Sig`` / ``methods.MethodSig``): arguments are converted to the
        signature's parameter types before the function is applied.
Output: the result value (shape per the module docstring of ``fxc.analysis.interp``); ``out``
        arguments are stored under the current lane mask.
Invariants: what an intrinsic computes is its ``TABLE`` row's ``ref``, never a second definition
        here; arguments are converted to the checker's chosen signature before it applies;
        ``out`` stores and ``clip`` respect the lane mask.

What each intrinsic computes is its row's ``ref`` in ``fxc.sema.intrinsics.TABLE`` (the same
definition the constant folder and the GLSL lowering follow); this module adds what needs the
interpreter's state: storing ``out`` arguments, ``clip`` (the lane mask), the derivatives
(``ddx``/``ddy``/``fwidth`` and their coarse/fine forms: ``fxc.analysis.quad`` when the lanes
are 2x2 quads, ``Interpreter.run(..., quads=True)``; otherwise the table's 0) and texture
sampling (the ``Sampler``, with a ``Lod`` saying what each form gives: explicit level, bias,
explicit gradients, or the quad's coarse derivatives of the coordinate for the implicit forms).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from fxc.analysis import quad
from fxc.analysis.interp_sampler import Lod
from fxc.front import ast
from fxc.sema import intrinsics as I
from fxc.sema.types import Numeric, ObjectType

if TYPE_CHECKING:
    from fxc.analysis.interp import Interpreter


class InterpError(Exception):
    """A construct the interpreter does not evaluate (reported by callers, never a crash)."""


def _texture_of(interp: "Interpreter", ref: Any) -> str | None:
    return interp.texture_of(getattr(ref, "name", ""))


def implicit_lod(interp: "Interpreter", coord: np.ndarray, bias: np.ndarray | None = None
                 ) -> Lod | None:
    """The ``Lod`` of an implicit-level sampling call at ``coord`` (N, k): the quad's coarse
    derivatives of the coordinate (GPUs compute the level once per quad), or None (level 0)
    where the lanes are not quads."""
    if not interp.quads:
        return None if bias is None else Lod(bias=bias)
    c = np.asarray(coord, np.float64)
    return Lod(bias=bias, ddx=quad.ddx(c), ddy=quad.ddy(c))


def _tex(interp: "Interpreter", name: str, args: list[Any], kind: str) -> np.ndarray:
    s = args[0]
    coord = np.asarray(args[1])
    n = {"1D": 1, "2D": 2, "3D": 3, "CUBE": 3}[kind]
    lod: Lod | None
    form = name[len({"1D": "tex1D", "2D": "tex2D", "3D": "tex3D", "CUBE": "texCUBE"}[kind]):]
    if form == "proj":
        with np.errstate(all="ignore"):
            c = coord[:, :n] / coord[:, 3:4]
        lod = implicit_lod(interp, c)     # the derivatives of the projected coordinate (GL)
    elif form == "lod":
        c = coord[:, :n]
        lod = Lod(level=np.asarray(coord[:, 3], np.float64))
    elif form == "bias":
        c = coord[:, :n]
        lod = implicit_lod(interp, c, np.asarray(coord[:, 3], np.float64))
    elif len(args) == 4:                  # tex2Dgrad(s, t, ddx, ddy), tex2D(s, t, ddx, ddy)
        c = coord[:, :n]
        lod = Lod(ddx=np.asarray(args[2], np.float64), ddy=np.asarray(args[3], np.float64))
    else:
        c = coord[:, :n]
        lod = implicit_lod(interp, c)
    return np.asarray(interp.sampler(s.name, _texture_of(interp, s), kind, c, lod),
                      dtype=interp.f)


def call(interp: "Interpreter", e: ast.Call, intr: Any, sig: Any) -> Any:
    name = intr.name
    args: list[Any] = []
    for i, a in enumerate(e.args):
        pt = sig.params[i] if i < len(sig.params) else interp.type_of(a)
        if i in sig.outs:
            args.append(None)
            continue
        args.append(interp.value(a) if isinstance(pt, Numeric) else interp.ev(a))
    nums = [a for a in args if isinstance(a, np.ndarray)]
    res = sig.result
    with np.errstate(all="ignore"):
        r = _apply(interp, e, name, args, sig)
    if r is None:
        return None
    if isinstance(res, Numeric):
        r = np.asarray(r)
        if res.is_matrix:
            r = r.reshape(interp.n, res.rows, res.cols)
        else:
            r = r.reshape(interp.n, -1)
        r = interp._cast_base(r, res.base)
    interp._track(e, r, nums)
    return r


def _apply(interp: "Interpreter", e: ast.Call, name: str, args: list[Any], sig: Any) -> Any:
    if interp.quads and (name in quad.DERIVATIVES or name == "fwidth"):
        return quad.derivative(name, np.asarray(args[0]))
    row = I.TABLE.get(name)
    if row is not None and row.ref is not None:
        r = row.ref(args, sig, interp.profile)
        if isinstance(r, tuple):             # (result, out values): store the outs
            r, outs = r
            for i, val in enumerate(outs):
                if val is not None:
                    back = interp.cm.copy_back[id(e.args[i])]   # the checker's copy-out
                    interp.store(e.args[i], interp.convert(val, back.src, back.dst),
                                 interp.mask)
        return r
    if name == "clip":
        bad = (np.asarray(args[0]).reshape(interp.n, -1) < 0).any(axis=1)
        interp.discard(interp.mask & bad)
        return None
    for kind, stem in (("1D", "tex1D"), ("2D", "tex2D"), ("3D", "tex3D"), ("CUBE", "texCUBE")):
        if name.startswith(stem):
            return _tex(interp, name, args, kind)
    raise InterpError(f"intrinsic '{name}' is not interpreted")


def method(interp: "Interpreter", e: ast.MethodCall, sig: Any) -> Any:
    obj = interp.ev(e.object)
    ot = interp.type_of(e.object)
    assert isinstance(ot, ObjectType)
    kind = ot.kind or "2D"
    args: list[Any] = []
    for i, a in enumerate(e.args):
        if i in sig.outs:
            args.append(None)
            continue
        pt = sig.params[i] if i < len(sig.params) else None
        args.append(interp.value(a) if isinstance(pt, Numeric) else interp.ev(a))
    m = e.method
    tex = obj.name
    res = sig.result
    if m.startswith("Sample"):
        ss = args[0]
        coord = np.asarray(args[1])
        lod: Lod | None
        if m == "SampleLevel":
            lod = Lod(level=np.asarray(args[2], np.float64)[:, 0])
        elif m == "SampleCmpLevelZero":
            lod = Lod(level=np.zeros(interp.n))
        elif m == "SampleGrad":
            lod = Lod(ddx=np.asarray(args[2], np.float64), ddy=np.asarray(args[3], np.float64))
        else:                              # Sample, SampleBias, SampleCmp
            lod = implicit_lod(interp, coord, np.asarray(args[2], np.float64)[:, 0]
                               if m == "SampleBias" else None)
        r = np.asarray(interp.sampler(ss.name, tex, kind if kind in ("1D", "2D", "3D", "CUBE")
                                      else "2D", coord, lod), dtype=interp.f)
        if m.startswith("SampleCmp"):
            ref = np.asarray(args[2]).reshape(interp.n, 1)
            r = (ref <= r[:, :1]).astype(interp.f)   # LESSEQUAL comparison of the red channel
    elif m == "Load":
        fetch = getattr(interp.sampler, "fetch", None)
        loc = np.asarray(args[0])
        r = fetch(tex, loc) if fetch is not None else np.zeros((interp.n, 4), interp.f)
        r = np.asarray(r, dtype=interp.f)
    elif m == "GetDimensions":
        size_fn = getattr(interp.sampler, "size", None)
        w, h = size_fn(tex) if size_fn is not None else (1, 1)
        outs = [i for i in sig.outs]
        # (width, height[, depth]) or, with a mip argument first, (..., levels): one level.
        dims = [w, h, 1]
        vals = dims[:len(outs)] if len(e.args) == len(outs) else dims[:len(outs) - 1] + [1]
        for i, val in zip(outs, vals):
            back = interp.cm.copy_back[id(e.args[i])]    # the checker's out conversion
            interp.store(e.args[i], interp.convert(interp.constant([val], back.src), back.src,
                                                   back.dst), interp.mask)
        return None
    else:
            raise InterpError(f"method '{m}' is not interpreted")
    if isinstance(res, Numeric):
        r = r[:, :res.size]
    interp._track(e, r, [a for a in args if isinstance(a, np.ndarray)])
    return r

