"""Pass lookup and compile arguments: technique/pass names -> the shaders a pass compiles.

Input:  the module AST, the checked module, the Effect model (for ``technique0``/``p0`` names
        and D3DX's index rules), a ``Diagnostics`` sink.
Output: ``find_pass`` -> (technique, pass) or None; ``pass_shaders`` -> stage -> (the
        ``compile`` expression or None for NULL, the state); ``_shader_value`` follows shader
        variables, shader arrays and ``CompileShader``; ``eval_args`` -> the bound ``compile``
        arguments (constants, globals by name, derived preshader values); ``_entry`` -> the
        defined entry function; ``_const_array`` -> a flat list as a constant array.
Invariants: a pass's shader is followed as the Effect model follows it (same folding of
        indices from constants and parameter defaults); geometry/hull/domain/compute stages
        and asm shaders are E0501, a non-constant argument E0505, a missing entry E0503.
"""

from __future__ import annotations

from typing import Any

from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, FuncSym
from fxc.sema.consteval import Const, const_of
from fxc.diagnostics import Diagnostics
from fxc.sema.types import ArrayType, Numeric, ObjectType, Type
from fxc.sema import preshader
from fxc.sema.preshader import DERIVED


def find_pass(module: ast.Module, technique: str, pass_name: str,
               effect: Any) -> tuple[ast.Technique, ast.Pass] | None:
    techs: list[ast.Technique] = []
    for item in module.items:
        if isinstance(item, ast.Technique):
            techs.append(item)
        elif isinstance(item, ast.FxGroup):
            techs.extend(item.techniques)
    cand = [t for i, t in enumerate(techs)
            if t.name == technique or (t.name is None and technique == f"technique{i}")]
    if not cand and effect is not None:
        names = [t.name for t in effect.techniques]
        if technique in names and names.index(technique) < len(techs):
            cand = [techs[names.index(technique)]]
    for t in cand:
        for i, p in enumerate(t.passes):
            if p.name == pass_name or (p.name is None and pass_name in (f"p{i}", f"P{i}", str(i))):
                return t, p
        if effect is not None:
            try:
                et = effect.technique(technique)
                names = [p.name for p in et.passes]
                if pass_name in names and names.index(pass_name) < len(t.passes):
                    return t, t.passes[names.index(pass_name)]
            except KeyError:
                pass
    return None


_STAGE_STATES = {"vertexshader": "vertex", "pixelshader": "fragment",
                 "setvertexshader": "vertex", "setpixelshader": "fragment"}


_OTHER_STAGES = {"geometryshader", "setgeometryshader", "hullshader", "sethullshader",
                 "domainshader", "setdomainshader", "computeshader", "setcomputeshader"}


def pass_shaders(cm: CheckedModule, p: ast.Pass,
                  diags: Diagnostics) -> dict[str, tuple[ast.CompileExpr | None, Any]]:
    out: dict[str, tuple[ast.CompileExpr | None, Any]] = {}
    for s in p.states:
        stage = _STAGE_STATES.get(s.name.lower())
        if stage is None:
            if s.name.lower() in _OTHER_STAGES and isinstance(s.value, ast.CompileExpr):
                diags.error("E0501", f"{s.name}: only vertex and pixel shaders are supported "
                            "(geometry, hull, domain and compute stages are not)", s.span)
            continue
        v = _shader_value(cm, s.value, set())
        if isinstance(v, ast.CompileExpr):
            out[stage] = (v, s)
        elif isinstance(v, ast.AsmBlock):
            diags.error("E0501", "asm shaders are not supported", v.span)
        else:
            out[stage] = (None, s)                # NULL
    return out



def _shader_value(cm: CheckedModule, v: Any, seen: set[str]) -> Any:
    """Follow a shader state's value to the ``compile`` expression it names, by the rules
    effect_build uses for the Effect model: a shader variable (``VertexShader vs = compile
    ...; VertexShader = (vs);``), an element of a shader array (``VertexShader = (vsArray[i]);``,
    i folded from constants and parameter defaults, as the Effect model records it),
    ``CompileShader(...)`` and ``ConstructGSWithSO(...)``. Anything else comes back as is."""
    from fxc.sema import consteval
    if isinstance(v, ast.Call) and v.name.lower() in ("compileshader", "constructgswithso",
                                                      "constructgswithso2") and v.args:
        return _shader_value(cm, v.args[0], seen)
    if isinstance(v, ast.Ident) and v.name not in seen:
        g = cm.globals.get(v.name)
        init = getattr(g.decl, "init", None) if g is not None else None
        if init is not None:
            return _shader_value(cm, init, seen | {v.name})
    if isinstance(v, ast.Index) and isinstance(v.object, ast.Ident):
        g = cm.globals.get(v.object.name)
        init = getattr(g.decl, "init", None) if g is not None else None
        if isinstance(init, ast.InitList):
            def lookup(name: str) -> Any:
                gv = cm.globals.get(name)
                if gv is not None and gv.value is not None:
                    vals = list(gv.value.values)
                    return vals[0] if len(vals) == 1 else vals
                gi = getattr(gv.decl, "init", None) if gv is not None else None
                return consteval.evaluate(gi, lookup) if gi is not None else None
            try:
                i = int(consteval.evaluate(v.index, lookup))
                return _shader_value(cm, init.items[i], seen)
            except Exception:   # effect_build reports a non-constant or out-of-range index
                return v
    return v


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


def eval_args(cm: CheckedModule, args: tuple[ast.Expr, ...], diags: Diagnostics) -> list[Any]:
    from fxc.sema import consteval

    def lookup(name: str) -> Any:
        g = cm.globals.get(name)
        if g is not None and g.value is not None:
            vals = list(g.value.values)
            return vals[0] if len(vals) == 1 else vals
        return None
    out: list[tuple[Any, Any]] = []
    for a in args:
        g = cm.globals.get(a.name) if isinstance(a, ast.Ident) else None
        if g is not None and (isinstance(g.type, ObjectType) or not g.const):
            out.append((a, None))           # a global passed by name: bound as that global
            continue
        if preshader.is_derived(cm, a):
            out.append((a, DERIVED))        # a preshader: computed from the current uniforms
            continue
        try:
            out.append((a, consteval.evaluate(a, lookup)))
        except Exception as e:  # NotConstant and anything odd in the argument text
            diags.error("E0505", f"compile argument is not a constant: {e}", a.span)
            out.append((a, 0.0))
    return out



def _entry(cm: CheckedModule, name: str, span: Any, diags: Diagnostics) -> FuncSym | None:
    fs = [f for f in cm.function(name) if f.decl.body is not None]
    if not fs:
        diags.error("E0503", f"shader entry point '{name}' is not defined", span)
        return None
    return fs[0]
