"""A float64 reference interpreter of checked HLSL functions, vectorised over N lanes ("pixels").

Input:  a ``check.CheckedModule`` (``fxc.api.front_end(...).checked``), an entry function, its
        varying inputs by canonical semantic (``'TEXCOORD0'``, ``'NORMAL0'``, ``'POSITION0'``:
        arrays of shape (N, k)), uniform values by parameter name, and a texture sampler.
Output: ``Result``: the entry's outputs by canonical semantic (arrays (N, k)), the lanes that
        executed ``discard``/``clip``, and ``BadValue`` events: the source location where a lane
        FIRST became NaN or Inf from finite operands.

Value model (every value holds all N lanes):
- scalars and vectors are arrays (N, components) (a scalar is (N, 1)); matrices (N, rows, cols),
  HLSL row by row (``M[i]`` is row i, ``mul(v, M)`` a row vector times M, translation in row 3);
- float types use the working dtype (float64 reference, or float32 to emulate GPU rounding);
  int/uint lanes are held as int64 but every operator and conversion computes them in 32 bits
  by ``fxc.sema.rules`` (the constant folder's rules: wrap-around, shifts by the low 5 bits,
  truncating division, saturating float -> int), bool is numpy bool;
- structs are ``StructValue`` (a dict of field values), arrays Python lists of element values,
  samplers/textures ``ObjectRef`` naming the global they are.
Values are never mutated in place: a store builds the new value and merges it with a lane mask.
Conversions are the checker's record (``cm.implicit``: the type each operand, argument or
value is used as; ``cm.op_types``: the type an operator computes in), the same record the GLSL
writer reads, so the two cannot disagree about where a conversion goes.

Control flow is executed for all lanes at once with lane masks (SIMT, like a GPU): ``if`` runs
both branches under complementary masks, ``?:`` evaluates both operands (each under its own
mask) and selects, ``return``/``discard``/``break``/``continue`` remove lanes from the current
mask. Loops run while any lane is active, up to ``iteration_cap`` iterations (default 1024);
lanes still looping at the cap stop there and a ``loop_capped`` note is recorded.

HLSL definitions followed (D3D docs "HLSL intrinsic functions"): ``fmod`` truncates
(``x - y*trunc(x/y)``), ``pow(x, y) = exp2(y*log2(x))`` (so pow(0, 0) and pow(-1, 2) are NaN,
as on GPUs), ``lerp(a, b, s) = a + s*(b - a)``, ``saturate`` maps NaN to 0, ``step(a, x) = x >= a``,
``smoothstep`` clamps then ``t*t*(3-2t)``, ``lit`` as documented, ``round`` ties to even
(SM4) or up (SM2/SM3, ``floor(x+0.5)``), ``reflect``/``refract``/``faceforward`` as documented,
``rsqrt(x) = 1/sqrt(x)``, ``rcp(x) = 1/x``, ``normalize(v) = v / length(v)``.
Not modelled: derivatives (``ddx``/``ddy``/``fwidth`` are 0: lanes are not quads), mip levels
(textures are sampled at level 0). ``noise`` is fxc's GLSL noise (fxc/sema/intrinsics.py ``_noise``).

Texture sampling goes through a ``Sampler`` callback: ``sampler(sampler_name, texture_name,
kind, coord (N, k), lod (N,) | None) -> (N, 4)``. ``ImageSampler`` is the default: nearest or
bilinear on numpy images (top row first, as fxc/program.py stores them) with wrap/clamp/mirror
addressing from the sampler's states; an unknown texture samples as (0.5, 0.5, 0.5, 1).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Protocol, Sequence

import numpy as np

from fxc.analysis import interp_intrinsics as II
from fxc.analysis.interp_intrinsics import InterpError
from fxc.front import ast
from fxc.sema import rules as R
from fxc.sema import semantics as S
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructType, Type

# --------------------------------------------------------------------------------------------
# Values and results


class StructValue(dict):
    """A struct value: field name -> value (copied, never mutated after construction)."""


@dataclass(frozen=True, slots=True)
class ObjectRef:
    """A sampler, texture or sampler-state value: the global it names."""
    name: str
    type: ObjectType


@dataclass(slots=True)
class BadValue:
    """A source location where lanes first became NaN or Inf from finite operands."""
    file: str
    line: int
    col: int
    text: str                 # the expression as written (expanded text, whitespace collapsed)
    kind: str                 # 'NaN' or 'Inf' (the first kind seen)
    function: str
    mask: np.ndarray = field(repr=False)    # (N,) lanes where this site produced a bad value
    first: np.ndarray = field(repr=False)   # (N,) lanes where it was the lane's first bad value

    @property
    def lanes(self) -> int:
        return int(self.mask.sum())

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(slots=True)
class Recorded:
    """The float value of one source expression, per lane at the lane's first evaluation
    (``Interpreter.record``: the float32/float64 comparison of ``fxc.analysis.precision``)."""
    expr: Any
    have: np.ndarray = field(repr=False)    # (N,) lanes that evaluated it
    value: np.ndarray = field(repr=False)   # (N, components) float64


@dataclass(slots=True)
class Result:
    outputs: dict[str, np.ndarray]          # canonical semantic -> (N, k) (COLOR0, POSITION0, ...)
    ret: Any                                # the entry's raw return value
    discarded: np.ndarray                   # (N,) lanes that executed discard / clip
    events: list[BadValue]
    notes: list[str] = field(default_factory=list)


class Sampler(Protocol):
    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: np.ndarray | None) -> np.ndarray: ...


@dataclass(frozen=True, slots=True)
class BoundGlobal:
    """A compile argument that names a global (``compile vs_3_0 VS(WorldITXf)``): the uniform
    parameter takes that global's value."""
    name: str


# --------------------------------------------------------------------------------------------
# Semantics of an entry's interface (flattened by fxc.sema.semantics, the one reading)

InputSlot = S.Varying


def entry_inputs(f: FuncSym) -> list[S.Varying]:
    """The varying inputs of ``f`` that carry values (numeric, with a semantic)."""
    return S.varyings(S.entry_inputs(f))


def entry_outputs(f: FuncSym) -> list[S.Varying]:
    return S.varyings(S.entry_outputs(f))


# --------------------------------------------------------------------------------------------
# The default sampler


@dataclass(slots=True)
class ImageSampler:
    """Nearest/bilinear sampling of numpy images (H, W, C), top row first (D3D order).

    ``images`` is keyed by texture or sampler name; ``states`` by sampler name holds lower-case
    state names to upper-case values (``minfilter: LINEAR``, ``addressu: CLAMP``); D3D9's
    defaults are POINT filtering and WRAP addressing. ``filter`` overrides every sampler."""
    images: dict[str, np.ndarray] = field(default_factory=dict)
    states: dict[str, dict[str, str]] = field(default_factory=dict)
    filter: str | None = None           # 'nearest' | 'linear' | None (per sampler states)
    missing: tuple[float, ...] = (0.5, 0.5, 0.5, 1.0)

    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: np.ndarray | None) -> np.ndarray:
        img = self.images.get(texture or "") if texture else None
        if img is None:
            img = self.images.get(sampler)
        n = coord.shape[0]
        if img is None or kind in ("3D", "CUBE"):
            return np.broadcast_to(np.array(self.missing, coord.dtype), (n, 4)).copy()
        img = np.asarray(img, dtype=np.float64)
        if img.ndim == 2:
            img = img[:, :, None]
        if img.shape[2] < 4:   # missing channels read as 0, alpha as 1 (D3D formats)
            pad = np.zeros(img.shape[:2] + (4 - img.shape[2],))
            if img.shape[2] <= 3:
                pad[..., -1] = 1.0
            if img.shape[2] == 1:   # one-channel images read as (r, r, r, 1)? D3D L8 does.
                img = np.concatenate([img, img, img, np.ones(img.shape[:2] + (1,))], axis=2)
            else:
                img = np.concatenate([img, pad], axis=2)
        st = self.states.get(sampler, {})
        filt = self.filter or ("linear" if "LINEAR" in (st.get("minfilter", "") + st.get(
            "magfilter", "") + st.get("filter", "")) or "ANISOTROPIC" in st.get("minfilter", "")
            else "nearest")
        u = coord[:, 0].astype(np.float64)
        v = coord[:, 1].astype(np.float64) if coord.shape[1] > 1 else np.full(n, 0.5)
        h, w = img.shape[:2]
        au, av = st.get("addressu", "WRAP"), st.get("addressv", "WRAP")
        with np.errstate(all="ignore"):
            u = np.nan_to_num(u, nan=0.0, posinf=0.0, neginf=0.0)
            v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
            if filt == "nearest":
                x = _address(np.floor(u * w), w, au)
                y = _address(np.floor(v * h), h, av)
                out = img[y, x]
            else:
                fx, fy = u * w - 0.5, v * h - 0.5
                x0, y0 = np.floor(fx), np.floor(fy)
                ax, ay = (fx - x0)[:, None], (fy - y0)[:, None]
                xa, xb = _address(x0, w, au), _address(x0 + 1, w, au)
                ya, yb = _address(y0, h, av), _address(y0 + 1, h, av)
                out = ((img[ya, xa] * (1 - ax) + img[ya, xb] * ax) * (1 - ay)
                       + (img[yb, xa] * (1 - ax) + img[yb, xb] * ax) * ay)
        return out.astype(coord.dtype)

    def _image(self, texture: str) -> np.ndarray | None:
        img = self.images.get(texture)
        return None if img is None else np.asarray(img, dtype=np.float64).reshape(
            img.shape[0], img.shape[1], -1)

    def size(self, texture: str) -> tuple[int, int]:
        img = self._image(texture)
        return (1, 1) if img is None else (img.shape[1], img.shape[0])

    def fetch(self, texture: str, loc: np.ndarray) -> np.ndarray:
        """``Texture2D.Load(int3(x, y, mip))``: texel (x, y) of level 0 (0 outside)."""
        img = self._image(texture)
        n = loc.shape[0]
        if img is None:
            return np.broadcast_to(np.array(self.missing), (n, 4)).copy()
        x, y = loc[:, 0].astype(np.int64), loc[:, 1].astype(np.int64)
        inside = (x >= 0) & (y >= 0) & (x < img.shape[1]) & (y < img.shape[0])
        out = np.zeros((n, 4))
        c = min(img.shape[2], 4)
        out[inside, :c] = img[y[inside], x[inside], :c]
        return out


def _address(i: np.ndarray, n: int, mode: str) -> np.ndarray:
    i = np.clip(i, -2**40, 2**40).astype(np.int64)
    if mode == "CLAMP" or mode == "BORDER":
        return np.clip(i, 0, n - 1)
    if mode == "MIRROR":
        p = np.mod(i, 2 * n)
        return np.where(p < n, p, 2 * n - 1 - p)
    return np.mod(i, n)


# --------------------------------------------------------------------------------------------
# The interpreter


@dataclass(slots=True)
class _Frame:
    func: FuncSym
    env: dict[VarSym, Any]
    ret: Any
    returned: np.ndarray


@dataclass(slots=True)
class _Jump:
    """A loop or switch: lanes that left by break (and, for loops, by continue)."""
    broken: np.ndarray
    continued: np.ndarray
    is_loop: bool


_EXTREME_BIG = 3.4028234663852886e38


def _sm_major(profile: str) -> int:
    """``ps_3_0`` -> 3 (4 when the profile does not say)."""
    p = profile.lower()
    return int(p[3]) if len(p) > 3 and p[3].isdigit() else 4


class Interpreter:
    """Evaluates functions of one checked module; see the module docstring."""

    def __init__(self, checked: CheckedModule, *, precision: str = "float64",
                 uniforms: dict[str, Any] | None = None, sampler: Sampler | None = None,
                 iteration_cap: int = 1024, profile: str = "ps_3_0",
                 track: bool = True, effect: Any = None, half: bool = False) -> None:
        if precision not in ("float64", "float32"):
            raise ValueError("precision must be 'float64' or 'float32'")
        self.cm = checked
        # sampler -> texture and sampler states: the Effect's (one resolution, fxc.effect.build);
        # without one it is built from the checked module, its diagnostics dropped.
        if effect is None:
            from fxc.diagnostics import Diagnostics
            from fxc.effect.build import build_effect
            effect = build_effect(checked.module, Diagnostics(), checked=checked)
        self.samplers: dict[str, Any] = {smp.name: smp for smp in effect.samplers}
        self.f = np.float64 if precision == "float64" else np.float32
        # ``half=True``: values of half types (half, min16float, min10float) are fp16, rounded
        # after every operation (D3D9's _pp, ESSL mediump at 16 bits); else they are ``self.f``
        self.h = np.float16 if half else self.f
        self.uniform_values = dict(uniforms or {})
        self.sampler = sampler if sampler is not None else self.default_sampler()
        self.cap = iteration_cap
        self.profile = profile
        self.track = track
        self.sm = checked.module.source_map
        self.n = 0
        # id(expr) -> its values, when set to a dict (off by default: it copies every value).
        self.record: dict[int, Recorded] | None = None
        # Called after each loop iteration as hook(loop, k, lanes that ran it, False) and once
        # when the loop ends as hook(loop, k, lanes that entered it, True) (fxc.analysis.iterations)
        self.loop_hook: Callable[[Any, int, np.ndarray, bool], None] | None = None

    # --- public -------------------------------------------------------------------------
    @classmethod
    def for_effect(cls, effect: Any, **kw: Any) -> "Interpreter":
        """An interpreter over an ``Effect`` from ``fxc.load``: uniforms default to the effect's
        parameter initial values (``uniforms=`` entries override them)."""
        values = {p.name: p.initial for p in effect.parameters
                  if p.initial is not None and not isinstance(p.initial, str)}
        values.update(kw.pop("uniforms", None) or {})
        return cls(effect._compilation.checked, uniforms=values, effect=effect, **kw)

    def texture_of(self, sampler: str) -> str | None:
        """The texture a sampler global samples (``Texture = <t>`` in its state block)."""
        smp = self.samplers.get(sampler)
        return smp.texture if smp is not None else None

    def default_sampler(self) -> ImageSampler:
        """ImageSampler keyed by the Effect's sampler states (lower-case names, upper-case
        values: ``minfilter: LINEAR``, ``addressu: CLAMP``)."""
        st = {name: {k.lower(): str(v).upper() for k, v in smp.states.items()}
              for name, smp in self.samplers.items()}
        return ImageSampler(states=st)

    def function(self, name: str) -> FuncSym:
        fs = [f for f in self.cm.function(name) if f.decl.body is not None]
        if not fs:
            raise InterpError(f"no function '{name}' with a body")
        return fs[0]

    def run(self, entry: str | FuncSym, inputs: dict[str, Any], n: int,
            bound: Sequence[Any] = (), profile: str | None = None) -> Result:
        """Evaluate ``entry`` over ``n`` lanes. ``inputs``: canonical semantic -> (N, k) (a
        missing input reads (0, 0, 0, 1), as lowering gives it); ``bound``: values of the
        entry's ``uniform`` parameters in order (``compile ps_2_0 PS(1.0)``)."""
        f = self.function(entry) if isinstance(entry, str) else entry
        if profile:
            self.profile = profile
        self._begin(n)
        args = []
        bound = list(bound)
        for i, p in enumerate(f.params):
            if "uniform" in p.qualifiers:
                if bound:
                    b = bound.pop(0)
                    g = self.cm.globals.get(b.name) if isinstance(b, BoundGlobal) else None
                    if g is not None:
                        v = self.statics[g] if g in self.statics else self._uniform_value(g)
                        args.append(self.convert(v, g.type, p.type))
                    else:
                        args.append(self.constant(b, p.type))
                else:
                    args.append(self._uniform_value(p))
            elif "out" in p.qualifiers and "inout" not in p.qualifiers:
                args.append(self.zero(p.type))
            else:
                args.append(self._input_value(p.type, p.semantic, inputs))
        ret, outs = self.call_values(f, args)
        outputs: dict[str, np.ndarray] = {}
        for slot in entry_outputs(f):
            v = ret if slot.path[0] == "ret" else outs[slot.path[0]]
            for k in slot.path[1:]:
                if not isinstance(k, int) or isinstance(v, list):
                    v = v[k]
                else:      # a matrix row, or a 1xN matrix's column (semantics.flatten)
                    a = np.asarray(v)
                    v = a[:, 0, k] if a.ndim == 3 and a.shape[1] == 1 else a[:, k]
            outputs[slot.semantic] = np.asarray(v).reshape(n, -1)
        return Result(outputs, ret, self.discarded.copy(), list(self.events.values()),
                      self.notes)

    # --- setup --------------------------------------------------------------------------
    def _begin(self, n: int) -> None:
        self.n = n
        self.mask = np.ones(n, bool)
        self.discarded = np.zeros(n, bool)
        self.first_bad = np.zeros(n, bool)
        self.events: dict[int, BadValue] = {}
        self.notes: list[str] = []
        self.frames: list[_Frame] = []
        self.jumps: list[_Jump] = []
        self.statics: dict[VarSym, Any] = {}
        self.uniforms: dict[VarSym, Any] = {}
        for g in self.cm.global_order:
            if g.kind == "global" and not g.const:
                continue      # uniforms are read lazily (_global)
            init = getattr(g.decl, "init", None)
            if isinstance(g.type, ObjectType):
                self.statics[g] = ObjectRef(g.name, g.type)
            elif init is not None and not isinstance(init, (ast.StateBlock, ast.CompileExpr)):
                self.statics[g] = self.init_value(init, g.type)
            else:
                self.statics[g] = self.zero(g.type)

    def _uniform_value(self, g: VarSym) -> Any:
        if isinstance(g.type, ObjectType):
            return ObjectRef(g.name, g.type)
        if g.name in self.uniform_values and self.uniform_values[g.name] is not None:
            return self.constant(self.uniform_values[g.name], g.type)
        init = getattr(g.decl, "init", None)
        if init is not None and not isinstance(init, (ast.StateBlock, ast.CompileExpr)):
            return self.init_value(init, g.type)
        return self.default_uniform(g.type)

    def default_uniform(self, t: Type) -> Any:
        """A uniform without a value: 0, except square float matrices, which are identity (so
        World/View/Projection-like parameters transform as no-ops)."""
        if isinstance(t, Numeric) and t.is_matrix and t.rows == t.cols:
            return np.broadcast_to(np.eye(t.rows, dtype=self.f), (self.n, t.rows, t.rows)).copy()
        return self.zero(t)

    def _input_value(self, t: Type, sem: str | None, inputs: dict[str, Any]) -> Any:
        """A varying parameter's value: zero, then each slot (``semantics.flatten``) from
        ``inputs`` (missing inputs and components read as (0, 0, 0, 1))."""
        value = self.zero(t)
        for slot in S.flatten(t, sem, (), ""):
            if slot.semantic is None or not isinstance(slot.type, Numeric):
                continue
            value = self._put(value, slot.path, self._slot_value(slot, inputs))
        return value

    def _slot_value(self, slot: S.IOSlot, inputs: dict[str, Any]) -> np.ndarray:
        t = slot.type
        assert isinstance(t, Numeric) and slot.semantic is not None
        raw = inputs.get(slot.semantic)
        k = t.size
        if raw is None:
            arr = np.broadcast_to(np.array([0, 0, 0, 1], np.float64)[:k], (self.n, k))
        else:
            a = np.asarray(raw, dtype=np.float64)
            if a.ndim == 1:
                a = a[:, None] if a.shape[0] == self.n else np.broadcast_to(a, (self.n, a.size))
            if a.shape[1] < k:     # missing components read as (0, 0, 0, 1)
                fill = np.array([0, 0, 0, 1], np.float64)[a.shape[1]:k]
                a = np.concatenate([a, np.broadcast_to(fill, (self.n, fill.size))], axis=1)
            arr = a[:, :k]
        v = self._cast_base(np.array(arr), t.base)
        return v.reshape(self.n, t.rows, t.cols) if t.is_matrix else v

    def _put(self, value: Any, path: tuple[Any, ...], leaf: Any) -> Any:
        """``value`` with the part at ``path`` (field names, row / element indices) replaced."""
        if not path:
            return leaf
        k, rest = path[0], path[1:]
        if isinstance(value, StructValue):
            out = StructValue(value)
            out[k] = self._put(value[k], rest, leaf)
            return out
        if isinstance(value, list):
            out_l = list(value)
            out_l[k] = self._put(value[k], rest, leaf)
            return out_l
        arr = np.array(value)
        if arr.ndim == 3 and arr.shape[1] == 1:     # a 1xN matrix: column k (semantics.py)
            arr[:, 0, k] = np.asarray(leaf).reshape(self.n)
        else:                                        # a matrix: row k
            arr[:, k] = np.asarray(leaf).reshape(self.n, -1)
        return arr

    # --- constants and value construction ----------------------------------------------
    def dtype(self, base: str) -> Any:
        if base == "half":
            return self.h
        if base in ("int", "uint"):
            return np.int64
        if base == "bool":
            return np.bool_
        return self.f

    def zero(self, t: Type) -> Any:
        if isinstance(t, Numeric):
            shape = (self.n, t.rows, t.cols) if t.is_matrix else (self.n, t.size)
            return np.zeros(shape, self.dtype(t.base))
        if isinstance(t, StructType):
            return StructValue({f.name: self.zero(f.type) for f in t.fields})
        if isinstance(t, ArrayType):
            return [self.zero(t.elem) for _ in range(max(t.size, 0))]
        if isinstance(t, ObjectType):
            return ObjectRef("", t)
        return None

    def constant(self, v: Any, t: Type) -> Any:
        """A value of type ``t`` from a Python/numpy value: a flat list (row by row, as
        ``Parameter.initial``), a ``check.Const``, or a per-lane array: a 2-D numpy array of
        shape exactly (N, flat_size) gives every lane its own value (stability sweeps use it);
        any other shape is one value for all lanes (a single number splats)."""
        if isinstance(t, ObjectType):
            return ObjectRef(str(v), t)
        if hasattr(v, "values") and hasattr(v, "type"):      # check.Const
            v = list(v.values)
        size = T.flat_size(t)
        a = np.asarray(v, dtype=np.float64) if not isinstance(v, np.ndarray) else v
        if a.ndim == 2 and a.shape[0] == self.n and a.shape[1] == size:
            flat = a.astype(np.float64)
        else:
            a = a.astype(np.float64).ravel()
            if a.size == 1 and size > 1:
                a = np.repeat(a, size)
            if a.size < size:
                a = np.concatenate([a, np.zeros(size - a.size)])
            flat = np.broadcast_to(a[:size], (self.n, size))
        return self.unflatten(np.array(flat), t)

    def flatten(self, v: Any, t: Type) -> np.ndarray:
        """(N, flat_size) float array of a value (row by row, fields in order)."""
        if isinstance(t, Numeric):
            return np.asarray(v).reshape(self.n, -1).astype(self.f)
        if isinstance(t, StructType):
            parts = [self.flatten(v[f.name], f.type) for f in t.fields]
            return np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
        if isinstance(t, ArrayType):
            parts = [self.flatten(x, t.elem) for x in v]
            return np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
        raise InterpError(f"cannot flatten a value of type '{t}'")

    def unflatten(self, a: np.ndarray, t: Type) -> Any:
        if isinstance(t, Numeric):
            x = self._cast_base(a[:, :t.size], t.base)
            return x.reshape(self.n, t.rows, t.cols) if t.is_matrix else x
        if isinstance(t, StructType):
            out = StructValue()
            o = 0
            for f in t.fields:
                k = T.flat_size(f.type)
                out[f.name] = self.unflatten(a[:, o:o + k], f.type)
                o += k
            return out
        if isinstance(t, ArrayType):
            k = T.flat_size(t.elem)
            return [self.unflatten(a[:, i * k:(i + 1) * k], t.elem) for i in range(t.size)]
        if isinstance(t, ObjectType):
            return ObjectRef("", t)
        raise InterpError(f"cannot build a value of type '{t}'")

    def init_value(self, init: ast.Expr, t: Type) -> Any:
        if isinstance(init, ast.InitList):
            parts: list[np.ndarray] = []
            self._init_flat(init, parts)
            flat = np.concatenate(parts, axis=1) if parts else np.zeros((self.n, 0), self.f)
            if isinstance(t, ArrayType) and t.size == 0:
                k = T.flat_size(t.elem)
                t = ArrayType(t.elem, flat.shape[1] // max(k, 1))
            if flat.shape[1] < T.flat_size(t):
                flat = np.concatenate([flat, np.zeros((self.n, T.flat_size(t) - flat.shape[1]),
                                                      self.f)], axis=1)
            return self.unflatten(flat, t)
        return self.value(init)

    def _init_flat(self, e: ast.Expr, out: list[np.ndarray]) -> None:
        if isinstance(e, ast.InitList):
            for x in e.items:
                self._init_flat(x, out)
            return
        out.append(self.flatten(self.ev(e), self.type_of(e)))

    # --- conversions --------------------------------------------------------------------
    def type_of(self, e: object) -> Type:
        return self.cm.types.get(id(e), T.ERROR)

    def target(self, e: object) -> Type:
        """The type the checker converts ``e``'s value to where it is used (``cm.implicit``)."""
        return self.cm.target_of(e)

    def value(self, e: ast.Expr) -> Any:
        """``e`` evaluated and converted as the checker recorded."""
        return self.convert(self.ev(e), self.type_of(e), self.target(e))

    def _cast_base(self, a: np.ndarray, base: str) -> np.ndarray:
        """A conversion by ``fxc.sema.rules.convert`` (ints held as int64 lanes, floats at the
        interpreter's precision)."""
        r = R.convert(a, base, self.h if base == "half" else self.f)
        return r.astype(np.int64) if base in R.INT_BASES else r

    def convert(self, v: Any, src: Type, dst: Type) -> Any:
        """HLSL implicit/explicit conversion of ``v`` from ``src`` to ``dst`` (splat a scalar,
        truncate vectors/matrices, float -> int truncates, -> bool is != 0)."""
        if not isinstance(dst, Numeric) or not isinstance(src, Numeric):
            if isinstance(dst, (StructType, ArrayType)) and isinstance(src, Numeric):
                flat = self.flatten(v, src)
                if flat.shape[1] == 1:       # (MyStruct)0: every component
                    flat = np.repeat(flat, T.flat_size(dst), axis=1)
                return self.unflatten(flat, dst)
            if isinstance(dst, (StructType, ArrayType, Numeric)) and src != dst and \
                    isinstance(src, (StructType, ArrayType)):
                return self.unflatten(self.flatten(v, src), dst)
            return v
        a = np.asarray(v)
        n = self.n
        if dst.is_matrix:
            if src.is_matrix:
                a = a[:, :dst.rows, :dst.cols]
            elif src.size == 1:
                a = np.broadcast_to(a.reshape(n, 1, 1), (n, dst.rows, dst.cols))
            else:
                a = a.reshape(n, -1)[:, :dst.size].reshape(n, dst.rows, dst.cols)
        else:
            if src.is_matrix:
                if src.size == 1 or dst.size == 1:
                    a = a.reshape(n, -1)[:, :1]
                    if dst.size > 1:
                        a = np.repeat(a, dst.size, axis=1)
                else:
                    a = a.reshape(n, -1)[:, :dst.size]
            elif src.size == 1 and dst.size > 1:
                a = np.repeat(a.reshape(n, 1), dst.size, axis=1)
            else:
                a = a.reshape(n, -1)[:, :dst.size]
        return self._cast_base(np.array(a), dst.base)

    # --- masks and stores ---------------------------------------------------------------
    def select(self, mask: np.ndarray | None, new: Any, old: Any) -> Any:
        if mask is None:
            return new
        if isinstance(old, StructValue):
            return StructValue({k: self.select(mask, new[k], old[k]) for k in old})
        if isinstance(old, list):
            return [self.select(mask, a, b) for a, b in zip(new, old)]
        if isinstance(old, ObjectRef) or old is None:
            return new
        old = np.asarray(old)
        m = mask.reshape((self.n,) + (1,) * (old.ndim - 1))
        return np.where(m, np.asarray(new, dtype=old.dtype), old)

    def _lookup_env(self, sym: VarSym) -> dict[VarSym, Any]:
        fr = self.frames[-1] if self.frames else None
        if fr is not None and sym in fr.env:
            return fr.env
        if sym in self.statics:
            return self.statics
        if sym.kind == "global":
            if sym not in self.uniforms:
                self.uniforms[sym] = self._uniform_value(sym)
            return self.uniforms
        if fr is not None:
            return fr.env
        return self.statics

    def store(self, e: ast.Expr, val: Any, mask: np.ndarray | None) -> None:
        if isinstance(e, ast.Ident):
            sym = self.cm.refs.get(id(e))
            if sym is None:
                raise InterpError(f"unresolved name '{e.name}'")
            env = self._lookup_env(sym)
            old = env.get(sym)
            env[sym] = val if old is None else self.select(mask, val, old)
            return
        if isinstance(e, ast.Member):
            ot = self.type_of(e.object)
            cur = self.ev(e.object, track=False)
            if isinstance(ot, StructType):
                new = StructValue(cur)
                new[e.name] = self.select(mask, val, cur[e.name])
                self.store(e.object, new, None)
                return
            if isinstance(ot, Numeric):
                arr = np.array(cur)
                val = np.asarray(val).reshape(self.n, -1)
                if ot.is_matrix:
                    from fxc.sema.check import parse_matrix_swizzle
                    comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols) or ()
                    for j, (r, c) in enumerate(comps):
                        arr[:, r, c] = self._where(mask, val[:, j], cur[:, r, c])
                else:
                    from fxc.sema.check import parse_swizzle
                    comp_idx = parse_swizzle(e.name, ot.size) or ()
                    for j, i in enumerate(comp_idx):
                        arr[:, i] = self._where(mask, val[:, j], cur[:, i])
                self.store(e.object, arr, None)
                return
        if isinstance(e, ast.Index):
            ot = self.type_of(e.object)
            idx = self._index(e.index, ot)          # D3D: the index before the object
            cur = self.ev(e.object, track=False)
            m = np.ones(self.n, bool) if mask is None else mask
            if isinstance(cur, list):
                new_l = list(cur)
                for k in range(len(cur)):
                    mk = m & (idx == k)
                    if mk.any():
                        new_l[k] = self.select(mk, val, cur[k])
                self.store(e.object, new_l, None)
                return
            arr = np.array(cur)
            for k in range(arr.shape[1]):
                mk = m & (idx == k)
                if mk.any():
                    if arr.ndim == 3:
                        arr[:, k, :] = np.where(mk[:, None], np.asarray(val).reshape(self.n, -1),
                                                cur[:, k, :])
                    else:
                        arr[:, k] = np.where(mk, np.asarray(val).reshape(self.n), cur[:, k])
            self.store(e.object, arr, None)
            return
        raise InterpError("assignment to an expression that is not an lvalue")

    def _where(self, mask: np.ndarray | None, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a if mask is None else np.where(mask, a, b)

    def _index(self, e: ast.Expr, ot: Type) -> np.ndarray:
        v = self.ev(e)
        i = self._cast_base(np.asarray(v).reshape(self.n, -1)[:, 0], "int")
        size = ot.size if isinstance(ot, ArrayType) else (
            ot.rows if isinstance(ot, Numeric) and ot.is_matrix else
            (ot.size if isinstance(ot, Numeric) else 1))
        return np.clip(i, 0, max(size - 1, 0))   # out-of-range reads clamp (not D3D's 0)

    # --- NaN/Inf tracking ----------------------------------------------------------------
    def _finite_lanes(self, v: Any) -> np.ndarray:
        if isinstance(v, np.ndarray) and v.dtype.kind == "f":
            return np.asarray(np.isfinite(v.reshape(self.n, -1)).all(axis=1))
        if isinstance(v, StructValue):
            out = np.ones(self.n, bool)
            for x in v.values():
                out &= self._finite_lanes(x)
            return out
        if isinstance(v, list):
            out = np.ones(self.n, bool)
            for x in v:
                out &= self._finite_lanes(x)
            return out
        return np.ones(self.n, bool)

    def _track(self, e: Any, result: Any, operands: Sequence[Any]) -> None:
        if not self.track or not isinstance(result, np.ndarray) or result.dtype.kind != "f":
            return
        fin = self._finite_lanes(result)
        bad = ~fin & self.mask
        if not bad.any():
            return
        for o in operands:
            bad &= self._finite_lanes(o)
            if not bad.any():
                return
        key = e.span.start
        ev = self.events.get(key)
        if ev is None:
            r = result.reshape(self.n, -1)
            kind = "NaN" if np.isnan(r[bad]).any() else "Inf"
            o = self.sm.origin(e.span.start)
            text = " ".join(self.sm.text[e.span.start:e.span.end].split())
            fn = self.frames[-1].func.name if self.frames else ""
            ev = BadValue(o.file, o.line, o.col, text, kind, fn, np.zeros(self.n, bool),
                          np.zeros(self.n, bool))
            self.events[key] = ev
        ev.mask |= bad
        first = bad & ~self.first_bad
        ev.first |= first
        self.first_bad |= bad

    # --- functions ----------------------------------------------------------------------
    def call_values(self, f: FuncSym, args: list[Any]) -> tuple[Any, dict[int, Any]]:
        """Call ``f`` with argument values (already of the parameter types) under the current
        mask; returns the return value and the final values of out/inout parameters."""
        if f.decl.body is None:
            defs = [g for g in self.cm.function(f.name) if g.decl.body is not None
                    and [p.type for p in g.params] == [p.type for p in f.params]]
            if not defs:
                raise InterpError(f"function '{f.name}' has no body")
            f = defs[0]
        frame = _Frame(f, {p: a for p, a in zip(f.params, args)}, self.zero(f.ret),
                       np.zeros(self.n, bool))
        saved_mask, saved_jumps = self.mask, self.jumps
        self.frames.append(frame)
        self.jumps = []
        body = f.decl.body
        assert body is not None
        try:
            self.exec_block(body.stmts)
        finally:
            self.frames.pop()
            self.jumps = saved_jumps
            self.mask = saved_mask & ~self.discarded
        outs = {i: frame.env[p] for i, p in enumerate(f.params) if p.is_out}
        return frame.ret, outs

    # --- statements -----------------------------------------------------------------------
    def exec_block(self, stmts: Sequence[object]) -> None:
        for s in stmts:
            if not self.mask.any():
                return
            self.exec(s)

    def exec(self, s: object) -> None:
        if isinstance(s, ast.Block):
            self.exec_block(s.stmts)
        elif isinstance(s, ast.DeclStmt):
            for v in s.vars:
                sym = self.cm.var_syms.get(id(v))
                if sym is None:
                    raise InterpError(f"unchecked local '{v.name}'")
                env = self.frames[-1].env
                if v.init is not None:
                    val = self.init_value(v.init, sym.type)
                else:
                    val = self.zero(sym.type)
                if "static" in sym.qualifiers and sym in self.statics:
                    continue                     # static locals keep their value
                old = env.get(sym)
                env[sym] = val if old is None else self.select(self.mask, val, old)
        elif isinstance(s, ast.ExprStmt):
            self.ev(s.expr)
        elif isinstance(s, ast.If):
            c = self.truth(s.cond)
            saved = self.mask
            self.mask = saved & c
            if self.mask.any():
                self.exec(s.then)
            then_mask = self.mask
            self.mask = saved & ~c
            if s.else_ is not None and self.mask.any():
                self.exec(s.else_)
            self.mask = then_mask | self.mask
        elif isinstance(s, (ast.For, ast.While, ast.DoWhile)):
            self.loop(s)
        elif isinstance(s, ast.Switch):
            self.switch(s)
        elif isinstance(s, ast.Return):
            fr = self.frames[-1]
            if s.value is not None:
                v = self.value(s.value)
                fr.ret = self.select(self.mask, v, fr.ret)
            fr.returned |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Break):
            j = self.jumps[-1]
            j.broken |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Continue):
            j = next(x for x in reversed(self.jumps) if x.is_loop)
            j.continued |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Discard):
            self.discarded |= self.mask
            self.mask = np.zeros(self.n, bool)
        elif isinstance(s, ast.Empty):
            pass
        else:
            raise InterpError(f"statement {type(s).__name__} is not interpreted")

    def _alive(self, entry: np.ndarray) -> np.ndarray:
        return entry & ~self.frames[-1].returned & ~self.discarded

    def loop(self, s: ast.For | ast.While | ast.DoWhile) -> None:
        if isinstance(s, ast.For) and s.init is not None:
            self.exec(s.init)
        entry = self.mask
        j = _Jump(np.zeros(self.n, bool), np.zeros(self.n, bool), True)
        self.jumps.append(j)
        it = 0
        first = True
        while True:
            cond = s.cond if not isinstance(s, ast.DoWhile) else (None if first else s.cond)
            if cond is not None:
                self.mask = self.mask & self.truth(cond)
            first = False
            if not self.mask.any():
                break
            if it >= self.cap:
                self.notes.append(f"loop_capped: a loop at {self.sm.origin(s.span.start)} ran "
                                  f"{self.cap} iterations on {int(self.mask.sum())} lanes")
                break
            ran = self.mask
            self.exec(s.body)
            self.mask = (self.mask | j.continued) & ~j.broken
            self.mask = self._alive(self.mask)
            j.continued = np.zeros(self.n, bool)
            if isinstance(s, ast.For) and s.step is not None and self.mask.any():
                self.ev(s.step)
            it += 1
            if self.loop_hook is not None:
                self.loop_hook(s, it, ran, False)
        if self.loop_hook is not None:
            self.loop_hook(s, it, entry, True)
        self.jumps.pop()
        self.mask = self._alive(entry)
        outer = next((x for x in reversed(self.jumps) if x.is_loop), None)
        if outer is not None:
            self.mask &= ~outer.continued & ~outer.broken

    def switch(self, s: ast.Switch) -> None:
        v = self._cast_base(np.asarray(self.ev(s.expr)).reshape(self.n, -1)[:, 0], "int")
        entry = self.mask
        labels = [self._cast_base(np.asarray(self.ev(x)).reshape(self.n, -1)[:, 0], "int")
                  for c in s.cases for x in c.values if x is not None]
        any_label = np.zeros(self.n, bool)
        for lab in labels:
            any_label |= v == lab
        j = _Jump(np.zeros(self.n, bool), np.zeros(self.n, bool), False)
        self.jumps.append(j)
        matched = np.zeros(self.n, bool)
        self.mask = np.zeros(self.n, bool)
        for c in s.cases:
            here = np.zeros(self.n, bool)
            for x in c.values:
                if x is None:
                    here |= ~any_label
                else:
                    here |= v == self._cast_base(np.asarray(self.ev(x)).reshape(self.n, -1)[:, 0],
                                                 "int")
            new = entry & here & ~matched
            matched |= new
            self.mask = self.mask | new
            self.exec_block(c.body)
        self.jumps.pop()
        self.mask = self._alive(entry)
        outer = next((x for x in reversed(self.jumps) if x.is_loop), None)
        if outer is not None:
            self.mask &= ~outer.continued & ~outer.broken

    # --- expressions ----------------------------------------------------------------------
    def truth(self, e: ast.Expr) -> np.ndarray:
        v = np.asarray(self.ev(e)).reshape(self.n, -1)
        return v[:, 0] != 0

    def ev(self, e: ast.Expr, track: bool = True) -> Any:
        # The checker's folded float constants (cm.consts) are float32; the reference
        # re-evaluates them. Folded integers are exact, and are what the compiled shader holds
        # (d3dcompiler's folding differs from run-time arithmetic on overflow): taken as folded.
        c = self.cm.consts.get(id(e))
        if c is not None and not isinstance(e, ast.Ident):
            t = self.type_of(e)
            if isinstance(t, Numeric) and t.base in R.INT_BASES and not t.is_matrix:
                return np.tile(np.array(c.values, np.int64), (self.n, 1))
        fn = getattr(self, "ev_" + type(e).__name__, None)
        if fn is None:
            raise InterpError(f"expression {type(e).__name__} is not interpreted")
        saved = self.track
        self.track = saved and track
        try:
            v = fn(e)
            if self.record is not None:
                self._record(e, v)
            return v
        finally:
            self.track = saved

    def _record(self, e: ast.Expr, v: Any) -> None:
        if not isinstance(v, np.ndarray) or v.dtype.kind != "f" or v.shape[:1] != (self.n,):
            return
        flat = v.reshape(self.n, -1)
        r = self.record.get(id(e)) if self.record is not None else None
        if r is None:
            r = Recorded(e, np.zeros(self.n, bool), np.zeros(flat.shape, np.float64))
            assert self.record is not None
            self.record[id(e)] = r
        if r.value.shape != flat.shape:
            return
        new = self.mask & ~r.have
        r.value[new] = flat[new]
        r.have |= new

    def ev_IntLit(self, e: ast.IntLit) -> Any:
        return np.full((self.n, 1), e.value, np.int64)

    def ev_FloatLit(self, e: ast.FloatLit) -> Any:
        return np.full((self.n, 1), e.value, self.f)

    def ev_BoolLit(self, e: ast.BoolLit) -> Any:
        return np.full((self.n, 1), e.value, bool)

    def ev_Ident(self, e: ast.Ident) -> Any:
        sym = self.cm.refs.get(id(e))
        if sym is None:
            raise InterpError(f"unresolved name '{e.name}'")
        env = self._lookup_env(sym)
        if sym not in env:
            env[sym] = self.zero(sym.type)
        return env[sym]

    def ev_Unary(self, e: ast.Unary) -> Any:
        t = self.type_of(e)
        if e.op in ("++", "--"):
            old = self.ev(e.operand)
            new = old + 1 if e.op == "++" else old - 1
            self.store(e.operand, new.astype(old.dtype), self.mask)
            self._track(e, new, [old])
            return new
        if e.op == "!":
            return np.asarray(self.ev(e.operand)) == 0
        v = self.value(e.operand)
        if isinstance(t, Numeric) and t.base in R.INT_BASES and e.op in ("-", "~"):
            return R.unary(e.op, R.convert(v, t.base), t.base).astype(np.int64)
        return R.unary(e.op, np.asarray(v), t.base if isinstance(t, Numeric) else "float")

    def ev_Postfix(self, e: ast.Postfix) -> Any:
        old = self.ev(e.operand)
        new = old + 1 if e.op == "++" else old - 1
        self.store(e.operand, new.astype(old.dtype), self.mask)
        self._track(e, new, [old])
        return old

    def binop(self, op: str, a: np.ndarray, b: np.ndarray, t: Numeric) -> np.ndarray:
        """``a op b`` by ``fxc.sema.rules`` (the constant folder's rules): integers in 32 bits,
        floats at the interpreter's precision; int lanes come back as int64."""
        if t.base in R.INT_BASES:
            r = R.binary(op, R.convert(a, t.base), R.convert(b, t.base), t.base, fold=False,
                         sm4=_sm_major(self.profile) >= 4)
            return r.astype(np.int64) if r.dtype != np.bool_ else r
        try:
            return R.binary(op, a, b, t.base, fold=False)
        except ValueError:
            raise InterpError(f"operator '{op}'") from None

    def ev_Binary(self, e: ast.Binary) -> Any:
        ta, tb = self.type_of(e.left), self.type_of(e.right)
        if e.op in ("&&", "||"):
            a = self.ev(e.left)
            la = np.asarray(a).reshape(self.n, -1) != 0
            saved = self.mask
            # HLSL (before 2021) evaluates both sides; track the right one only where it
            # decides the result, as a short-circuiting GPU compiler would run it.
            self.mask = saved & (la[:, 0] if e.op == "&&" else ~la[:, 0])
            b = self.ev(e.right)
            self.mask = saved
            assert isinstance(ta, Numeric) and isinstance(tb, Numeric)
            ab = self.convert(la, ta.with_base("bool"), self.target(e.left))
            bb = self.convert(np.asarray(b) != 0, tb.with_base("bool"), self.target(e.right))
            return (ab & bb) if e.op == "&&" else (ab | bb)
        work = self.cm.op_types.get(id(e))      # the checker's operand type
        if work is None:
            raise InterpError(f"operator '{e.op}' on non-numeric operands")
        ca, cb = self.value(e.left), self.value(e.right)
        r = self.binop(e.op, ca, cb, work)
        self._track(e, r, [ca, cb])
        return r

    def ev_Assign(self, e: ast.Assign) -> Any:
        tt = self.type_of(e.target)
        v = self.value(e.value)
        if e.op == "=":
            new = v
        else:
            old = self.ev(e.target, track=False)
            work = self.cm.op_types[id(e)]      # a op= b: a op b at the checker's type
            ca = self.convert(old, tt, work)
            r = self.binop(e.op[:-1], ca, v, work)
            self._track(e, r, [ca, v])
            new = self.convert(r, work, tt)
        self.store(e.target, new, self.mask)
        return new

    def ev_Conditional(self, e: ast.Conditional) -> Any:
        t = self.type_of(e)
        ct = self.type_of(e.cond)
        c = np.asarray(self.ev(e.cond))
        saved = self.mask
        cv = c.reshape(self.n, -1) != 0
        if isinstance(t, Numeric) and cv.shape[1] > 1 and t.size == cv.shape[1]:
            lane_any, lane_none = cv.any(axis=1), ~cv.all(axis=1)
        else:
            cv = cv[:, :1]
            lane_any, lane_none = cv[:, 0], ~cv[:, 0]
        self.mask = saved & lane_any
        a = self.value(e.then)
        self.mask = saved & lane_none
        b = self.value(e.else_)
        self.mask = saved
        if isinstance(t, Numeric):
            a, b = np.asarray(a), np.asarray(b)
            m = cv.reshape((self.n,) + (cv.shape[1],) * 1) if cv.shape[1] > 1 else cv[:, 0]
            if m.ndim == 1:
                m = m.reshape((self.n,) + (1,) * (a.ndim - 1))
            elif a.ndim == 3:
                m = m.reshape(a.shape)
            return np.where(m, a, b)
        del ct
        return self.select(cv[:, 0], a, b)

    def ev_Comma(self, e: ast.Comma) -> Any:
        v: Any = None
        for x in e.exprs:
            v = self.ev(x)
        return v

    def ev_Member(self, e: ast.Member) -> Any:
        ot = self.type_of(e.object)
        v = self.ev(e.object)
        if isinstance(ot, StructType):
            return v[e.name]
        if isinstance(ot, Numeric):
            from fxc.sema.check import parse_matrix_swizzle, parse_swizzle
            a = np.asarray(v)
            if ot.is_matrix:
                comps = parse_matrix_swizzle(e.name, ot.rows, ot.cols)
                assert comps is not None
                return np.stack([a[:, r, c] for r, c in comps], axis=1)
            idx = parse_swizzle(e.name, ot.size)
            assert idx is not None
            return a.reshape(self.n, -1)[:, list(idx)]
        raise InterpError(f"member '.{e.name}' of '{ot}'")

    def ev_Index(self, e: ast.Index) -> Any:
        ot = self.type_of(e.object)
        # D3D evaluates the index first: `f()[f().x]` calls the index's f before the other.
        i = self._index(e.index, ot)
        v = self.ev(e.object)
        if isinstance(v, list):
            if (i == i[0]).all():
                return v[int(i[0])]
            out = v[0]
            for k in range(1, len(v)):
                out = self.select(i == k, v[k], out)
            return out
        a = np.asarray(v)
        if a.ndim == 3:
            return a[np.arange(self.n), i, :]
        return a[np.arange(self.n), i][:, None]

    def ev_Constructor(self, e: ast.Constructor) -> Any:
        t = self.type_of(e)
        vals = [(self.ev(a), self.type_of(a)) for a in e.args]
        # all-integer arguments stay exact (int64); anything else builds in the float dtype
        ints = all(isinstance(at, Numeric) and at.base in ("int", "uint", "bool")
                   for _, at in vals)
        parts = [np.asarray(v).reshape(self.n, -1).astype(np.int64 if ints else self.f)
                 for v, _ in vals]
        flat = np.concatenate(parts, axis=1)
        if flat.shape[1] == 1 and T.flat_size(t) > 1:
            flat = np.repeat(flat, T.flat_size(t), axis=1)
        return self.unflatten(flat, t)

    def ev_Cast(self, e: ast.Cast) -> Any:
        t = self.type_of(e)
        st = self.type_of(e.operand)
        v = self.ev(e.operand)
        if isinstance(t, Numeric) and isinstance(st, Numeric):
            if st.is_vector and t.is_matrix and not st.size == 1:
                flat = np.asarray(v).reshape(self.n, -1)[:, :t.size]
                return self.unflatten(self._cast_base(flat, t.base), t)
            return self.convert(v, st, t)
        return self.convert(v, st, t)

    def ev_InitList(self, e: ast.InitList) -> Any:
        return self.init_value(e, self.type_of(e))

    def ev_StringLit(self, e: ast.StringLit) -> Any:
        return None

    def ev_Call(self, e: ast.Call) -> Any:
        target = self.cm.calls.get(id(e))
        if isinstance(target, FuncSym):
            return self.user_call(e, target)
        if target is None:
            raise InterpError(f"unresolved call '{e.name}'")
        return II.call(self, e, target, self.cm.sigs[id(e)])

    def ev_MethodCall(self, e: ast.MethodCall) -> Any:
        return II.method(self, e, self.cm.methods[id(e)])

    def user_call(self, e: ast.Call, f: FuncSym) -> Any:
        args = []
        for i, p in enumerate(f.params):
            if i < len(e.args):
                a = e.args[i]
                if "out" in p.qualifiers and "inout" not in p.qualifiers:
                    args.append(self.zero(p.type))
                else:
                    args.append(self.value(a))
            elif p.decl.default is not None:
                args.append(self.value(p.decl.default))
            else:
                args.append(self._uniform_value(p))
        mask = self.mask
        ret, outs = self.call_values(f, args)
        for i, v in outs.items():
            if i < len(e.args):
                a = e.args[i]
                self.store(a, self.convert(v, f.params[i].type, self.type_of(a)),
                           mask & ~self.discarded)
        return ret
