"""What lowering reads of a pass: its binding in the Effect model, and the compile-argument
helpers the stage interface shares.

Input:  a compilation-like record (``module``, ``checked``, ``effect``: the Effect model, or
        None for a front end alone), a technique and pass name, a ``Diagnostics`` sink.
Output: ``model`` -> the Effect (built here, its diagnostics dropped, for a front end alone:
        ``load`` reports them), whose ``PassBinding`` per pass (``fxc.effect.binding``: shader
        per stage, entry, bound arguments, resolved once when the Effect was built) lowering
        reads; ``report_binding`` -> the binding's problems that only compiling finds,
        reported, and the stages to compile; ``stage_entry`` / ``_entry`` -> a binding's entry /
        a named entry function (E0503 when undefined);
        ``_const_array`` -> a flat list as a constant array.
Invariants: nothing here follows shader states or binds arguments again: the binding's
        records are the one resolution. Geometry/hull/domain/compute stages and asm shaders
        are E0501, a non-constant argument E0505, a missing entry E0503.
"""

from __future__ import annotations

from typing import Any

from fxc.diagnostics import Diagnostics
from fxc.front import ast
from fxc.effect.binding import PassBinding, StageBinding
from fxc.effect.model import Effect
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym
from fxc.sema.consteval import Const, const_of
from fxc.sema.types import ArrayType, Numeric, Type


def model(comp: Any) -> Effect:
    """The compilation's Effect; for a front end alone (``comp.effect`` None) one built from
    its checked module, its diagnostics dropped (``load`` reports them)."""
    if comp.effect is not None:
        return comp.effect
    from fxc.effect.build import build_effect
    return build_effect(comp.module, Diagnostics(), checked=comp.checked)


def report_binding(pb: PassBinding, diags: Diagnostics) -> dict[str, StageBinding]:
    """The stages lowering compiles ('vertex', 'pixel'; NULL stages included, asm ones not),
    after reporting what the pass asks that lowering cannot do (E0501)."""
    out: dict[str, StageBinding] = {}
    for sa in pb.unsupported:
        diags.error("E0501", f"{sa.name}: only vertex and pixel shaders are supported "
                    "(geometry, hull, domain and compute stages are not)", sa.span)
    for stage, sb in pb.stages.items():
        if isinstance(sb.shader, ast.AsmBlock):
            # Replaces the load's W0580 at the same spot (diagnostics.SUPERSEDES).
            diags.error("E0501", "asm shaders are not compiled by fxc (write the stage in "
                        "HLSL)", sb.shader.span)
            continue
        out[stage] = sb
    return out


def _entry(cm: CheckedModule, name: str, span: Any, diags: Diagnostics) -> FuncSym | None:
    """``-E name`` (and a generated fixed-function stage's entry); E0503 when undefined."""
    f = cm.entry(name)
    if f is None:
        _undefined(name, span, diags)
    return f


def stage_entry(sb: StageBinding, diags: Diagnostics) -> FuncSym | None:
    """The binding's entry function; E0503 when the named function has no definition, else
    E0505 for each ``compile`` argument that does not fold."""
    ce = sb.compile
    if sb.entry is None:
        if ce is not None:
            _undefined(ce.entry, ce.span, diags)
        return None
    for span, msg in sb.arg_errors:
        diags.error("E0505", msg, span)
    return sb.entry


def _undefined(name: str, span: Any, diags: Diagnostics) -> None:
    diags.error("E0503", f"shader entry point '{name}' is not defined", span)


def _const_array(v: Any, t: Type) -> Const | None:
    """A flat list as a constant array of numbers: ``const half kW[3] = {...}`` bound to
    ``uniform half w[3]`` (D3DX accepted it); None for another shape."""
    if not (isinstance(t, ArrayType) and isinstance(t.elem, Numeric) and isinstance(v, list)
            and len(v) == T.flat_size(t)):
        return None
    k = t.elem.size
    parts = [const_of(v[i:i + k] if k > 1 else v[i], t.elem) for i in range(0, len(v), k)]
    if any(x is None for x in parts):
        return None
    return Const(t, tuple(x for c in parts if c is not None for x in c.values))
