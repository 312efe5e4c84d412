"""Numerical analyses of an effect's shaders: stability on extreme inputs, accuracy vs run time.

Input:  an effect path (or text), a technique and pass (all of them for ``stability``).
Output: ``StabilityReport`` (every source location where finite operands produced NaN/Inf, with
        the inputs that triggered it) and ``AccuracyReport`` (GPU and wall time of the compiled
        pixel shader next to its error against the float64 interpreter). Both are plain data
        with ``to_json()``.

Stability (``stability``): each pass's vertex and pixel entries run in the interpreter
(``fxc.analysis.interp``, float32 by default: the GPU's precision) over a lane grid:
- ``ORDINARY_FIRST`` lanes: varyings uniform in [-1, 1] (COLORn in [0, 1]), uniforms at their
  initial values (no initialiser: 0, square matrices identity), textures random in [0, 1];
- for every input slot (each varying, each numeric uniform the entry reaches, each texture it
  samples), ``ORDINARY`` lanes again with only that slot set to each value of ``EXTREMES``
  (0 = a zero-length vector, -0, +/-1e-38, +/-1e38, +/-Inf, NaN, unit axes, near-equal
  components 0.7, 0.7+1e-6, ...; textures: black,
  white, mid-grey (a mid-grey normal map decodes to a zero vector)).
An issue is a source expression whose operands were finite on some lane but whose value was
NaN or Inf there (the interpreter's ``BadValue``); its triggers are the (slot, value) pairs of
those lanes (``ordinary inputs`` when it also happens without any extreme value).
Precision loss (``bits``, on the float32 leg): the same lanes, inputs rounded to float32, run
again in float32 and float64 recording every expression's value; a ``Loss`` is an expression
where float32 first loses more than ``bits`` bits against float64 on finite values
(``fxc.analysis.precision``), with the worst lane's trigger, inputs and values and a stable
rewrite where a standard one exists.

Accuracy (``accuracy``), "probe" mode, chosen because it is exact: the pass is lowered with
the probe (``lower_pass(probe=True)``: the GLSL writer declares each varying ``v_X`` as a
plain variable that main() first reads with ``texelFetch`` from an RGBA32F texture
``fxc_probe_X`` at the pixel's own coordinate, instead of interpolating it). Every pixel of a
WxH RGBA32F target then runs the shader on exactly the float32 input values we chose (uniform
in [-1, 1]; textures random, sampled nearest with wrap on both sides), and the interpreter runs
the entry on the same values in float64 (the reference) and float32 (to separate rounding from
formula error). The full-screen triangle is drawn ``reps`` times; GPU time is the median of
``ctx.query(time=True)`` (GL_TIME_ELAPSED), wall time the median of draw + ``ctx.finish()``;
both include the probe's texel fetches and the RGBA32F writes (a full-screen pass's cost, not
the ALU time alone).
Errors are over every non-discarded pixel and every component of each COLORn output: max
absolute, max relative (where |reference| > 1e-30) and max ULP, the distance in float32 steps
between the GPU value and the float32-rounded reference.
"""
from __future__ import annotations

import os
import time
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym, VarSym
from fxc.analysis import precision as _prec
from fxc.analysis import stable_forms as _forms
from fxc.analysis import ulp as _ulp
from fxc.diagnostics import CODES, Diagnostics, FxcError
from fxc.analysis.interp import (BoundGlobal, ImageSampler, InputSlot, Interpreter, InterpError,
                                 entry_inputs)
from fxc.sema.types import Numeric, ObjectType

CODES.update({
    "E0560": "the reference interpreter cannot evaluate this shader",
    "E0561": "accuracy check not available (no OpenGL context or the pass does not compile)",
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
# Reports


@dataclass(slots=True)
class Trigger:
    input: str            # 'IN.normal', 'uniform materialShininess', 'texture normalMap'
    value: str            # '0', '1e38', 'NaN', 'ordinary inputs', ...
    lanes: int


@dataclass(slots=True)
class Issue:
    technique: str
    pass_name: str
    stage: str            # 'vertex' | 'pixel'
    entry: str
    function: str         # the function the expression is in
    file: str
    line: int
    col: int
    expression: str
    kind: str             # 'NaN' | 'Inf'
    lanes: int
    triggers: list[Trigger] = field(default_factory=list)
    also: list[str] = field(default_factory=list)     # other 'Tech/pass' with the same issue
    precision: str = "float32"                        # where it happens: float32/float64/both

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"

    @property
    def ordinary(self) -> bool:
        return any(t.value == "ordinary inputs" for t in self.triggers)


@dataclass(slots=True)
class Loss:
    """Float32 loses more than ``StabilityReport.bits`` bits against float64 here first."""
    technique: str
    pass_name: str
    stage: str
    entry: str
    file: str
    line: int
    col: int
    expression: str
    bits: float                  # worst lane's bits lost (of float32's 24)
    lanes: int
    trigger: Trigger             # the worst lane's input group
    inputs: dict[str, list[float]] = field(default_factory=dict)   # the worst lane's inputs
    float32: list[float] = field(default_factory=list)
    float64: list[float] = field(default_factory=list)
    suggestion: str | None = None
    kind: str = "rounding"       # the worst lane's: 'rounding' | 'collapse' | 'Inf' | 'NaN'
    kinds: list[str] = field(default_factory=list)   # every lane's kind (stable_forms)
    also: list[str] = field(default_factory=list)

    @property
    def where(self) -> str:
        return f"{self.file}:{self.line}:{self.col}"


@dataclass(slots=True)
class StabilityReport:
    path: str
    precision: str
    issues: list[Issue] = field(default_factory=list)
    losses: list[Loss] = field(default_factory=list)
    bits: float | None = None                            # the loss threshold (None: not run)
    checked: list[str] = field(default_factory=list)     # 'Tech/pass vertex LightingVS (N lanes)'
    skipped: list[str] = field(default_factory=list)     # what could not be interpreted, and why
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        d = asdict(self)
        for i, iss in zip(d["issues"], self.issues):
            i["where"] = iss.where
        for i, loss in zip(d["losses"], self.losses):
            i["where"] = loss.where
        return d


@dataclass(slots=True)
class AccuracyReport:
    path: str
    technique: str
    pass_name: str
    entry: str
    device: str
    software: bool
    size: tuple[int, int]
    reps: int
    gpu_time_ms: float | None          # median GL_TIME_ELAPSED per draw
    wall_time_ms: float                # median draw + finish
    lanes: int                         # pixels compared (not discarded, finite reference)
    max_abs: float
    max_rel: float
    max_ulp: int
    mean_ulp: float
    f32_max_ulp: int                   # float32 interpreter vs float64: rounding alone
    nonfinite_mismatch: int            # pixels where exactly one of GPU/reference is NaN/Inf
    worst: dict[str, Any] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return asdict(self)


# --------------------------------------------------------------------------------------------
# Shared helpers


def _load(path: str, defines: dict[str, str] | None, include_dirs: tuple[str, ...]) -> Any:
    from fxc.api import load
    return load(path, defines=defines, include_dirs=include_dirs)


def _probe_program(comp: Any, technique: str, pass_name: str) -> Any:
    """The pass compiled for the accuracy probe: the fragment stage reads each varying from a
    texture at its own pixel (``GlslOptions.probe_inputs``; ``StageSource.probes`` lists them)."""
    from fxc.ir.lower import lower_pass
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    return lower_pass(comp, technique, pass_name, "glsl330", d, probe=True)


def _pass_entries(comp: Any, technique: str, pass_name: str
                  ) -> list[tuple[str, FuncSym, str, list[Any]]]:
    """(stage, entry, profile, bound compile-argument values) of a pass."""
    from fxc.ir.passes import eval_args, find_pass, pass_shaders
    cm: CheckedModule = comp.checked
    found = find_pass(comp.module, technique, pass_name, comp.effect)
    if found is None:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0502", f"no pass '{pass_name}' in technique '{technique}'")
        raise FxcError(d)
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    out = []
    for stage, (ce, _st) in pass_shaders(cm, found[1], d).items():
        if ce is None or stage not in ("vertex", "fragment"):
            continue
        fs = [f for f in cm.function(ce.entry) if f.decl.body is not None]
        if not fs:
            continue
        bound: list[Any] = []
        for expr, v in eval_args(cm, ce.args, d):
            if isinstance(expr, ast.Ident) and expr.name in cm.globals:
                g = cm.globals[expr.name]
                bound.append(expr.name if isinstance(g.type, ObjectType) else BoundGlobal(g.name))
            else:
                bound.append(v)
        out.append(("pixel" if stage == "fragment" else "vertex", fs[0], ce.profile, bound))
    return out


def reachable(f: FuncSym) -> tuple[list[VarSym], list[FuncSym]]:
    """The globals ``f`` reads (transitively through its callees) and the functions it calls."""
    seen: list[FuncSym] = []
    glob: list[VarSym] = []

    def visit(g: FuncSym) -> None:
        if g in seen:
            return
        seen.append(g)
        for v in g.globals_used:
            if v not in glob:
                glob.append(v)
        for c in g.callees:
            visit(c)
    visit(f)
    return glob, seen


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


def _ordinary(slot: InputSlot, rng: np.random.Generator, n: int) -> np.ndarray:
    k = slot.type.size
    if slot.semantic.startswith("COLOR"):
        return rng.uniform(0, 1, (n, k))
    return rng.uniform(-1, 1, (n, k))


def _extreme(name: str, value: float | None, k: int) -> np.ndarray:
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


# --------------------------------------------------------------------------------------------
# Stability


@dataclass(slots=True)
class _Slot:
    label: str
    kind: str                  # 'varying' | 'uniform' | 'texture'
    size: int
    varying: InputSlot | None = None
    uniform: VarSym | None = None
    texture: str | None = None


class _StabilitySampler:
    """Random textures in [0, 1] (8x8, nearest, wrap), with per-lane overrides."""

    def __init__(self, n: int, rng: np.random.Generator) -> None:
        self.rng = rng
        self.images: dict[str, np.ndarray] = {}
        self.overrides: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        self.inner = ImageSampler(filter="nearest")

    def __call__(self, sampler: str, texture: str | None, kind: str, coord: np.ndarray,
                 lod: np.ndarray | None) -> np.ndarray:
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


def stability(source: str | os.PathLike, technique: str | None = None, pass_name: str | None = None,
              *, precision: str = "float32", defines: dict[str, str] | None = None,
              include_dirs: tuple[str, ...] = (), seed: int = 1,
              bits: float | None = 12) -> StabilityReport:
    """``precision``: 'float32' (the GPU's), 'float64', or 'both' (each issue then says in
    which precisions it happens: 'float32' alone means overflow/underflow of float32, e.g.
    ``length(v)`` of a 1e38 vector). ``bits``: report where float32 loses more than this many
bits against float64 (None: do not check)."""
    if precision not in ("float32", "float64", "both"):
        raise ValueError("precision must be float32, float64 or both")
    effect = _load(os.fspath(source), defines, include_dirs)
    if precision == "both":
        r32 = _stability(effect, technique, pass_name, "float32", seed, bits)
        r64 = _stability(effect, technique, pass_name, "float64", seed, None)
        keys64 = {_key(i) for i in r64.issues}
        keys32 = {_key(i) for i in r32.issues}
        for i in r32.issues:
            i.precision = "both" if _key(i) in keys64 else "float32"
        r32.issues += [i for i in r64.issues if _key(i) not in keys32]
        r32.issues.sort(key=lambda i: (i.file, i.line, i.col, i.stage))
        r32.precision = "both"
        return r32
    return _stability(effect, technique, pass_name, precision, seed,
                      bits if precision == "float32" else None)


def _key(i: Issue) -> tuple[Any, ...]:
    # One issue per source location and stage: a helper shared by several entries or passes
    # is reported once (the others are listed in ``also``).
    return (i.file, i.line, i.col, i.stage)


def _stability(effect: Any, technique: str | None, pass_name: str | None, precision: str,
               seed: int, bits: float | None) -> StabilityReport:
    comp = effect._compilation
    report = StabilityReport(comp.path, precision, bits=bits)
    values = uniform_values(effect)
    for tech in effect.techniques:
        if technique is not None and tech.name != technique:
            continue
        for p in tech.passes:
            if pass_name is not None and p.name != pass_name:
                continue
            for stage, f, profile, bound in _pass_entries(comp, tech.name, p.name):
                tag = f"{tech.name}/{p.name} {stage} {f.name}"
                try:
                    _stability_entry(report, effect, tech.name, p.name, stage, f, profile,
                                     bound, values, precision, seed, tag, bits)
                except InterpError as e:
                    report.skipped.append(f"{tag}: {e}")
                except (ValueError, TypeError, IndexError, KeyError) as e:
                    # An interpreter gap, not a property of the shader: report it, keep going.
                    report.skipped.append(f"{tag}: internal interpreter error: "
                                          f"{type(e).__name__}: {e}")
    report.issues = _merge(report.issues)
    report.losses = _merge_losses(report.losses)
    return report


def _merge_losses(losses: list[Loss]) -> list[Loss]:
    """One loss per (location, stage), the worst lane's kept; other passes in ``also``."""
    out: dict[tuple[Any, ...], Loss] = {}
    for x in sorted(losses, key=lambda x: -x.bits):
        key = (x.file, x.line, x.col, x.stage)
        m = out.get(key)
        if m is None:
            out[key] = x
            continue
        tag = f"{x.technique}/{x.pass_name}"
        if tag not in m.also and tag != f"{m.technique}/{m.pass_name}":
            m.also.append(tag)
        m.lanes += x.lanes
    return sorted(out.values(), key=lambda x: (x.file, x.line, x.col, x.stage))


def _merge(issues: list[Issue]) -> list[Issue]:
    """One issue per (location, stage): passes and entries that share the code report it
    once, with the others listed in ``also`` and lanes/triggers summed."""
    out: dict[tuple[Any, ...], Issue] = {}
    for i in issues:
        key = _key(i)
        m = out.get(key)
        if m is None:
            out[key] = i
            continue
        if i.kind == "NaN":
            m.kind = "NaN"
        tag = f"{i.technique}/{i.pass_name}" + (f" {i.entry}" if i.entry != m.entry else "")
        if tag not in m.also and tag != f"{m.technique}/{m.pass_name}":
            m.also.append(tag)
        m.lanes += i.lanes
        trig = {(t.input, t.value): t for t in m.triggers}
        for t in i.triggers:
            if (t.input, t.value) in trig:
                trig[(t.input, t.value)].lanes += t.lanes
            else:
                m.triggers.append(t)
    return sorted(out.values(), key=lambda i: (i.file, i.line, i.col, i.stage))


def _slots(cm: CheckedModule, f: FuncSym, bound: list[Any],
           texture_of: dict[str, str | None]) -> list[_Slot]:
    slots = [_Slot(s.name, "varying", s.type.size, varying=s) for s in entry_inputs(f)]
    glob, _ = reachable(f)
    unbound = [p for p in f.params if "uniform" in p.qualifiers][len(bound):]
    via_args = [cm.globals[b.name] for b in bound if isinstance(b, BoundGlobal)
                and b.name in cm.globals]
    for g in glob + [g for g in via_args if g not in glob] + unbound:
        if g.kind not in ("global", "param") or g.const:
            continue
        t = g.type
        if isinstance(t, Numeric) and t.is_float:
            slots.append(_Slot(f"uniform {g.name}", "uniform", t.size, uniform=g))
        elif isinstance(t, ObjectType) and t.is_sampler:
            tex = texture_of.get(g.name) or g.name
            slots.append(_Slot(f"texture {tex}", "texture", 4, texture=tex))
        elif isinstance(t, ObjectType) and t.is_texture:
            slots.append(_Slot(f"texture {g.name}", "texture", 4, texture=g.name))
    return slots


def _stability_entry(report: StabilityReport, effect: Any, tech: str, pass_name: str,
                     stage: str, f: FuncSym, profile: str, bound: list[Any],
                     values: dict[str, Any], precision: str, seed: int, tag: str,
                     bits: float | None = None) -> None:
    rng = np.random.default_rng(seed)
    cm: CheckedModule = effect._compilation.checked
    slots = _slots(cm, f, bound, {smp.name: smp.texture for smp in effect.samplers})
    groups: list[tuple[int, str]] = [(-1, "ordinary inputs")]
    for si, s in enumerate(slots):
        ex = TEXTURE_EXTREMES if s.kind == "texture" else EXTREMES
        for name, _v in ex:
            if (name.startswith("unit") or name == "near-equal") and s.size < 2:
                continue
            groups.append((si, name))
    sizes = [ORDINARY_FIRST] + [ORDINARY] * (len(groups) - 1)
    n = sum(sizes)
    lane_group = np.repeat(np.arange(len(groups)), sizes)
    # Ordinary values: the ordinary group's own lanes, then its first ORDINARY lanes repeated
    # for every other group.
    base: dict[int, np.ndarray] = {}
    for si, s in enumerate(slots):
        if s.kind == "varying":
            assert s.varying is not None
            o = _ordinary(s.varying, rng, ORDINARY_FIRST)
            base[si] = np.concatenate([o, np.tile(o[:ORDINARY], (len(groups) - 1, 1))])
    interp = Interpreter(cm, precision=precision, profile=profile, effect=effect)
    interp.n = n
    for si, s in enumerate(slots):
        if s.kind == "uniform":
            assert s.uniform is not None
            interp._begin(n)
            v = ordinary_uniform(interp, s.uniform, values)
            base[si] = np.array(interp.flatten(v, s.uniform.type), dtype=np.float64)
    sampler = _StabilitySampler(n, rng)
    interp.sampler = sampler
    for gi, (si, name) in enumerate(groups):
        if si < 0:
            continue
        lanes = lane_group == gi
        s = slots[si]
        if s.kind == "texture":
            assert s.texture is not None
            val = dict(TEXTURE_EXTREMES)[name]
            m, v = sampler.overrides.get(s.texture, (np.zeros(n, bool), np.zeros((n, 4))))
            v = v.copy()
            v[lanes] = val
            sampler.overrides[s.texture] = (m | lanes, v)
            continue
        value = dict(EXTREMES)[name]
        base[si][lanes] = _extreme(name, value, s.size)
    inputs = {s.varying.semantic: base[si] for si, s in enumerate(slots)
              if s.kind == "varying" and s.varying is not None}
    uniforms = {s.uniform.name: base[si] for si, s in enumerate(slots) if s.kind == "uniform"
                and s.uniform is not None}
    interp.uniform_values = uniforms
    bound_values = [_bound_value(b, p) for b, p in zip(
        bound, [p for p in f.params if "uniform" in p.qualifiers])]
    with np.errstate(all="ignore"):
        res = interp.run(f, inputs, n, bound=bound_values, profile=profile)
    if bits is not None:
        _losses(report, effect, (tech, pass_name, stage, f, profile), bound_values, inputs,
                uniforms, sampler, bits, slots, base, groups, lane_group)
    report.checked.append(f"{tag} ({n} lanes)")
    report.notes.extend(f"{tag}: {x}" for x in res.notes)
    for ev in res.events:
        trig: dict[tuple[int, str], int] = {}
        for gi in lane_group[ev.mask]:
            key = groups[gi]
            trig[key] = trig.get(key, 0) + 1
        triggers = [Trigger("" if si < 0 else slots[si].label, name, c)
                    for (si, name), c in sorted(trig.items(), key=lambda kv: (kv[0][0] >= 0,
                                                                              -kv[1]))]
        report.issues.append(Issue(tech, pass_name, stage, f.name, ev.function, ev.file, ev.line,
                                   ev.col, ev.text, ev.kind, ev.lanes, triggers,
                                   precision=precision))


def _losses(report: StabilityReport, effect: Any, where: tuple[str, str, str, FuncSym, str],
            bound_values: list[Any], inputs: dict[str, np.ndarray],
            uniforms: dict[str, np.ndarray], sampler: Any, bits: float, slots: list[_Slot],
            base: dict[int, np.ndarray], groups: list[tuple[int, str]],
            lane_group: np.ndarray) -> None:
    """Run the entry in float32 and float64 on float32-exact inputs, recording values, and
    add a ``Loss`` per expression where float32 first loses more than ``bits`` bits."""
    tech, pass_name, stage, f, profile = where
    cm: CheckedModule = effect._compilation.checked

    def f32(a: np.ndarray) -> np.ndarray:
        return np.asarray(a, np.float64).astype(np.float32).astype(np.float64)

    ins = {k: f32(v) for k, v in inputs.items()}
    unis = {k: f32(v) for k, v in uniforms.items()}
    n = len(lane_group)
    recs = []
    for prec in ("float32", "float64"):
        it = Interpreter(cm, precision=prec, profile=profile, effect=effect, track=False)
        it.uniform_values = unis
        it.sampler = sampler
        it.record = {}
        with np.errstate(all="ignore"):
            it.run(f, ins, n, bound=bound_values, profile=profile)
        recs.append(it.record)
    sm = cm.module.source_map

    def text(e: Any) -> str:
        return " ".join(sm.text[e.span.start:e.span.end].split())

    for fd in _prec.attribute(recs[0], recs[1], bits, cm):
        kinds = {int(i): _prec.kind_of(fd.float32[i], fd.float64[i])
                 for i in np.flatnonzero(fd.lanes)}
        # the worst lane: most bits lost, a NaN/Inf before a rounding loss of as many bits
        lane = max(kinds, key=lambda i: (fd.bits[i], -_forms.SEVERITY.index(kinds[i]), -i))
        kind = kinds[lane]
        si, name = groups[lane_group[lane]]
        o = sm.origin(fd.expr.span.start)
        report.losses.append(Loss(
            tech, pass_name, stage, f.name, o.file, o.line, o.col, text(fd.expr),
            round(float(fd.bits[lane]), 1), int(fd.lanes.sum()),
            Trigger("" if si < 0 else slots[si].label, name, int(fd.lanes.sum())),
            {s.label: [float(x) for x in f32(base[i][lane])] for i, s in enumerate(slots)
             if i in base and base[i].ndim == 2},
            [float(x) for x in fd.float32[lane]], [float(x) for x in fd.float64[lane]],
            _forms.suggest_all(fd.expr, text, list(kinds.values())), kind,
            sorted(set(kinds.values()), key=_forms.SEVERITY.index)))


def _bound_value(b: Any, p: VarSym) -> Any:
    if isinstance(b, BoundGlobal):
        return b
    if isinstance(p.type, ObjectType):
        return str(b)
    return b


# --------------------------------------------------------------------------------------------
# Accuracy


_PROBE_VS = """#version 330 core
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""


def ulp_distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Raw ULP distance on the conformance runner's monotonic float32 line (NaN not special-
    cased: callers compare only lanes finite on both sides)."""
    return np.abs(_ulp.ordered(a) - _ulp.ordered(b))


def _set_uniform(prog: Any, name: str, flat: np.ndarray, type_name: str) -> None:
    if name not in prog:
        return
    u = prog[name]
    fmt = getattr(u, "fmt", "") or ""
    if type_name.startswith("bool"):
        vals = [bool(x) for x in flat]
        u.value = vals[0] if len(vals) == 1 else tuple(vals)
        return
    dt = np.int32 if ("i" in fmt or type_name.startswith(("int", "uint"))) else np.float32
    data = np.ascontiguousarray(flat.astype(dt))
    need = u.array_length * u.dimension * 4 if hasattr(u, "dimension") else data.nbytes
    raw = data.tobytes()
    if len(raw) < need:
        raw += bytes(need - len(raw))
    u.write(raw[:need])


def accuracy(source: str | os.PathLike, technique: str, pass_name: str | None = None, *,
             size: tuple[int, int] = (128, 128), reps: int = 20, gpu: bool | None = None,
             defines: dict[str, str] | None = None, include_dirs: tuple[str, ...] = (),
             seed: int = 1) -> AccuracyReport:
    """Time the pass's compiled pixel shader and compare it with the float64 interpreter.

    Steps: pick the pass's pixel entry; choose float32 inputs per pixel (varyings, uniforms,
    textures); run the compiled GLSL on those exact inputs and time it (``_run_probe``); run
    the interpreter in float64 (the reference) and float32 (rounding alone); compare.
    """
    effect = _load(os.fspath(source), defines, include_dirs)
    comp = effect._compilation
    pass_name = _pass_name(effect, comp, technique, pass_name)
    entries = [e for e in _pass_entries(comp, technique, pass_name) if e[0] == "pixel"]
    if not entries:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0561", f"pass '{technique}/{pass_name}' has no pixel shader")
        raise FxcError(d)
    _stage, f, profile, bound = entries[0]
    program = _probe_program(comp, technique, pass_name)
    assert program.fragment is not None
    w, h = size
    rng = np.random.default_rng(seed)
    cm: CheckedModule = comp.checked

    slots = entry_inputs(f)
    px, py, inputs = _probe_inputs(slots, w, h, rng)
    values = uniform_values(effect)
    flat_uniforms = _probe_uniforms(effect, program, values)
    textures = {s.texture or s.sampler: rng.uniform(0, 1, (16, 16, 4)).astype(np.float32)
                .astype(np.float64) for s in program.samplers}

    from fxc.runtime.context import shared_context  # type: ignore[import-not-found]
    glc = shared_context(gpu, current=False)
    run = _run_probe(glc, program, slots, inputs, flat_uniforms, textures, (w, h), reps)

    # The reference (float64) and the float32 interpreter on the same inputs.
    uniform_params = [p for p in f.params if "uniform" in p.qualifiers]

    def interp_run(precision: str) -> Any:
        it = Interpreter(cm, precision=precision, uniforms=values, profile=profile, effect=effect,
                         sampler=ImageSampler(images=textures, filter="nearest"), track=False)
        with np.errstate(all="ignore"):
            return it.run(f, inputs, w * h, bound=[_bound_value(b, p) for b, p in
                                                    zip(bound, uniform_params)], profile=profile)
    try:
        ref = interp_run("float64")
        r32 = interp_run("float32")
    except InterpError as e:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0560", f"the reference interpreter cannot evaluate '{f.name}' "
                f"({technique}/{pass_name}): {e}", f.decl.name_span or f.decl.span)
        raise FxcError(d) from None
    cmp = _compare(run.colors, run.outputs, ref, r32, slots, inputs, px, py)

    notes = []
    derivatives = sorted({i for g in reachable(f)[1] for i in g.intrinsics_used}
                         & _DERIVATIVES)
    if derivatives:
        # Lanes are independent pixels, not 2x2 quads: the interpreter's derivatives are 0.
        notes.append(f"uses {', '.join(derivatives)}: the reference takes derivatives as 0, so "
                     "outputs that depend on them are not comparable")
    if not run.gpu_ms:
        notes.append("GL_TIME_ELAPSED returned 0: GPU time not available on this context")
    if int(ref.discarded.sum()):
        notes.append(f"{int(ref.discarded.sum())} pixels discarded (not compared)")
    return AccuracyReport(comp.path, technique, pass_name, f.name, glc.describe(), glc.software,
                          (w, h), reps, float(np.median(run.gpu_ms)) if run.gpu_ms else None,
                          float(np.median(run.wall_ms)), int((~ref.discarded).sum()),
                          cmp.abs_max, cmp.rel_max, cmp.ulp_max, cmp.ulp_sum / max(cmp.count, 1),
                          cmp.f32_ulp, cmp.mismatch, cmp.worst, notes)


def _pass_name(effect: Any, comp: Any, technique: str, pass_name: str | None) -> str:
    """The named pass, or the technique's first; an unknown technique lists the known ones."""
    try:
        tech = effect.technique(technique)
    except KeyError:
        d = Diagnostics(source_map=comp.diagnostics.source_map)
        d.error("E0502", f"no technique '{technique}' (have: "
                f"{', '.join(t.name for t in effect.techniques)})")
        raise FxcError(d) from None
    return pass_name if pass_name is not None else tech.passes[0].name


_BUILTIN_INPUTS = ("VPOS", "POSITION", "VFACE")
_DERIVATIVES = {"ddx", "ddy", "fwidth", "ddx_coarse", "ddy_coarse", "ddx_fine", "ddy_fine"}


def _probe_inputs(slots: list[InputSlot], w: int, h: int, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    """Float32 input values per lane; pixel (x, y) is lane y*w + x (GL rows, bottom first)."""
    n = w * h
    xs, ys = np.meshgrid(np.arange(w), np.arange(h))
    px, py = xs.ravel().astype(np.float64), ys.ravel().astype(np.float64)
    inputs: dict[str, np.ndarray] = {}
    for s in slots:
        base = s.semantic.rstrip("0123456789")
        if base == "VPOS":
            inputs[s.semantic] = np.stack([px, py], axis=1)
        elif base == "POSITION":
            inputs[s.semantic] = np.stack([px + 0.5, py + 0.5, np.full(n, 0.5), np.ones(n)], 1)
        elif base == "VFACE":
            inputs[s.semantic] = np.ones((n, 1))
        else:
            inputs[s.semantic] = _ordinary(s, rng, n).astype(np.float32).astype(np.float64)
    return px, py, inputs


def _probe_uniforms(effect: Any, program: Any, values: dict[str, Any]
                    ) -> dict[str, tuple[np.ndarray, str]]:
    """Flat values of the program's numeric uniforms (initial values, else ordinary ones);
    ``values`` is updated so the interpreter reads the same numbers."""
    cm: CheckedModule = effect._compilation.checked
    probe = Interpreter(cm, effect=effect)
    probe._begin(1)
    flat_uniforms: dict[str, tuple[np.ndarray, str]] = {}
    for u in program.uniforms:
        g = cm.globals.get(u.parameter)
        if g is None or not isinstance(g.type, (Numeric, T.ArrayType)):
            continue
        v = ordinary_uniform(probe, g, values)
        flat_uniforms[u.name] = (np.asarray(probe.flatten(v, g.type))[0].astype(np.float64),
                                 u.type)
        values[g.name] = flat_uniforms[u.name][0]
    return flat_uniforms


@dataclass(slots=True)
class _ProbeRun:
    colors: list[Any]                    # the program's COLORn outputs, by location
    outputs: dict[str, np.ndarray]       # semantic -> (n, 4) float32 read back
    gpu_ms: list[float]
    wall_ms: list[float]


def _run_probe(glc: Any, program: Any, slots: list[InputSlot], inputs: dict[str, np.ndarray],
               flat_uniforms: dict[str, tuple[np.ndarray, str]],
               textures: dict[str, np.ndarray], size: tuple[int, int], reps: int) -> _ProbeRun:
    """Draw the probe version of the fragment shader ``reps`` times and read the outputs.

    moderngl draws into the *current* context: ours is made current for the GL work and the
    previously current one (a host's, a test helper's) is given back afterwards. A varying the
    pass's vertex stage does not write is not an ``in`` of the fragment code (lowering gives it
    (0, 0, 0, 1)), so ``inputs`` is set to the same for the reference.
    """
    import moderngl
    w, h = size
    n = w * h
    ctx = glc.ctx
    with glc.active():
        # Lowered with the probe (lower_pass(probe=True)): the varyings come from textures.
        code, fetched = program.fragment.code, program.fragment.probes
        prog = ctx.program(vertex_shader=_PROBE_VS, fragment_shader=code)
        for name, (flat, tname) in flat_uniforms.items():
            _set_uniform(prog, name, flat, tname)
        gl_objects: list[Any] = []

        def texture(data: bytes, tsize: tuple[int, int], dtype: str, unit: int) -> Any:
            t = ctx.texture(tsize, 4, data, dtype=dtype)
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            t.use(location=unit)
            gl_objects.append(t)
            return t

        unit = 0
        for s in program.samplers:
            img = textures[s.texture or s.sampler]
            t = texture(img.astype("f4").tobytes(), (img.shape[1], img.shape[0]), "f4", s.unit)
            t.repeat_x = t.repeat_y = True
            if s.name in prog:
                prog[s.name].value = s.unit
            unit = max(unit, s.unit + 1)
        fetched_names = {name for name, _t, _i in fetched}
        for s in slots:
            base = s.semantic.rstrip("0123456789")
            if base not in _BUILTIN_INPUTS and f"v_{s.semantic}" not in fetched_names:
                k = s.type.size
                inputs[s.semantic] = np.broadcast_to(np.array([0.0, 0.0, 0.0, 1.0])[:k], (n, k))
        by_varying = {f"v_{sem}": sem for sem in inputs}
        for name, texname, is_int in fetched:
            sem = by_varying.get(name)
            data = np.zeros((n, 4), np.float64)
            data[:, 3] = 1.0
            if sem is not None:
                a = inputs[sem]
                data[:, :a.shape[1]] = a
            dtype = "i4" if is_int else "f4"
            texture(data.astype(dtype).tobytes(), (w, h), dtype, unit)
            if texname in prog:
                prog[texname].value = unit
            unit += 1
        outs = sorted(program.outputs, key=lambda o: o.location)
        colors = [o for o in outs if o.semantic.startswith("COLOR")]
        attachments = [ctx.renderbuffer((w, h), 4, dtype="f4") for _ in colors] or \
            [ctx.renderbuffer((w, h), 4, dtype="f4")]
        depth = ctx.depth_renderbuffer((w, h))
        fbo = ctx.framebuffer(attachments, depth)
        gl_objects += attachments + [depth, fbo]
        vao = ctx.vertex_array(prog, [])
        fbo.use()
        ctx.viewport = (0, 0, w, h)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.BLEND | moderngl.CULL_FACE)
        gpu_ms, wall_ms = _timed_draws(ctx, fbo, vao, reps)
        outputs = {o.semantic: np.frombuffer(fbo.read(components=4, dtype="f4", attachment=i),
                                             np.float32).reshape(n, 4)
                   for i, o in enumerate(colors)}
        for o in gl_objects + [vao, prog]:
            o.release()
    return _ProbeRun(colors, outputs, gpu_ms, wall_ms)


def _timed_draws(ctx: Any, fbo: Any, vao: Any, reps: int) -> tuple[list[float], list[float]]:
    """``reps`` timed draws after two warm-up draws (shader compile, first upload): GPU time
    from GL_TIME_ELAPSED queries (empty when the context reports 0) and wall time, in ms."""
    import moderngl
    sentinel = -12345.0
    gpu_ms: list[float] = []
    wall_ms: list[float] = []
    for i in range(reps + 2):
        fbo.clear(sentinel, sentinel, sentinel, sentinel)
        ctx.finish()
        q = ctx.query(time=True)
        t0 = time.perf_counter()
        with q:
            vao.render(moderngl.TRIANGLES, vertices=3)
        ctx.finish()
        t1 = time.perf_counter()
        if i >= 2:
            wall_ms.append((t1 - t0) * 1e3)
            if q.elapsed:
                gpu_ms.append(q.elapsed / 1e6)
    return gpu_ms, wall_ms


@dataclass(slots=True)
class _Comparison:
    abs_max: float = 0.0
    rel_max: float = 0.0
    ulp_max: int = 0
    ulp_sum: float = 0.0
    count: int = 0
    f32_ulp: int = 0
    mismatch: int = 0                    # lanes finite on one side, not on the other
    worst: dict[str, Any] = field(default_factory=dict)


def _compare(colors: list[Any], gpu_out: dict[str, np.ndarray], ref: Any, r32: Any,
             slots: list[InputSlot], inputs: dict[str, np.ndarray], px: np.ndarray,
             py: np.ndarray) -> _Comparison:
    """GPU outputs against the float64 reference (and the float32 interpreter's own error)."""
    c = _Comparison()
    keep = ~ref.discarded
    for o in colors:
        k = T.flat_size(T.parse_builtin(o.type) or T.vec("float", 4))
        gv = gpu_out[o.semantic][:, :k].astype(np.float64)
        r = np.asarray(ref.outputs[o.semantic], np.float64)[:, :k]
        r3 = np.asarray(r32.outputs[o.semantic], np.float64)[:, :k]
        fin_r, fin_g = np.isfinite(r), np.isfinite(gv)
        c.mismatch += int((keep[:, None] & (fin_r != fin_g)).any(axis=1).sum())
        ok = keep[:, None] & fin_r & fin_g
        if not ok.any():
            continue
        err = np.abs(gv - r)
        ulp = ulp_distance(gv, r.astype(np.float32))
        ulp3 = ulp_distance(r3, r.astype(np.float32))
        with np.errstate(all="ignore"):
            rel = np.where(np.abs(r) > 1e-30, err / np.abs(r), 0.0)
        c.abs_max = max(c.abs_max, float(err[ok].max()))
        c.rel_max = max(c.rel_max, float(rel[ok].max()))
        c.f32_ulp = max(c.f32_ulp, int(ulp3[ok & np.isfinite(r3)].max(initial=0)))
        c.ulp_sum += float(ulp[ok].sum())
        c.count += int(ok.sum())
        u = np.where(ok, ulp, -1)
        lane, comp_i = np.unravel_index(int(np.argmax(u)), u.shape)
        worst_ulp = int(u[lane, comp_i])
        if worst_ulp >= c.ulp_max and (not c.worst or worst_ulp > c.ulp_max
                                       or err[lane, comp_i] > c.worst.get("abs", 0)):
            c.ulp_max = worst_ulp
            c.worst = {"output": o.semantic, "component": "xyzw"[comp_i],
                       "pixel": [int(px[lane]), int(py[lane])], "gpu": float(gv[lane, comp_i]),
                       "reference": float(r[lane, comp_i]), "abs": float(err[lane, comp_i]),
                       "ulp": worst_ulp,
                       "inputs": {s.name: [float(x) for x in inputs[s.semantic][lane]]
                                  for s in slots}}
    return c
