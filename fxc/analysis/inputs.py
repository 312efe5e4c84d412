"""The inputs of the numerical analyses: which entries a pass runs, and the lanes they run on.

Input:  a loaded effect (``fxc.api.load``), a technique and pass (or all of them), a seed.
Output: the lowered stages of the selected passes (``each_entry``: ``StageIR``s, from
        ``fxc.analysis.stages``); per input slot of a stage (each interface input, each float
        uniform the stage holds, each texture it samples: what its IR lists) ordinary values
        and the ``EXTREMES`` (``input_slots``, ``ordinary``, ``extreme``,
        ``ordinary_uniform``); random textures with per-lane overrides (``RandomTextures``);
        ``OrdinaryRun``: float32-exact ordinary inputs of one stage and the interpreters
        that run on them.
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

from fxc.analysis.interp import ImageSampler, Interpreter
from fxc.analysis.interp_sampler import LodArg
from fxc.analysis.stages import input_name, pass_stages
from fxc.diagnostics import CODES, FxcError
from fxc.front import ast
from fxc.ir.stage import IOVar, StageIR
from fxc.sema.check import FuncSym, VarSym
from fxc.sema import types as T
from fxc.sema.types import Numeric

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


def each_entry(effect: Any, technique: str | None, pass_name: str | None, *,
               once: bool = False, problems: list[str] | None = None
               ) -> Iterator[tuple[str, str, str, StageIR]]:
    """(technique, pass, stage, its ``StageIR``) of every selected pass (``None``: all of
    them), in the effect's order, each lowered once (``fxc.analysis.stages.pass_stages``);
    ``once``: an entry a stage of several passes runs is given the first time only. A pass
    that does not lower is left out, its first error appended to ``problems``."""
    comp = effect._compilation
    seen: set[tuple[int, str]] = set()
    for tech in effect.techniques:
        if technique is not None and tech.name != technique:
            continue
        for p in tech.passes:
            if pass_name is not None and p.name != pass_name:
                continue
            try:
                stages = pass_stages(comp, tech.name, p.name)
            except FxcError as e:
                if problems is not None:
                    err = e.diagnostics.errors[0] if e.diagnostics.errors else None
                    problems.append(f"{tech.name}/{p.name}: does not lower" + (
                        f": {err.code} {err.message}" if err is not None else ""))
                continue
            for stage, ir in stages:
                if once:
                    if (id(ir.entry), stage) in seen:
                        continue
                    seen.add((id(ir.entry), stage))
                yield tech.name, p.name, stage, ir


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


def ordinary(slot: IOVar, rng: np.random.Generator, n: int) -> np.ndarray:
    k = T.flat_size(slot.type)      # the entry's view (a numeric IOVar)
    if slot.semantic.startswith("COLOR"):
        return rng.uniform(0, 1, (n, k))
    return rng.uniform(-1, 1, (n, k))


def extreme_name(name: str, k: int) -> str:
    """The name an ``EXTREMES`` entry is shown by for a ``k``-component input: 'unit -z' sets
    the last of x, y, z to -1, which for a float2 is y ('unit -y')."""
    return "unit -y" if name == "unit -z" and k == 2 else name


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
    varying: IOVar | None = None
    uniform: VarSym | None = None
    texture: str | None = None


def input_slots(ir: StageIR) -> list[Slot]:
    """The inputs of a stage a sweep varies, as the IR holds them: each interface input (by
    semantic; a ``missing`` one is listed too, though it reads (0, 0, 0, 1)), each float
    uniform it holds (globals, then unbound uniform parameters), each texture it samples."""
    slots = [Slot(input_name(ir, v), "varying", v.type.size, varying=v) for v in ir.inputs
             if isinstance(v.type, Numeric)]
    for g in ir.uniforms + ir.param_uniforms:
        t = g.type
        if not g.const and isinstance(t, Numeric) and t.is_float:
            slots.append(Slot(f"uniform {g.name}", "uniform", t.size, uniform=g))
    seen: set[str] = set()
    for b in ir.samplers:
        tex = b.texture or b.sampler
        if b.element or not tex or tex in seen:
            continue
        seen.add(tex)
        slots.append(Slot(f"texture {tex}", "texture", 4, texture=tex))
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
    """Ordinary float32-exact inputs of one stage over ``n`` lanes (``ordinary_run``), and the
    interpreters that run the stage on them."""
    effect: Any
    stage: StageIR
    n: int
    inputs: dict[str, np.ndarray]
    uniforms: dict[str, Any]
    sampler: Any

    @property
    def entry(self) -> FuncSym:
        return self.stage.entry

    def interpreter(self, precision: str, *, half: bool = False) -> Interpreter:
        """An interpreter (no NaN/Inf events) that reads these uniforms and textures."""
        it = Interpreter(self.effect._compilation.checked, precision=precision, track=False,
                         half=half)
        it.uniform_values = self.uniforms
        it.sampler = self.sampler
        return it

    def run(self, it: Interpreter) -> None:
        with np.errstate(all="ignore"):
            it.run(self.stage, self.inputs, self.n)


def ordinary_run(effect: Any, ir: StageIR, values: dict[str, Any], n: int,
                 seed: int) -> OrdinaryRun:
    """``n`` lanes of ordinary inputs (varyings uniform in [-1, 1], COLORn in [0, 1]; the
    stage's float uniforms by ``ordinary_uniform``; random textures), rounded to float32."""
    rng = np.random.default_rng(seed)
    inputs = {v.semantic: f32(ordinary(v, rng, n)) for v in ir.inputs
              if isinstance(v.type, Numeric)}
    probe = Interpreter(ir.cm)
    probe._begin(n)
    unis: dict[str, Any] = {}
    for g in ir.uniforms:
        if not g.const and isinstance(g.type, Numeric):
            unis[g.name] = f32(np.asarray(probe.flatten(ordinary_uniform(probe, g, values),
                                                        g.type)))
    return OrdinaryRun(effect, ir, n, inputs, unis, RandomTextures(n, rng))
