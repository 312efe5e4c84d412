"""The inputs of the numerical analyses: which entries a pass runs, and the lanes they run on.

Input:  a loaded effect (``fxc.api.load``), a technique and pass (or all of them), a seed.
Output: the entries of the selected passes with their compile arguments (``each_entry``,
        ``pass_entries``); per input slot (each varying, each numeric uniform the entry
        reaches, each texture it samples) ordinary values and the ``EXTREMES``
        (``input_slots``, ``ordinary``, ``extreme``, ``ordinary_uniform``); random textures
        with per-lane overrides (``RandomTextures``); ``OrdinaryRun``: float32-exact ordinary
        inputs of one entry and the interpreters that run on them.
Used by ``fxc.analysis.stability``, ``accuracy``, ``iterations``, ``halfprec`` and
``reference``.
Invariant: the same seed gives the same lanes (one ``numpy.random.Generator`` drawn in a fixed
order); values meant for a float32 and a float64 run of the same code are float32-exact, so
the two runs see the same inputs.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterator

import numpy as np

from fxc.analysis.interp import BoundGlobal, ImageSampler, InputSlot, Interpreter, entry_inputs
from fxc.analysis.interp_sampler import LodArg
from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.front import ast
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.sema.reach import reachable
from fxc.sema.types import Numeric, ObjectType

CODES.update({
    "E0560": "the reference interpreter cannot evaluate this shader",
})

ORDINARY = 8          # ordinary lanes (and lanes per extreme value)


EXTREMES: list[tuple[str, float | None]] = [
    ("0", 0.0), ("-0", -0.0), ("1e-38", 1e-38), ("-1e-38", -1e-38), ("1e38", 1e38),
    ("-1e38", -1e38), ("1e-3", 1e-3), ("+Inf", np.inf), ("-Inf", -np.inf), ("NaN", np.nan),
    ("unit x", None), ("unit -z", None), ("near-equal", None),
]
# 'near-equal': components 0.7, 0.7 + 1e-6, 0.7 + 2e-6, ... (float32-rounded): close values with
# full significands, the inputs on which ``a*a - b*b`` of two components cancels (17 bits).
NEAR_EQUAL = (0.7, 1e-6)
# The ordinary group has more lanes than the others (whose ordinary slots reuse its first
# ORDINARY lanes): rounding effects that only some inputs show (a dot of unit vectors that
# rounds above 1) need many distinct inputs.
ORDINARY_FIRST = 64
TEXTURE_EXTREMES: list[tuple[str, float]] = [("black", 0.0), ("white", 1.0), ("grey 0.5", 0.5)]


# --------------------------------------------------------------------------------------------
# The entries of a pass


def load(path: str, defines: dict[str, str] | None, include_dirs: tuple[str, ...]) -> Any:
    from fxc.api import load
    return load(path, defines=defines, include_dirs=include_dirs)


def pass_entries(comp: Any, technique: str, pass_name: str
                 ) -> list[tuple[str, FuncSym, str, list[Any]]]:
    """(stage, entry, profile, bound compile-argument values) of a pass: its binding in the
    Effect model (fxc.effect.binding), the arguments as the interpreter takes them (a global
    named by identifier: its name for an object, else ``BoundGlobal``)."""
    from fxc.effect.binding import find_binding
    cm: CheckedModule = comp.checked
    pb = find_binding(comp.effect, technique, pass_name)
    if pb is None:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0502", f"no pass '{pass_name}' in technique '{technique}'")
        raise FxcError(d)
    out = []
    for stage, sb in pb.stages.items():
        ce = sb.compile
        if ce is None or sb.entry is None:
            continue
        bound: list[Any] = []
        for expr, v in sb.args:
            if isinstance(expr, ast.Ident) and expr.name in cm.globals:
                g = cm.globals[expr.name]
                bound.append(expr.name if isinstance(g.type, ObjectType) else
                             BoundGlobal(g.name, cm.implicit.get(id(expr))))
            else:
                bound.append(v)
        out.append((stage, sb.entry, ce.profile, bound))
    return out


def each_entry(effect: Any, technique: str | None, pass_name: str | None, *,
               once: bool = False) -> Iterator[tuple[str, str, str, FuncSym, str, list[Any]]]:
    """(technique, pass, stage, entry, profile, bound compile arguments) of every selected pass
    (``None``: all of them), in the effect's order; ``once``: an entry a stage of several passes
    runs is given the first time only."""
    comp = effect._compilation
    seen: set[tuple[int, str]] = set()
    for tech in effect.techniques:
        if technique is not None and tech.name != technique:
            continue
        for p in tech.passes:
            if pass_name is not None and p.name != pass_name:
                continue
            for stage, f, profile, bound in pass_entries(comp, tech.name, p.name):
                if once:
                    if (id(f), stage) in seen:
                        continue
                    seen.add((id(f), stage))
                yield tech.name, p.name, stage, f, profile, bound


def bound_value(b: Any, p: VarSym) -> Any:
    if isinstance(b, BoundGlobal):
        return b
    if isinstance(p.type, ObjectType):
        return str(b)
    return b


def bound_values(f: FuncSym, bound: list[Any]) -> list[Any]:
    """The interpreter's values of ``f``'s uniform parameters bound by compile arguments."""
    return [bound_value(b, p) for b, p in zip(bound, [p for p in f.params
                                                      if "uniform" in p.qualifiers])]


# --------------------------------------------------------------------------------------------
# Ordinary and extreme values


def uniform_values(effect: Any) -> dict[str, Any]:
    """Effect parameter initial values by name (None when the parameter has none)."""
    return {p.name: p.initial for p in effect.parameters
            if not isinstance(p.initial, str)}


# Host-set parameters (SAS semantics) that have no initialiser get a typical value.
SEMANTIC_DEFAULTS = {"viewportpixelsize": [512.0, 512.0], "time": [1.0],
                     "viewportsize": [512.0, 512.0]}


def ordinary_uniform(interp: Interpreter, g: VarSym, values: dict[str, Any]) -> Any:
    """The value of uniform ``g`` for ordinary lanes: ``values[g.name]`` (the effect's
    initial value), else its initialiser, else a typical value for its semantic, else 1 in
    every component (identity for square matrices)."""
    t = g.type
    if values.get(g.name) is not None:
        return interp.constant(values[g.name], t)
    init = getattr(g.decl, "init", None)
    if init is not None and not isinstance(init, (ast.StateBlock, ast.CompileExpr)):
        return interp._uniform_value(g)
    sem = (g.semantic or "").lower()
    if sem in SEMANTIC_DEFAULTS:
        return interp.constant(SEMANTIC_DEFAULTS[sem], t)
    if isinstance(t, Numeric) and t.is_matrix and t.rows == t.cols:
        return interp.default_uniform(t)
    return interp.constant([1.0], t)


def ordinary(slot: InputSlot, rng: np.random.Generator, n: int) -> np.ndarray:
    k = slot.type.size
    if slot.semantic.startswith("COLOR"):
        return rng.uniform(0, 1, (n, k))
    return rng.uniform(-1, 1, (n, k))


def extreme(name: str, value: float | None, k: int) -> np.ndarray:
    if value is None:
        if name == "near-equal":
            return NEAR_EQUAL[0] + NEAR_EQUAL[1] * np.arange(k)
        v = np.zeros(k)
        if name == "unit x":
            v[0] = 1.0
        else:
            v[min(2, k - 1)] = -1.0
        return v
    return np.full(k, value)


def f32(a: np.ndarray) -> np.ndarray:
    """``a`` rounded to float32, held as float64."""
    return np.asarray(a, np.float64).astype(np.float32).astype(np.float64)


@dataclass(slots=True)
class Slot:
    label: str
    kind: str                  # 'varying' | 'uniform' | 'texture'
    size: int
    varying: InputSlot | None = None
    uniform: VarSym | None = None
    texture: str | None = None


def input_slots(cm: CheckedModule, f: FuncSym, bound: list[Any],
           texture_of: dict[str, str | None]) -> list[Slot]:
    slots = [Slot(s.name, "varying", s.type.size, varying=s) for s in entry_inputs(f)]
    glob = reachable(f).globals
    unbound = [p for p in f.params if "uniform" in p.qualifiers][len(bound):]
    via_args = [cm.globals[b.name] for b in bound if isinstance(b, BoundGlobal)
                and b.name in cm.globals]
    for g in glob + [g for g in via_args if g not in glob] + unbound:
        if g.kind not in ("global", "param") or g.const:
            continue
        t = g.type
        if isinstance(t, Numeric) and t.is_float:
            slots.append(Slot(f"uniform {g.name}", "uniform", t.size, uniform=g))
        elif isinstance(t, ObjectType) and t.is_sampler:
            tex = texture_of.get(g.name) or g.name
            slots.append(Slot(f"texture {tex}", "texture", 4, texture=tex))
        elif isinstance(t, ObjectType) and t.is_texture:
            slots.append(Slot(f"texture {g.name}", "texture", 4, texture=g.name))
    return slots


class RandomTextures:
    """Random textures in [0, 1] (8x8, nearest, wrap), with per-lane overrides."""

    def __init__(self, n: int, rng: np.random.Generator) -> None:
        self.rng = rng
        self.images: dict[str, np.ndarray] = {}
        self.overrides: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.inner = ImageSampler(filter="nearest")

    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: LodArg) -> np.ndarray:
        key = texture or sampler
        if key not in self.images:
            # float32-exact, so the float32 and float64 runs of ``bits`` see the same texels
            self.images[key] = self.rng.uniform(0, 1, (8, 8, 4)).astype(np.float32) \
                .astype(np.float64)
            self.inner.images[key] = self.images[key]
        c = coord if kind in ("1D", "2D") else coord[:, :2]
        out = self.inner(sampler, key, "2D", c, lod)
        if key in self.overrides:
            m, v = self.overrides[key]
            out = np.where(m[:, None], v.astype(out.dtype), out)
        return out


# --------------------------------------------------------------------------------------------
# Ordinary lanes of one entry, for several runs of the interpreter


@dataclass(slots=True)
class OrdinaryRun:
    """Ordinary float32-exact inputs of one entry over ``n`` lanes (``ordinary_run``), and the
    interpreters that run the entry on them."""
    effect: Any
    entry: FuncSym
    profile: str
    n: int
    inputs: dict[str, np.ndarray]
    uniforms: dict[str, Any]
    sampler: Any
    bound: list[Any]

    def interpreter(self, precision: str, *, half: bool = False) -> Interpreter:
        """An interpreter (no NaN/Inf events) that reads these uniforms and textures."""
        it = Interpreter(self.effect._compilation.checked, precision=precision,
                         profile=self.profile, effect=self.effect, track=False, half=half)
        it.uniform_values = self.uniforms
        it.sampler = self.sampler
        return it

    def run(self, it: Interpreter) -> None:
        with np.errstate(all="ignore"):
            it.run(self.entry, self.inputs, self.n, bound=self.bound, profile=self.profile)


def ordinary_run(effect: Any, f: FuncSym, profile: str, bound: list[Any],
                 values: dict[str, Any], n: int, seed: int) -> OrdinaryRun:
    """``n`` lanes of ordinary inputs (varyings uniform in [-1, 1], COLORn in [0, 1]; uniforms
    by ``ordinary_uniform``; random textures), rounded to float32."""
    cm: CheckedModule = effect._compilation.checked
    rng = np.random.default_rng(seed)
    inputs = {s.semantic: f32(ordinary(s, rng, n)) for s in entry_inputs(f)}
    probe = Interpreter(cm, profile=profile, effect=effect)
    probe._begin(n)
    unis: dict[str, Any] = {}
    glob = reachable(f).globals
    for g in glob:
        if g.kind == "global" and not g.const and isinstance(g.type, Numeric):
            unis[g.name] = f32(np.asarray(probe.flatten(ordinary_uniform(probe, g, values),
                                                        g.type)))
    return OrdinaryRun(effect, f, profile, n, inputs, unis, RandomTextures(n, rng),
                       bound_values(f, bound))
