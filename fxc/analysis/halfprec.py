"""Where fp16 evaluation of half-precision code changes a shader's result.

Input:  an effect (path), optionally a technique and pass (default: all), a relative tolerance
        ``tol`` and a lane count.
Output: ``HalfReport``: one ``HalfChange`` per source expression where evaluating ``half`` /
        ``min16float`` / ``min10float`` values in fp16 first moves the result more than
        ``tol`` (relative, norm-wise: largest component error over the largest |component|)
        away from the float32 evaluation of the same code, while its operands were still
        within ``tol`` (``fxc.analysis.precision.attribute`` with fp16 as the low precision and
        float32 as the reference), with the worst lane's input, both values and the kind
        ('rounding', 'collapse', 'Inf' for an fp16 overflow past 65504, 'NaN').
Invariants: the fp16 and float32 runs are the same interpreter on the same lanes (only
        ``half=True`` differs), so a change is fp16 rounding alone; each change is reported at
        its origin only (its operands still within ``tol``).

The fp16 run is the interpreter with ``half=True``: every value of a half type is a numpy
float16, rounded after each operation and intrinsic (D3D9 runs half code with the ``_pp``
partial-precision modifier, ESSL as ``mediump``, both allowed to be fp16); ``float`` values
stay float32, conversions between the two round at the conversion, as on such hardware. The
float32 run is what desktop targets compute (``half`` is float there, DESIGN.md). Lanes are
ordinary inputs (``fxc.analysis.inputs.ordinary_run``, as ``fxc.analysis.iterations``), rounded to fp16-exact values where the
varying is declared half.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from fxc.analysis import precision as P
from fxc.analysis.inputs import each_entry, load, ordinary_run, uniform_values
from fxc.analysis.interp import InterpError
from fxc.analysis.report import Site, expression_text, located_json
from fxc.ir.stage import StageIR
from fxc.sema.check import CheckedModule


@dataclass(slots=True)
class HalfChange(Site):
    expression: str
    rel_error: float               # worst lane: |fp16 - float32| / |float32| (norm-wise)
    kind: str
    lanes: int
    inputs: dict[str, list[float]] = field(default_factory=dict)
    half: list[float] = field(default_factory=list)
    float32: list[float] = field(default_factory=list)


@dataclass(slots=True)
class HalfReport:
    path: str
    tol: float
    changes: list[HalfChange] = field(default_factory=list)
    uses_half: bool = False
    skipped: list[str] = field(default_factory=list)

    def to_json(self) -> dict:
        return located_json(self, "changes")


def half_changes(source: str | os.PathLike, technique: str | None = None,
                 pass_name: str | None = None, *, tol: float = 1e-2, lanes: int = 256,
                 seed: int = 1, defines: dict[str, str] | None = None,
                 include_dirs: tuple[str, ...] = ()) -> HalfReport:
    """The expressions where fp16 evaluation of half code first exceeds ``tol`` (module doc)."""
    if not tol > 0:
        raise ValueError("the half tolerance must be > 0")
    effect = load(os.fspath(source), defines, include_dirs)
    comp = effect._compilation
    cm: CheckedModule = comp.checked
    rep = HalfReport(comp.path, tol)
    rep.uses_half = any(getattr(t, "base", None) == "half" for t in cm.types.values())
    if not rep.uses_half:
        return rep
    threshold = P.SIGNIFICAND + math.log2(tol)
    values = uniform_values(effect)
    for tech, pass_, stage, ir in each_entry(effect, technique, pass_name, once=True,
                                             problems=rep.skipped):
        try:
            _entry(rep, effect, (tech, pass_, stage), ir, values, threshold, lanes, seed)
        except (InterpError, ValueError, TypeError, IndexError, KeyError) as e:
            rep.skipped.append(f"{tech}/{pass_} {stage} {ir.entry.name}: "
                               f"{type(e).__name__}: {e}")
    rep.changes.sort(key=lambda x: (x.file, x.line, x.col, x.stage))
    return rep


def _entry(rep: HalfReport, effect: Any, where: tuple[str, str, str], ir: StageIR,
           values: dict[str, Any], threshold: float, n: int, seed: int) -> None:
    tech, pass_name, stage = where
    f = ir.entry
    cm: CheckedModule = ir.cm
    run = ordinary_run(effect, ir, values, n, seed)
    recs = []
    for half in (True, False):
        it = run.interpreter("float32", half=half)
        it.record = {}
        run.run(it)
        recs.append(it.record)
    sm = cm.module.source_map

    for fd in P.attribute(recs[0], recs[1], threshold, cm):
        lane = int(np.argmax(np.where(fd.lanes, fd.bits, -1.0)))
        o = sm.origin(fd.expr.span.start)
        rep.changes.append(HalfChange(
            tech, pass_name, stage, f.name, o.file, o.line, o.col, expression_text(sm, fd.expr),
            float(2.0 ** (fd.bits[lane] - P.SIGNIFICAND)),
            P.kind_of(fd.float32[lane], fd.float64[lane]), int(fd.lanes.sum()),
            {k: [float(x) for x in v[lane]] for k, v in run.inputs.items()},
            [float(x) for x in fd.float32[lane]], [float(x) for x in fd.float64[lane]]))
