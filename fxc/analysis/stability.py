"""Stability of an effect's shaders: where finite inputs make NaN/Inf, and where float32 loses
precision against float64.

Input:  an effect path (or text), optionally a technique and pass (default: all of them).
Output: ``StabilityReport`` (``fxc.analysis.report``): every source location where finite
        operands produced NaN/Inf, with the inputs that triggered it, and the precision losses.

Each pass's vertex and pixel entries run in the interpreter (``fxc.analysis.interp``, float32
by default: the GPU's precision) over a lane grid (``fxc.analysis.inputs``):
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
Invariant: one issue (and one loss) per source location and stage; the passes and entries that
share the code are listed in its ``also``.
"""
from __future__ import annotations

import functools
import os
from typing import Any

import numpy as np

from fxc.analysis import precision as _prec
from fxc.analysis import stable_forms as _forms
from fxc.analysis.inputs import (EXTREMES, ORDINARY, ORDINARY_FIRST, TEXTURE_EXTREMES,
                                 OrdinaryRun, RandomTextures, Slot, each_entry, extreme,
                                 extreme_name, f32, input_slots, load, ordinary,
                                 ordinary_uniform, uniform_values)
from fxc.analysis.interp import Interpreter, InterpError
from fxc.analysis.report import Issue, Loss, StabilityReport, Trigger, expression_text
from fxc.ir.stage import StageIR
from fxc.sema.check import CheckedModule
from fxc.sema.types import Numeric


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
    effect = load(os.fspath(source), defines, include_dirs)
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
    report = StabilityReport(effect._compilation.path, precision, bits=bits)
    values = uniform_values(effect)
    for tech, pass_, stage, ir in each_entry(effect, technique, pass_name,
                                             problems=report.skipped):
        tag = f"{tech}/{pass_} {stage} {ir.entry.name}"
        try:
            _stability_entry(report, effect, tech, pass_, stage, ir, values, precision, seed,
                             tag, bits)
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


def _stability_entry(report: StabilityReport, effect: Any, tech: str, pass_name: str,
                     stage: str, ir: StageIR, values: dict[str, Any], precision: str,
                     seed: int, tag: str, bits: float | None = None) -> None:
    rng = np.random.default_rng(seed)
    cm: CheckedModule = ir.cm
    f = ir.entry
    slots = input_slots(ir)
    groups: list[tuple[int, str]] = [(-1, "ordinary inputs")]
    for si, s in enumerate(slots):
        ex = TEXTURE_EXTREMES if s.kind == "texture" else EXTREMES
        for name, _v in ex:
            if (name.startswith("unit") or name == "near-equal") and s.size < 2:
                continue
            groups.append((si, extreme_name(name, s.size)))
    sizes = [ORDINARY_FIRST] + [ORDINARY] * (len(groups) - 1)
    n = sum(sizes)
    lane_group = np.repeat(np.arange(len(groups)), sizes)
    # Ordinary values: the ordinary group's own lanes, then its first ORDINARY lanes repeated
    # for every other group.
    base: dict[int, np.ndarray] = {}
    for si, s in enumerate(slots):
        if s.kind == "varying":
            assert s.varying is not None
            o = ordinary(s.varying, rng, ORDINARY_FIRST)
            base[si] = np.concatenate([o, np.tile(o[:ORDINARY], (len(groups) - 1, 1))])
    interp = Interpreter(cm, precision=precision)
    interp.n = n
    for si, s in enumerate(slots):
        if s.kind == "uniform":
            assert s.uniform is not None
            interp._begin(n)
            v = ordinary_uniform(interp, s.uniform, values)
            base[si] = np.array(interp.flatten(v, s.uniform.type), dtype=np.float64)
    sampler = RandomTextures(n, rng)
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
        value = dict(EXTREMES).get(name)      # None for the unit vectors ('unit -y' too)
        base[si][lanes] = extreme(name, value, s.size)
    inputs = {s.varying.semantic: base[si] for si, s in enumerate(slots)
              if s.kind == "varying" and s.varying is not None}
    uniforms = {s.uniform.name: base[si] for si, s in enumerate(slots) if s.kind == "uniform"
                and s.uniform is not None}
    interp.uniform_values = uniforms
    with np.errstate(all="ignore"):
        res = interp.run(ir, inputs, n)
    if bits is not None:
        run = OrdinaryRun(effect, ir, n, {k: f32(v) for k, v in inputs.items()},
                          {k: f32(v) for k, v in uniforms.items()}, sampler)
        _losses(report, run, (tech, pass_name, stage), bits, slots, base, groups, lane_group)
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


def _losses(report: StabilityReport, run: OrdinaryRun, where: tuple[str, str, str],
            bits: float, slots: list[Slot], base: dict[int, np.ndarray],
            groups: list[tuple[int, str]], lane_group: np.ndarray) -> None:
    """Run the entry in float32 and float64 on float32-exact inputs, recording values, and
    add a ``Loss`` per expression where float32 first loses more than ``bits`` bits."""
    tech, pass_name, stage = where
    f = run.entry
    cm: CheckedModule = run.stage.cm
    recs = []
    for prec in ("float32", "float64"):
        it = run.interpreter(prec)
        it.record = {}
        run.run(it)
        recs.append(it.record)
    sm = cm.module.source_map
    text = functools.partial(expression_text, sm)

    def size_of(e: Any) -> int | None:
        t = cm.types.get(id(e))
        return t.size if isinstance(t, Numeric) else None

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
            _forms.suggest_all(fd.expr, text, list(kinds.values()), size_of), kind,
            sorted(set(kinds.values()), key=_forms.SEVERITY.index)))

