"""The lowered stages the analyses run: the one place fxc/analysis asks fxc.ir for them.

Input:  a compilation (``fxc.api.Compilation``, ``effect._compilation``) and a pass (technique
        and pass name), an entry and a profile (``fxc.exe -E entry -T profile``), or a D3DX
        texture fill function.
Output: ``lowered_pass`` -> the ``LoweredPass``; ``pass_stages`` / ``hlsl_stages`` ->
        ``[(stage, StageIR)]`` ('vertex', 'pixel'; vertex first),
        ``entry_stage`` / ``fill_stage`` -> one ``StageIR``; ``input_name`` -> the readable
        name of an interface variable (``IN.normal``, ``m[2]``, ``return``), for reports.
Invariants: the stages are ``fxc.ir.lower``'s, the very records the GLSL writer reads (one
        lowering decides the entry, its arguments, the interface and its conversions, the
        reached functions and their copies, the globals and samplers), so the interpreter
        cannot disagree with a writer about what a pass means; lowering's errors are
        ``FxcError``s with located diagnostics. A stage lowering generates for a
        fixed-function pass (a module of its own) is not given: the analyses report the
        effect's HLSL.
"""
from __future__ import annotations

from typing import Any

from fxc.diagnostics import Diagnostics
from fxc.ir import lower as L
from fxc.ir.stage import IOVar, StageIR

_STAGE_NAMES = {"vertex": "vertex", "fragment": "pixel"}


def _diags(comp: Any) -> Diagnostics:
    d = getattr(comp, "diagnostics", None)
    return Diagnostics(source_map=getattr(d, "source_map", None))


def lowered_pass(comp: Any, technique: str, pass_name: str) -> L.LoweredPass:
    """One pass as lowering gives it (``lower_pass_stages``); raises ``FxcError`` where the
    pass does not lower."""
    return L.lower_pass_stages(comp, technique, pass_name, _diags(comp))


def hlsl_stages(lp: L.LoweredPass) -> list[tuple[str, StageIR]]:
    """The stages of ``lp`` written in the effect's HLSL, by stage name ('vertex', 'pixel')."""
    return [(_STAGE_NAMES[ir.stage], ir) for ir in lp.stages if id(ir) not in lp.source_maps]


def pass_stages(comp: Any, technique: str, pass_name: str) -> list[tuple[str, StageIR]]:
    """The HLSL stages of one pass (``hlsl_stages`` of ``lowered_pass``)."""
    return hlsl_stages(lowered_pass(comp, technique, pass_name))


def entry_stage(comp: Any, entry: str, profile: str) -> StageIR:
    """One function lowered like ``fxc.exe -E entry -T profile`` (``lower_entry_stage``)."""
    return L.lower_entry_stage(comp, entry, profile, _diags(comp))


def fill_stage(comp: Any, entry: str) -> StageIR:
    """A texture fill function's stage (``lower_fill_stage``: profile tx_1_0)."""
    return L.lower_fill_stage(comp, entry, _diags(comp))


def input_name(ir: StageIR, v: IOVar) -> str:
    """``v``'s name as the source spells its place: the parameter (or ``return``), then
    ``.field`` per struct member and ``[k]`` per row or element."""
    head = v.path[0]
    name = "return" if head == "ret" else ir.entry.params[head].name
    for k in v.path[1:]:
        name += f"[{k}]" if isinstance(k, int) else f".{k}"
    return name
