"""Interface naming: an entry's signature -> the stage's inputs, outputs and entry arguments.

Input:  a stage being built (``fxc.ir.builder._StageBuilder`` mixes ``InterfaceBuilder`` in):
        the entry's parameters and return semantics, the bound ``compile`` arguments and (for
        a pixel stage of a pass) the semantics the vertex stage writes.
Output: ``StageIR.inputs`` / ``outputs`` (``IOVar`` by semantic and kind: attributes,
        varyings, colour targets, built-ins; a back end's namer spells them) and
        ``StageIR.args`` (folded constants, globals passed by name, uniforms, derived
        arguments, in/out parameters); E0504 for a semantic the stage cannot have, E0505 for
        a bad compile argument. Each ``IOVar`` carries its conversion (``conv``: the type of
        its register, D3D's, to the entry's view for an input, back for an output), decided
        here only (``interface_var``), and whether its register saturates (``saturate``:
        vs_1_x/vs_2_x COLORn).
Invariants: varyings are identified by semantic alone (a back end numbers their locations);
        no target text is chosen here.
"""

from __future__ import annotations

from typing import Any

from fxc.front import ast
from fxc.sema import types as T
from fxc.sema import semantics as S
from fxc.sema.semantics import split_semantic
from fxc.sema.check import CheckedModule, VarSym
from fxc.sema.consteval import Const, const_of
from fxc.diagnostics import Diagnostics
from fxc.sema.types import ArrayType, Numeric, ObjectType, Type
from fxc.sema.preshader import DERIVED
from fxc.sema.symbols import Convert
from fxc.ir.stage import EntryArg, IOVar, StageIR, _sm
from fxc.ir.passes import _const_array


def _interpolation(mods: tuple[str, ...]) -> str:
    """HLSL interpolation modifiers -> one mode (``IOVar.interpolation``; D3D decides by the
    pixel input)."""
    low = {m.lower() for m in mods}
    if "nointerpolation" in low:
        return "flat"
    if "noperspective" in low:
        return "noperspective"
    if "centroid" in low:
        return "centroid"
    if "sample" in low:
        return "sample"
    return ""


def _literal(c: Const, t: Type) -> bool:
    """Whether constant ``c`` of type ``t`` is a literal value a shader can be given: numbers
    of a numeric type or of an array of them (a compile argument is written as one)."""
    if isinstance(t, ArrayType) and isinstance(t.elem, Numeric):
        n = t.elem.size
        return _numbers(c.values[:len(c.values) // n * n], t.elem)
    return isinstance(t, Numeric) and _numbers(c.values, t)


def _numbers(values: Any, t: Numeric) -> bool:
    for v in values:
        if t.base != "bool":
            # ints are written as integers, the rest as float32 (ValueError/TypeError: no number)
            int(v) if t.base in ("int", "uint") else float(v)
    return True


def _named(ir: StageIR, g: VarSym) -> bool:
    """Whether a compile argument's global is one the stage holds (a uniform or static it
    reads, or a sampler it samples); textures and whole object arrays are not."""
    return any(g is s for s in ir.uniforms + ir.statics) or \
        any(b.symbol is g and not b.element for b in ir.samplers)


# The type each interface variable has at the stage's interface (the D3D register it is;
# the entry's view converts from it on input and to it on output): a vertex attribute is a
# float vector of the view's size (D3D9 converts UBYTE4/SHORT vertex data to float), a
# varying a float4 register (int4 for an integer one, which is flat), a colour target float4,
# a pixel input no vertex output provides float4 (it reads 0, 0, 0, 1), a built-in its
# system value's type.
_FLOAT4 = T.vec("float", 4)
_BUILTIN_TYPES: dict[str, Numeric] = {
    "vertex_id": T.INT, "instance_id": T.INT, "frag_position": _FLOAT4,
    "vpos": T.vec("float", 2), "vface": T.FLOAT, "front_facing": T.BOOL, "sample_index": T.INT,
    "position": _FLOAT4, "point_size": T.FLOAT, "depth": T.FLOAT}


def register_type(v: IOVar) -> Numeric:
    """The interface type of ``v`` (see above)."""
    if v.kind == "builtin":
        return _BUILTIN_TYPES[v.builtin]
    if v.kind == "attribute":
        n = v.type.size if isinstance(v.type, Numeric) else 4
        return T.FLOAT if n == 1 else T.vec("float", n)
    if v.kind == "varying" and v.flat and not v.missing:
        return T.vec("int", 4)
    return _FLOAT4


def interface_var(direction: str, *args: Any, **kw: Any) -> IOVar:
    """``IOVar(*args, **kw)`` of an input (``direction`` 'in') or output ('out') with its
    conversion (``IOVar.conv``) decided: the one place interface conversions are."""
    v = IOVar(*args, **kw)
    r = register_type(v)
    v.conv = Convert(r, v.type, "input") if direction == "in" else \
        Convert(v.type, r, "output")
    return v


class InterfaceBuilder:
    """The interface step of ``_StageBuilder``."""
    cm: CheckedModule
    d: Diagnostics
    ir: StageIR
    bound: list[Any]
    vs_outputs: set[str] | None

    # --- interface ------------------------------------------------------------------------
    def interface(self) -> None:
        entry = self.ir.entry
        stage = self.ir.stage
        bound = list(self.bound)
        for i, p in enumerate(entry.params):
            if "uniform" in p.qualifiers:
                if bound:
                    expr, v = bound.pop(0)
                    if v is DERIVED and not isinstance(p.type, ObjectType):
                        # D3DX evaluated it on the CPU before each pass (a preshader); here
                        # main() computes it from the current uniforms: the same value.
                        self.ir.args.append(EntryArg("derived", p, expr=expr))
                        continue
                    if v is None or isinstance(p.type, ObjectType):
                        g = self.cm.globals.get(expr.name) if isinstance(expr, ast.Ident) else None
                        if g is None or not _named(self.ir, g) or \
                                T.conversion(g.type, p.type) is None:
                            self.d.error("E0505", f"compile argument for '{p.name}' must be a "
                                         f"constant or a global of type {p.type}",
                                         getattr(expr, "span", p.decl.span))
                            continue
                        self.ir.args.append(EntryArg("const", p, source=g,
                                                     conv=self.cm.implicit.get(id(expr))))
                        continue
                    self.ir.args.append(EntryArg("const", p, self.const_arg(v, p)))
                else:
                    # d3dcompiler calls it '$name'; a global of the same name keeps its own
                    # (the namer tells them apart).
                    self.ir.param_uniforms.append(p)
                    self.ir.args.append(EntryArg("uniform", p))
                continue
            if isinstance(p.type, ObjectType):
                self.d.error("E0504", f"entry parameter '{p.name}' of type '{p.type}' must be "
                             "'uniform'", p.decl.span)
                continue
            direction = "inout" if "inout" in p.qualifiers else ("out" if "out" in p.qualifiers
                                                                 else "in")
            self.ir.args.append(EntryArg(direction, p))
            sem_span = getattr(p.decl, "semantic_span", None)
            if direction in ("in", "inout"):
                self.io(p.type, p.semantic, (i,), "in", p.decl.span, p.qualifiers, sem_span)
            if direction in ("out", "inout"):
                self.io(p.type, p.semantic, (i,), "out", p.decl.span, p.qualifiers, sem_span)
        if bound:
            self.d.error("E0505", f"'{entry.name}' has fewer uniform parameters than the compile "
                         "arguments given", entry.decl.span)
        if not isinstance(entry.ret, T.VoidType):
            self.io(entry.ret, entry.decl.semantic, ("ret",), "out", entry.decl.span, (),
                    getattr(entry.decl, "semantic_span", None))
        if stage == "vertex" and not any(o.builtin == "position" for o in self.ir.outputs):
            self.d.error("E0504", f"vertex shader '{entry.name}' does not write POSITION",
                         entry.decl.name_span or entry.decl.span)

    def const_arg(self, v: Any, p: VarSym) -> Const | None:
        try:
            c = v if isinstance(v, Const) else const_of(v, p.type)
            if c is None:
                c = _const_array(v, p.type)
            if c is None or not _literal(c, p.type):    # (E0505 here, not when written)
                raise ValueError
            return c
        except (ValueError, TypeError):
            self.d.error("E0505", f"compile argument for '{p.name}' ({p.type}) is not a constant "
                         "of that type", p.decl.span)
            return None

    def io(self, t: Type, sem: str | None, path: tuple[Any, ...], direction: str,
           span: Any, interp: tuple[str, ...] = (), sem_span: Any = None) -> None:
        """The slots of one parameter or return value (declared at ``span``, its semantic
        written at ``sem_span``): an error about a slot's semantic is at the semantic."""
        for slot in S.flatten(t, sem, path, "", interp, sem_span):
            if slot.semantic is None:
                self.d.error("E0504", f"entry '{self.ir.entry.name}': a "
                             f"{'parameter' if path[0] != 'ret' else 'return value'} "
                             "has no semantic", span)
                continue
            self.interp = _interpolation(slot.interpolation)
            self.io_one(slot.type, slot.semantic, slot.path, direction, slot.span or span)

    interp: str = ""

    def io_one(self, t: Type, sem: str, path: tuple[Any, ...], direction: str, span: Any) -> None:
        stage = self.ir.stage
        base, idx = split_semantic(sem)
        flat = isinstance(t, Numeric) and t.is_int
        if stage == "vertex" and direction == "in":
            if base in ("SV_VERTEXID", "SV_INSTANCEID"):
                g = "vertex_id" if base == "SV_VERTEXID" else "instance_id"
                self.ir.inputs.append(interface_var("in", sem, "builtin", t, path, g,
                                                    span=span))
                return
            loc = len([x for x in self.ir.inputs if x.kind == "attribute"])
            self.ir.inputs.append(interface_var("in", sem, "attribute", t, path, location=loc,
                                                span=span))
            return
        if stage == "vertex":
            if base == "POSITION" and idx == 0:
                self.ir.outputs.append(interface_var("out", sem, "builtin", t, path, "position",
                                                     span=span))
                return
            if base == "PSIZE":
                self.ir.outputs.append(interface_var("out", sem, "builtin", t, path,
                                                     "point_size", span=span))
                return
            # vs_1_x / vs_2_x colour outputs are D3D9's oD0/oD1: clamped to [0, 1] as written
            # (vs_3_0's o# registers are not)
            clamp = base == "COLOR" and _sm(self.ir.profile) in (1, 2)
            self.ir.outputs.append(interface_var("out", sem, "varying", t, path, flat=flat,
                                                 interpolation=self.interp, saturate=clamp,
                                                 span=span))
            return
        if direction == "in":
            builtin = {"VPOS": "vpos", "VFACE": "vface", "SV_ISFRONTFACE": "front_facing",
                       "SV_SAMPLEINDEX": "sample_index"}.get(base)
            if base == "POSITION" and idx == 0:
                builtin = "frag_position"
            if builtin is not None:
                self.ir.inputs.append(interface_var("in", sem, "builtin", t, path, builtin,
                                                    span=span))
                return
            missing = self.vs_outputs is not None and sem not in self.vs_outputs
            self.ir.inputs.append(interface_var("in", sem, "varying", t, path, flat=flat,
                                        missing=missing, interpolation=self.interp, span=span))
            return
        if base == "COLOR" and idx > 3 and _sm(self.ir.profile) < 4:
            # D3D9's pixel shaders have four colour outputs, oC0-oC3 (fxc.exe refuses an
            # output it has no register for)
            self.d.error("E0504", f"invalid {self.ir.profile} output semantic '{sem}': a "
                         "shader model 2 or 3 pixel shader has COLOR0-COLOR3 (oC0-oC3)", span)
            return
        if base == "COLOR":
            self.ir.outputs.append(interface_var("out", sem, "target", t, path, location=idx,
                                                 span=span))
            return
        if base == "DEPTH":
            self.ir.outputs.append(interface_var("out", sem, "builtin", t, path, "depth",
                                                 span=span))
            return
        self.d.error("E0504", f"unsupported pixel shader output semantic '{sem}'", span)
