"""The GLSL writer: one lowered stage (``fxc.ir.lower.StageIR``) -> GLSL source text.

Input:  a ``StageIR`` (what the entry point reaches: functions, globals, interface
        variables, samplers and entry arguments by their source identity), its names (the
        namer's ``StageNames``, fxc/back/glsl/namer.py: the writer chooses no identifier of
        its own beyond its fixed ``fxc_`` helpers and temporaries), the program's uniform
        block members (GLSL 450) and the checker's side tables (types, and every
        implicit conversion: ``cm.implicit``/``cm.op_types``); ``GlslOptions`` pick the dialect.
Output: ``(code, line_map)``: the GLSL text and, for each emitted line that comes from a
        statement, the (file, line) of the .fx source (``StageSource.line_map``).

Invariants:
- Dialects: ``GlslOptions(version=330)`` desktop GLSL 330 core (loose uniforms, linking by
  name, explicit attribute/output locations); ``version=450`` adds ``layout(location)`` to every
  varying, puts uniforms in one std140 block ``fxc_Globals`` (binding 0) and, with
  ``separate_samplers=True``, declares ``texture2D``/``sampler`` pairs combined at each use
  (what naga and Vulkan want); ``es=True, version=300`` is GLSL ES 3.00 with precision
  qualifiers (highp) and no uniform initialisers.
- Every implicit HLSL conversion is explicit in the output (``float3 x = 0`` -> ``vec3(0)``,
  truncation -> swizzle/constructor, int <-> float, bool contexts).
- Matrices follow fxc/program.py (HLSL floatRxC = GLSL matRxC, column i = row i): constructors
  and ``M[i]`` carry over; HLSL ``*`` on two matrices is ``matrixCompMult``.
- Helpers (fmod, logic on bool vectors, lit, ...) are emitted only when used, once each.
- Arrays of arrays (GLSL 4.30) are stored flat, row by row (``m[i][j]`` -> ``m[i*N + j]``);
  matrix write masks (``m._m00_m11 = v``) are written element by element; an out/inout
  argument whose type differs from the parameter's goes through a wrapper that converts on
  copy-in/copy-out (``f_ow0``), as HLSL does.
- HLSL before 2021 evaluates every operand of ``&&``, ``||`` and ``?:``: when an operand has side
  effects (assignment, ++/--, a user call, an out argument) the operator is written as a helper
  call (``fxc_and``, ``fxc_or``, ``fxc_sel``), whose arguments GLSL evaluates left to right;
  otherwise the GLSL operator is used (same result).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any, Sequence

from fxc.back.glsl import flatten as F
from fxc.back.glsl import matrix as M
from fxc.back.glsl import namer as N
from fxc.back.glsl import padded as P
# The dialect options, names and literals live in fxc.back.glsl.names; they are re-exported here, the
# writer's public entry (fxc.ir.lower and the tests import them from fxc.back.glsl.writer).
from fxc.back.glsl.names import (const_code, EmitError, ESSL300, float_lit, GLSL330, GLSL450,
                                 GLSL_RESERVED, GlslOptions, options_for, paren, safe_name,
                                 scalar_lit, split_sampler)
from fxc.back.glsl.stmt import StmtWriter
from fxc.back.glsl.types import declaration, type_name  # noqa: F401  (re-exported)
from fxc.sema import types as T
from fxc.sema.check import CheckedModule, VarSym
from fxc.sema.types import ArrayType, Numeric, ObjectType, StructType, Type

if TYPE_CHECKING:
    from fxc.ir.stage import StageIR


# --------------------------------------------------------------------------------------------
# The writer


class StageWriter(StmtWriter):
    """Writes one stage. ``ir`` supplies what to write, ``names`` (the namer's) how each
    function, global and sampler is spelled; this class knows GLSL."""


# --------------------------------------------------------------------------------------------
# Whole stages

D3D_POSITION = """vec4 fxc_d3d_position(vec4 p)
{
    // D3D clip space -> GL (fxc/program.py): D3D9 half-pixel offset, y flip (none where
    // fxc_PixelAdjust.z = 1: a bottom-up target without glClipControl), z [0,w] -> [-w,w].
    p.xy += fxc_PixelAdjust.xy * p.w;
    p.y *= 2.0 * fxc_PixelAdjust.z - 1.0;
    p.z = 2.0 * p.z - p.w;
    return p;
}"""

# The helpers key a pixel stage registers when its code reads fxc_PixelAdjust (VPOS,
# SV_Position, ddy: the target's row order, fxc/program.py); the uniform is then declared.
PIXEL_ADJUST_USED = "#fxc_PixelAdjust"


def _pad4(code: str, t: Type, flat: bool = False) -> str:
    """An HLSL numeric value as a vec4 varying/output (``flat``: ivec4): missing components
    (0, 0, 0, 1), as a D3D register the shader writes part of."""
    v4 = "ivec4" if flat else "vec4"
    zero, one = ("0", "1") if flat else ("0.0", "1.0")
    if not isinstance(t, Numeric):
        raise EmitError(f"'{t}' cannot be a shader output")
    n = t.size
    base_ok = (t.is_int if flat else t.is_float)
    if T.glsl_is_mat(t):
        raise EmitError("matrix outputs are written row by row")
    if n == 4:
        return code if base_ok else f"{v4}({code})"
    tail = {1: f"{zero}, {zero}, {one}", 2: f"{zero}, {one}", 3: one}[n]
    return f"{v4}({code}, {tail})"


def _widen(w: StageWriter, code: str, src: Type, dst: Type) -> str:
    """An input's register value as the entry's view: the record's conversion, a register
    narrower than the view (a built-in) padded first with (0, 0, 0, 1) as D3D reads it."""
    if isinstance(src, Numeric) and isinstance(dst, Numeric) and dst.is_vector \
            and src.size < dst.size and not src.is_matrix:
        pad = ["0.0"] * (dst.size - src.size)
        if dst.size == 4:
            pad[-1] = "1.0"
        full = f"{T.glsl_name(T.vec('float', dst.size))}({code}, {', '.join(pad)})"
        return w.convert(full, T.vec("float", dst.size), dst)
    return w.convert(code, src, dst)


def _access(ir: "StageIR", path: tuple[Any, ...], i_names: dict[Any, str]) -> str:
    code = i_names[path[0]]
    for p in path[1:]:
        code += f"[{p}]" if isinstance(p, int) else f".{N.field_name(p)}"
    return code


def _static_literal(s: VarSym) -> str | None:
    """The constant initialiser of a static global, or None (then main() initialises it)."""
    if s.value is None or getattr(s.decl, "init", None) is None:
        return None
    try:
        return const_code(s.value, s.type)
    except EmitError:
        return None


def _write_main(w: StageWriter, ir: "StageIR") -> None:
    w.local_names = {}
    w.line("void main()")
    w.line("{")
    w.indent += 1
    if w.o.probe_inputs and ir.stage == "fragment":
        for pr in N.probe_inputs(ir.inputs):
            w.line(f"{pr.name} = {'ivec4' if pr.integer else 'vec4'}(texelFetch({pr.texture}, "
                   "ivec2(gl_FragCoord.xy), 0));")
    for s in ir.uniforms:
        if id(s) in w.names.written:     # the per-invocation copy of a parameter the shader writes
            w.line(f"{w.names.written[id(s)]} = {_uniform_value(w, s)};")
    for s in ir.statics:
        init = getattr(s.decl, "init", None)
        if init is not None and _static_literal(s) is None:
            w.line(f"{w.names.symbols[id(s)]} = {w.value(init)};", s.decl.span)
    names: dict[Any, str] = {}
    call: list[str] = []
    for i, arg in enumerate(ir.args):
        if arg.kind == "derived" and arg.expr is not None:
            # a preshader: the compile argument computed from this draw's uniforms
            call.append(w.value(arg.expr))
            continue
        if arg.kind in ("const", "uniform"):
            obj = isinstance(arg.param.type, ObjectType)
            code = _arg_code(w, ir, arg)
            call.append(split_sampler(code) if obj and w.o.separate_samplers else code)
            continue
        local = f"fxc_p{i}"
        names[i] = local
        w.line(f"{w.decl(arg.param.type, local)};")
        call.append(local)
    for v in ir.inputs:
        if v.path[0] not in names:
            continue
        # the interface's register converted to the entry's view (the IR's record)
        src_code = "vec4(0.0, 0.0, 0.0, 1.0)" if v.missing else N.io_name(v, w.o.version)
        c = v.conv
        assert c is not None, v
        if not v.missing and v.kind == "builtin" and v.builtin in N.ROW_ORDER_BUILTINS:
            w.helper(PIXEL_ADJUST_USED, "")     # VPOS / SV_Position read the row order
        w.line(f"{_access(ir, v.path, names)} = {_widen(w, src_code, c.src, c.dst)};")
    entry = w.names.symbols[id(ir.entry)]
    if isinstance(ir.entry.ret, T.VoidType):
        w.line(f"{entry}({', '.join(call)});")
    else:
        names["ret"] = "fxc_ret"
        w.line(f"{w.decl(ir.entry.ret, 'fxc_ret')} = {entry}({', '.join(call)});")
    for v in ir.outputs:
        val = _access(ir, v.path, names)
        name = N.io_name(v, w.o.version)
        c = v.conv                  # the entry's view to the interface's register
        assert c is not None, v
        if v.builtin == "position":
            w.line(f"gl_Position = fxc_d3d_position({_pad4(val, c.src)});")
        elif v.builtin in ("depth", "point_size"):
            w.line(f"{name} = {w.convert(val, c.src, c.dst)};")
        else:
            out = _pad4(val, c.src, isinstance(c.dst, Numeric) and c.dst.is_int)
            if v.saturate:
                # the IR's record: vs_1_x/vs_2_x colour outputs (oD0/oD1) clamp to [0, 1]
                out = f"clamp({out}, 0.0, 1.0)"
            w.line(f"{name} = {out};")
    w.indent -= 1
    w.line("}")


def _interp(v: Any, options: GlslOptions = GLSL330) -> str:
    q = "flat" if v.flat else v.interpolation
    if q == "sample" and options.version < 400:
        q = "centroid"          # per-sample interpolation needs GLSL 4.00: closest is centroid
    if q == "noperspective" and options.es:
        q = ""                  # GLSL ES 3.00 has no noperspective
    return f"{q} " if q else ""


def _arg_code(w: StageWriter, ir: "StageIR", arg: Any) -> str:
    """A bound entry argument: the uniform, the global a compile argument names (converted
    to the parameter's type), or the folded constant."""
    if arg.kind == "uniform":
        return _uniform_value(w, arg.param)
    if arg.source is not None:
        code = _uniform_value(w, arg.source) if id(arg.source) in w.padded else \
            w.names.symbols[id(arg.source)]
        if isinstance(arg.param.type, ObjectType) or arg.conv is None:
            return code
        return w.convert(code, arg.conv.src, arg.conv.dst)    # the checker's 'compile' record
    return const_code(arg.value, arg.param.type) if arg.value is not None else "0"


def _uniform_value(w: StageWriter, s: VarSym) -> str:
    """The value of uniform ``s`` as a whole (read from its padded storage where the block
    declares it so, fxc/back/glsl/padded.py)."""
    name = w.names.uniform(s)
    return P.value(w, name, s.type) if id(s) in w.padded else name


def _with_block_structs(structs: list[StructType], types: list[Type],
                        cm: CheckedModule) -> list[StructType]:
    """``structs`` plus those the shared uniform block needs, in declaration order."""
    want = {st.name for st in structs}
    for t in types:
        T.add_struct_closure(t, want)
    return [st for n, st in cm.structs.items() if n in want]


def struct_lines(structs: Sequence[StructType]) -> list[str]:
    """The GLSL definitions of ``structs`` (fields GLSL can hold, fxc/back/glsl/flatten.py)."""
    out: list[str] = []
    for st in structs:
        out.append(f"struct {N.struct_name(st.name)}")
        out.append("{")
        kept = F.glsl_fields(st)
        out += [f"    {declaration(fld.type, N.field_name(fld.name))};" for fld in kept]
        if not kept:
            out.append("    int fxc_none;")        # objects only: GLSL has no empty struct
        out.append("};")
    return out


class SharedBlock:
    """The program's uniform block as a generated stage (the default vertex shader) declares
    it, GLSL 450: every stage of a program declares the same members, so the generated one
    needs the structs they name as well (a struct uniform of a lone pixel shader)."""

    __slots__ = ("structs", "members")

    def __init__(self, block: list[tuple[VarSym, str]], cm: CheckedModule,
                 options: GlslOptions = GLSL450) -> None:
        types = [s.type for s, _ in block]
        self.structs = struct_lines(_with_block_structs([], types, cm))
        if options.padded_block:
            self.structs += P.struct_lines(types)
        self.members = P.block_members([(s.type, n) for s, n in block]) \
            if options.padded_block else [declaration(s.type, n) for s, n in block]


def write_stage(ir: "StageIR", names: N.StageNames, cm: CheckedModule, options: GlslOptions,
                source_map: Any = None, block: list[tuple[VarSym, str]] | None = None
                ) -> tuple[str, dict[int, tuple[str, int]]]:
    """GLSL source for one lowered stage, and its line map (1-based output line -> source).
    ``block``: the (uniform, name) members of the program's uniform block, the same for every
    stage (GLSL 450); None: the stage's own uniforms."""
    w = StageWriter(ir, names, cm, options, source_map)
    uniforms = [(s, w.names.uniform(s)) for s in ir.uniforms + ir.param_uniforms]
    # One block for the program (GLSL 450): both stages must declare identical members.
    both = block if block is not None else uniforms
    if options.padded_block:
        w.padded = {id(s) for s, _ in both if P.needs(s.type)}
    for sp in ir.specs:
        w.function(sp)
    w.spec = None
    w.binding = {}
    _write_main(w, ir)
    head: list[str] = [options.header]
    for key in w.helpers:
        if key.startswith("#extension ") and not options.es and options.version < 430:
            head.append(f"{key} : enable")
    head.append(f"// fxc: {ir.entry.name} ({ir.profile}), {ir.stage} stage")
    structs = list(ir.structs)
    if options.uniform_block and block:
        structs = _with_block_structs(structs, [s.type for s, _ in block], cm)
    head += struct_lines(structs)
    if options.padded_block:
        head += P.struct_lines([s.type for s, _ in both])
    pa = ["vec4 fxc_PixelAdjust"] if ir.stage == "vertex" or options.uniform_block \
        or PIXEL_ADJUST_USED in w.helpers else []
    members: list[str] = []
    block_at = 0
    if options.uniform_block:
        members = P.block_members([(s.type, n) for s, n in both]) if options.padded_block \
            else [w.decl(s.type, n) for s, n in both]
        members += pa
        if members:
            head.append("layout(std140, binding = 0) uniform fxc_Globals")
            head.append("{")
            block_at = len(head)
            head += [f"    {m};" for m in members]
            head.append("};")
    else:
        for s, n in uniforms:
            init = ""
            if s.value is not None and not options.es and isinstance(s.type, (Numeric, ArrayType)):
                try:
                    init = f" = {const_code(s.value, s.type)}"
                except EmitError:
                    init = ""
            head.append(f"uniform {w.decl(s.type, n)}{init};")
        head += [f"uniform {m};" for m in pa]
    for b in ir.samplers:
        stype = N.sampler_type(b.kind, b.shadow)
        bn = N.sampler_name(b)
        if options.separate_samplers:
            tt = {"1D": "texture1D", "2D": "texture2D", "3D": "texture3D",
                  "CUBE": "textureCube"}[b.kind]
            tn, sn = N.separate_halves(bn)
            unit = names.units[id(b)]
            head.append(f"layout(binding = {1 + 2 * unit}) uniform {tt} {tn};")
            head.append(f"layout(binding = {2 + 2 * unit}) uniform "
                        f"{'samplerShadow' if b.shadow else 'sampler'} {sn};")
        elif options.version >= 420:
            head.append(f"layout(binding = {names.units[id(b)]}) uniform {stype} {bn};")
        else:
            head.append(f"uniform {stype} {bn};")
    loc450 = options.version >= 450
    for v in ir.inputs:
        if v.kind == "builtin" or v.missing:
            continue
        decl, name = N.io_decl_type(v), N.io_name(v, options.version)
        if ir.stage == "vertex":
            head.append(f"layout(location = {N.io_location(v)}) in {decl} {name};")
        elif options.probe_inputs:     # the accuracy probe: set from its texture in main()
            head.append(f"uniform {'isampler2D' if v.flat else 'sampler2D'} "
                        f"{N.probe_texture(v)};")
            head.append(f"{decl} {name};")
        else:
            lay = f"layout(location = {N.io_location(v)}) " if loc450 else ""
            head.append(f"{lay}{_interp(v, options)}in {decl} {name};")
    for v in ir.outputs:
        if v.kind == "builtin":
            continue
        decl, name = N.io_decl_type(v), N.io_name(v, options.version)
        if ir.stage == "vertex":
            lay = f"layout(location = {N.io_location(v)}) " if loc450 else ""
            head.append(f"{lay}{_interp(v, options)}out {decl} {name};")
        else:
            head.append(f"layout(location = {N.io_location(v)}) out {decl} {name};")
    for s in ir.uniforms:
        if id(s) in w.names.written:
            head.append(f"{w.decl(s.type, w.names.written[id(s)])};")
    for s in ir.statics:
        n = w.names.symbols[id(s)]
        lit = _static_literal(s)
        if lit is not None:
            head.append(f"{'const ' if s.const else ''}{w.decl(s.type, n)} = {lit};")
        elif getattr(s.decl, "init", None) is None and T.all_numeric(s.type):
            # HLSL statics without an initialiser start at zero (GLSL leaves them undefined).
            head.append(f"{w.decl(s.type, n)} = {F.zero(w, s.type)};")
        else:
            head.append(f"{w.decl(s.type, n)};")
    if ir.stage == "vertex":
        w.helper("fxc_d3d_position", D3D_POSITION)
    if any(k.startswith("fxc_ow:") for k in w.helpers):
        head += w.prototypes          # out-argument wrappers call user functions
    for key, code in w.helpers.items():
        if code and not key.startswith("#"):
            head.append(code)
    head.append("")
    offset = sum(h.count("\n") + 1 for h in head)
    lines = head + w.body
    line_map = {offset + i + 1: loc for i, loc in w.body_map.items()}
    if options.padded_block and members:
        # each member at its uniform's .fx line: the wgsl target's layout error names a member
        # (fxc/back/targets.py), found wrong only after glslang
        first = sum(h.count("\n") + 1 for h in head[:block_at]) + 1
        line_map.update(_member_lines(w, both, members, first))
    return "\n".join(lines) + "\n", line_map


def _member_lines(w: StageWriter, block: list[tuple[VarSym, str]], members: list[str],
                  first: int) -> dict[int, tuple[str, int]]:
    """{output line: (file, line)} of the block member declarations ``members`` (from output
    line ``first``) that are uniforms declared in the source (gap and pad floats are not)."""
    where = {}
    for s, n in block:
        span = getattr(s.decl, "span", None)
        if span is not None and w.sm is not None:
            o = w.sm.origin(span.start)
            where[n] = (o.file, o.line)
    names = [m.rsplit(" ", 1)[1].split("[", 1)[0] for m in members]
    return {first + i: where[n] for i, n in enumerate(names) if n in where}


def default_vertex_shader(ps_inputs: Sequence[Any], options: GlslOptions, position: Any,
                          attributes: dict[str, Any] | None = None,
                          block: SharedBlock | None = None) -> str:
    """The pass-through vertex shader paired with a lone pixel shader: ``position`` (the
    POSITION0 attribute) goes to gl_Position. ``attributes`` (a pass with ``VertexShader =
    NULL``: D3D9's fixed-function vertex stage with identity transforms): semantic -> the
    vertex attribute each varying of that semantic passes on; None: TEXCOORDn is derived
    from the position. Every name and location is the namer's."""
    def decl(v: Any, io: str) -> str:
        return (f"layout(location = {N.io_location(v)}) {io} {N.io_decl_type(v)} "
                f"{N.io_name(v, options.version)};")
    pos = N.io_name(position, options.version)
    out = [options.header, "// fxc: default vertex shader", decl(position, "in")]
    out += [decl(a, "in") for a in (attributes or {}).values()]
    if block is not None and options.uniform_block:
        out += block.structs
    members = "".join(f"{m}; " for m in (block.members if block is not None else ()))
    out.append(f"layout(std140, binding = 0) uniform fxc_Globals {{ {members}vec4 fxc_PixelAdjust; }};"
               if options.uniform_block else "uniform vec4 fxc_PixelAdjust;")
    body = []
    for v in ps_inputs:
        lay = f"layout(location = {N.io_location(v)}) " if options.version >= 450 else ""
        name = N.io_name(v, options.version)
        out.append(f"{lay}{'flat ' if v.flat else ''}out {N.io_decl_type(v)} {name};")
        base = v.semantic.rstrip("0123456789")
        if v.flat:
            val = "ivec4(0, 0, 0, 1)"
        elif attributes is not None:
            val = N.io_name(attributes[v.semantic], options.version)
        elif base == "TEXCOORD":
            val = f"vec4(({pos}.x + 1.0) * 0.5, (1.0 - {pos}.y) * 0.5, 0.0, 1.0)"
        else:
            val = "vec4(0.0, 0.0, 0.0, 1.0)"
        body.append(f"    {name} = {val};")
    out.append(D3D_POSITION)
    out.append("void main()")
    out.append("{")
    out += body
    out.append(f"    gl_Position = fxc_d3d_position({pos});")
    out.append("}")
    return "\n".join(out) + "\n"


def probe_vertex_shader(options: GlslOptions) -> str:
    """The accuracy probe's vertex stage: one triangle that covers the viewport, drawn as 3
    vertices without attributes (its fragment stage reads its varyings from textures)."""
    return "\n".join([options.header,
                      "void main() {",
                      "    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));",
                      "    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);",
                      "}"]) + "\n"


def default_fragment_shader(color_in: Any | None, color_out: Any, options: GlslOptions) -> str:
    """The pixel stage of a pass with ``PixelShader = NULL`` (D3D9 fixed function): target
    ``color_out`` gets the diffuse colour, varying ``color_in`` (COLOR0), when the vertex
    shader writes one (else white). Names and locations are the namer's."""
    out = [options.header, "// fxc: default pixel shader"]
    value = "vec4(1.0)"
    if color_in is not None:
        lay = f"layout(location = {N.io_location(color_in)}) " if options.version >= 450 else ""
        value = N.io_name(color_in, options.version)
        out.append(f"{lay}in {N.io_decl_type(color_in)} {value};")
    name = N.io_name(color_out, options.version)
    out.append(f"layout(location = {N.io_location(color_out)}) out "
               f"{N.io_decl_type(color_out)} {name};")
    out.append("void main()")
    out.append("{")
    out.append(f"    {name} = {value};")
    out.append("}")
    return "\n".join(out) + "\n"
