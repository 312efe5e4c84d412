"""The GLSL namer: every GLSL identifier the writer uses for what the stage IR holds by its
source identity (fxc/ir/stage.py has no target names).

Input:  a ``StageIR`` (``name_stage``: its functions, function copies, globals, static
        locals, written parameters, unbound uniform parameters and samplers, held as the
        checker's symbols and HLSL names), or one of its records, read by attribute: an
        interface variable (``semantic``, ``kind``, ``builtin``, ``type``, ``flat``), a
        sampler binding (``sampler``, ``texture``, ``pair``, ``kind``, ``shadow``), and the
        GLSL version.
Output: ``name_stage`` -> ``StageNames`` (the identifier of each function, copy, global and
        written copy; a sampler's is the expression that samples it), ``struct_name``,
        ``field_name``, ``local_name``; ``io_name`` (the variable's GLSL l/rvalue), ``io_decl_type`` (the GLSL type to
        declare, None for built-ins), ``register`` (the type at the interface, ``IOVar.conv``),
        ``sampler_name`` (the sampler uniform; an element ``s[i]`` of a sampler array is
        ``s_i``), ``sampler_use`` (the expression that samples
        it: the uniform, or Vulkan GLSL's ``sampler2D(t, s)`` built at the point of use),
        ``sampler_type``, ``probe_texture`` (the accuracy probe's texture of a varying);
        ``io_location`` (the GLSL location of an interface variable), ``number_units`` (the
        texture unit of every sampler binding of a program, kept in ``StageNames.units``:
        the IR holds no unit).
Invariants: the naming conventions of fxc/program.py, which the runtime and the reflection
        (``Program.attributes``/``outputs``/``samplers``/``uniforms``, written by
        fxc/back/glsl/program.py from these names) rely on: attributes ``a_<SEM>``,
        varyings ``v_<SEM>`` (always ``vec4``, ``ivec4`` flat for ints), colour outputs
        ``o_<SEM>`` (``vec4``), sampler uniforms named after the effect sampler, an SM4
        (texture, sampler state) pair ``<texture>_<sampler>``, separate halves ``<name>_t`` /
        ``<name>_s`` (``fxc.program.separate_halves``); overloads ``f_o0``, ``f_o1`` (HLSL types GLSL
        spells alike would make them redefinitions), function copies ``f_s1``, static locals
        ``<function>_<name>_s``, written parameters ``fxc_w_<name>``; every name is
        ``safe_name``'d and a name is a pure function of the IR (the same IR, the same text);
        a varying's location depends only on its semantic (``_VARYING_LOC``), so both stages
        of a pass agree without seeing each other; the namer never changes the IR.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Sequence

from fxc.back.glsl.names import safe_name
from fxc.program import ProbeInfo, separate_halves
from fxc.sema import types as T
from fxc.sema.intrinsic_glsl import D3D_FRAG_Y
from fxc.sema.semantics import split_semantic
from fxc.sema.types import Numeric

if TYPE_CHECKING:
    from fxc.ir.stage import StageIR

# The built-ins whose GLSL reads the target's row order (the stage declares fxc_PixelAdjust).
ROW_ORDER_BUILTINS = frozenset({"frag_position", "vpos"})
# Built-in interface values: IR name -> GLSL (D3D's SV_Position.w is the clip w, GL's
# gl_FragCoord.w is 1/w; VPOS is the pixel's corner, gl_FragCoord its centre).
_BUILTINS = {"vertex_id": "gl_VertexID", "instance_id": "gl_InstanceID",
             "position": "gl_Position", "point_size": "gl_PointSize", "depth": "gl_FragDepth",
             "frag_position": "vec4(gl_FragCoord.x, " + D3D_FRAG_Y + ", gl_FragCoord.z, "
                              "1.0 / gl_FragCoord.w)",
             "vpos": "(vec2(gl_FragCoord.x, " + D3D_FRAG_Y + ") - 0.5)",
             "vface": "(gl_FrontFacing ? 1.0 : -1.0)",
             "front_facing": "gl_FrontFacing", "sample_index": "0"}
_VULKAN = {"vertex_id": "gl_VertexIndex", "instance_id": "gl_InstanceIndex"}
_PREFIX = {"attribute": "a_", "varying": "v_", "target": "o_"}
_SAMPLER = {"1D": "sampler1D", "2D": "sampler2D", "3D": "sampler3D", "CUBE": "samplerCube"}
# Varying locations by semantic (GLSL 450 links varyings by location): TEXCOORD0-15 first,
# then COLOR0-3, ...; any other semantic hashes into 32-47.
_VARYING_LOC = {"TEXCOORD": 0, "COLOR": 16, "NORMAL": 20, "TANGENT": 22, "BINORMAL": 24,
                "POSITION": 26, "FOG": 28, "PSIZE": 29, "BLENDWEIGHT": 30, "BLENDINDICES": 31}


def io_name(v: Any, version: int) -> str:
    """The GLSL name (or expression, for read-only built-ins) of an interface variable."""
    if v.kind == "builtin":
        if version >= 450 and v.builtin in _VULKAN:    # Vulkan GLSL spells them *Index
            return _VULKAN[v.builtin]
        return _BUILTINS[v.builtin]
    return _PREFIX[v.kind] + v.semantic


def io_location(v: Any) -> int:
    """The GLSL location of an interface variable: an attribute's index in the vertex input
    signature and a colour target's render-target index are the IR's (D3D's); a varying's is
    chosen from its semantic alone."""
    return varying_location(v.semantic) if v.kind == "varying" else int(v.location)


def varying_location(semantic: str) -> int:
    """The GLSL location of the varying of ``semantic`` (canonical: 'TEXCOORD1')."""
    base, idx = split_semantic(semantic)
    if base in _VARYING_LOC:
        return _VARYING_LOC[base] + idx
    return 32 + (sum(map(ord, base)) % 16) + idx


def io_decl_type(v: Any) -> str | None:
    """The GLSL type an interface variable is declared with (its register's, the IR's
    ``IOVar.conv``); None for built-ins."""
    if v.kind == "builtin":
        return None
    return T.glsl_name(register(v))


def register(v: Any) -> Numeric:
    """The type at the interface of ``v``: the source of an input's conversion, the
    destination of an output's (``IOVar.conv``, decided by fxc.ir.interface)."""
    c = v.conv
    assert c is not None, v
    return c.src if c.kind == "input" else c.dst


def sampler_name(b: Any) -> str:
    """The sampler uniform of a binding: the effect sampler's name, or ``texture_sampler``
    for an SM4 (texture, sampler state) pair."""
    # An element of a sampler or texture array, ``s[1]``, is one of its own: ``s_1``.
    smp = _flat(b.sampler)
    if b.pair:
        return safe_name(f"{_flat(b.texture)}_{smp}" if smp else _flat(b.texture))
    return safe_name(smp)


def _flat(name: str) -> str:
    return name.replace("][", "_").replace("[", "_").replace("]", "")


def probe_texture(v: Any) -> str:
    """The texture the accuracy probe feeds a varying from (``GlslOptions.probe_inputs``)."""
    return "fxc_probe_" + v.semantic


def probe_inputs(inputs: Any) -> list[ProbeInfo]:
    """Each varying a probed fragment stage declares, with its probe texture, in declaration
    order (``StageSource.probes``)."""
    return [ProbeInfo(v.semantic, probe_texture(v), v.flat, io_name(v, 330)) for v in inputs
            if v.kind == "varying" and not v.missing]


def sampler_type(kind: str, shadow: bool = False) -> str:
    return _SAMPLER[kind] + ("Shadow" if shadow else "")


def sampler_use(b: Any, separate: bool) -> str:
    """What the code samples through: the uniform, or (separate samplers) the combined
    sampler built from its texture and sampler halves at the point of use."""
    name = sampler_name(b)
    if not separate:
        return name
    tex, smp = separate_halves(name)
    return f"{sampler_type(b.kind, b.shadow)}({tex}, {smp})"


def struct_name(name: str) -> str:
    return safe_name(name)


def field_name(name: str) -> str:
    """A struct member (GL introspection lists uniform struct members as ``u.<field>``)."""
    return safe_name(name)


def local_name(name: str) -> str:
    """A local variable or parameter."""
    return safe_name(name)


@dataclass(slots=True)
class StageNames:
    """The GLSL identifiers of one stage's functions, copies and globals."""
    symbols: dict[int, str] = field(default_factory=dict)   # id(FuncSym | VarSym) -> name
    specs: dict[int, str] = field(default_factory=dict)     # id(Spec) -> its function's copy
    written: dict[int, str] = field(default_factory=dict)   # id(uniform) -> per-invocation copy
    elements: dict[str, str] = field(default_factory=dict)  # 's[1]' -> its sampler's use
    # id(SamplerBinding) -> its texture unit, numbered over the program (``number_units``).
    units: dict[int, int] = field(default_factory=dict)

    def var(self, sym: Any) -> str | None:
        """What code reads for ``sym`` (a written parameter: its copy); None for a local."""
        return self.written.get(id(sym)) or self.symbols.get(id(sym))

    def uniform(self, sym: Any) -> str:
        """The declared uniform of a global or an unbound uniform entry parameter."""
        return self.symbols[id(sym)]


def number_units(stages: Sequence[tuple["StageIR", StageNames]]) -> list[tuple[str, Any, int]]:
    """Give every sampler binding of a program's stages (vertex first) its texture unit, in
    order of first use; two bindings with one ``sampler_name`` (both stages sample it) share
    a unit. The units go into each stage's ``StageNames.units``; the result lists each
    sampler once: (name, its first binding, unit)."""
    first: dict[str, tuple[str, Any, int]] = {}
    for ir, names in stages:
        for b in ir.samplers:
            name = sampler_name(b)
            if name not in first:
                first[name] = (name, b, len(first))
            names.units[id(b)] = first[name][2]
    return list(first.values())


def name_stage(ir: "StageIR", separate: bool) -> StageNames:
    """The names of everything ``ir`` declares; ``separate``: samplers are built from
    texture and sampler halves at each use (``sampler_use``). A name that another one of the
    stage already has gets a suffix (``_`` for a written copy, ``_p`` for an entry parameter:
    d3dcompiler calls those ``$name``, and a global of the same name keeps its own)."""
    out = StageNames()
    names = out.symbols
    count: dict[str, int] = {}
    for f in ir.functions:
        count[f.name] = count.get(f.name, 0) + 1
    seen: dict[str, int] = {}
    for f in ir.functions:
        name = safe_name(f.name)
        if count[f.name] > 1:
            k = seen.get(f.name, 0)
            seen[f.name] = k + 1
            name = f"{name}_o{k}"
        names[id(f)] = name
    per: dict[int, int] = {}
    for sp in ir.specs:
        k = per.get(id(sp.func), 0)
        per[id(sp.func)] = k + 1
        base = names[id(sp.func)]
        out.specs[id(sp)] = base if k == 0 else f"{base}_s{k}"
    for s in ir.statics:
        owner = ir.static_owner.get(id(s))
        names[id(s)] = safe_name(f"{owner.name}_{s.name}_s" if owner is not None else s.name)
    for g in ir.uniforms:
        names[id(g)] = safe_name(g.name)
    taken = set(names.values())
    for g in ir.written:
        name = safe_name(f"fxc_w_{g.name}")
        while name in taken:
            name += "_"
        taken.add(name)
        out.written[id(g)] = name
    for b in ir.samplers:
        if b.symbol is None:
            continue
        names[id(b.symbol)] = sampler_use(b, separate)
        if b.element:
            out.elements[b.sampler] = names[id(b.symbol)]
    for p in ir.param_uniforms:
        name = safe_name(p.name)
        taken = set(names.values())
        while name in taken:
            name += "_p"
        names[id(p)] = name
    return out
