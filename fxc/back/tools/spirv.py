"""SPIR-V: spirv-val, spirv-dis, and the vertex -> fragment interface check.

Input:  SPIR-V binaries made by ``glslang.compile_spirv``.
Output: ``validate`` -> bool (E0704 on failure), ``disassemble`` -> text, ``interface`` ->
        the stage's user inputs/outputs by location, ``check_link`` -> bool (E0706 on mismatch),
        ``reflect`` -> the bound resources, ``wgsl_layout`` -> where a uniform block's std140
        decorations differ from WGSL's layout of its types (None: nowhere).

Invariants:
- ``interface`` reads the binary itself (SPIR-V 1.0 spec, 2.3 "Physical Layout" and 3.x enums):
  a module is 5 header words, then instructions whose first word is ``count << 16 | opcode``.
  Only what the interface check needs is decoded: types, variables, Location/BuiltIn.
- ``interface``, ``reflect`` and ``wgsl_layout`` read the module's declarations only, the instructions before
  its first OpFunction: the spec's logical layout (2.4) puts every name, decoration, type,
  constant and global variable there, and the function bodies (most of a module) hold none
  of what they read.
- Built-ins (gl_Position, gl_PerVertex, gl_FragCoord) are not user varyings and are skipped.
- Linking rule (Vulkan spec, "Shader Interfaces": location matching): every fragment input
  location must be written by a vertex output of the same type; extra vertex outputs are fine.
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

from fxc.back import layout
from fxc.diagnostics import Diagnostics
from fxc.back.tools.locate import require_tool
from fxc.back.tools.process import DEFAULT_TIMEOUT_S, run_tool

MAGIC = 0x07230203
NOTE = ("back-end error: the SPIR-V made from fxc's Vulkan GLSL is invalid; this is an fxc bug "
        "or a feature fxc does not support", None)

# Opcodes and enums used (SPIR-V spec 3.32 / 3.20 / 3.7).
OP_ENTRY_POINT, OP_TYPE_BOOL, OP_TYPE_INT, OP_TYPE_FLOAT, OP_TYPE_VECTOR, OP_TYPE_MATRIX = (
    15, 20, 21, 22, 23, 24)
OP_TYPE_ARRAY, OP_TYPE_STRUCT, OP_TYPE_POINTER, OP_CONSTANT, OP_VARIABLE, OP_DECORATE = (
    28, 30, 32, 43, 59, 71)
OP_MEMBER_DECORATE, OP_FUNCTION = 72, 54
DEC_BUILTIN, DEC_LOCATION = 11, 30
SC_INPUT, SC_OUTPUT = 1, 3
EXECUTION_MODELS = {0: "vertex", 4: "fragment", 5: "compute"}


@dataclass(frozen=True, slots=True)
class Interface:
    """A SPIR-V module's stage inputs and outputs by location, read back from the binary."""
    stage: str                          # 'vertex' | 'fragment' (the first entry point's model)
    inputs: dict[int, str]              # location -> type ('vec2', 'float', 'ivec4', 'mat4', ...)
    outputs: dict[int, str]


def validate(spv: bytes, diags: Diagnostics, *, what: str = "module",
             target_env: str = "vulkan1.0", timeout: float = DEFAULT_TIMEOUT_S) -> bool:
    """Run spirv-val; its messages become E0704 errors (``what`` names the stage in them)."""
    binary = require_tool("spirv-val", diags)
    if binary is None:
        return False
    run = run_tool(binary, ["--target-env", target_env, "in.spv"], diags,
                   inputs={"in.spv": spv}, timeout=timeout)
    if run is None:
        return False
    if run.returncode == 0:
        return True
    # spirv-val prints `error: line 31: <message>` then the offending instruction.
    lines = [ln.strip() for ln in run.text.splitlines() if ln.strip()]
    heads = [i for i, ln in enumerate(lines) if ln.startswith("error:")] or [0]
    for i in heads:
        detail = lines[i + 1] if i + 1 < len(lines) and not lines[i + 1].startswith("error") else ""
        msg = lines[i].removeprefix("error:").strip() if lines else f"exit {run.returncode}"
        diags.error("E0704", f"spirv-val ({what}): {msg}" + (f" [{detail}]" if detail else ""),
                    notes=(NOTE,))
    return False


def disassemble(spv: bytes, diags: Diagnostics, *, timeout: float = DEFAULT_TIMEOUT_S) -> str | None:
    """spirv-dis text of ``spv`` (friendly names), or None with a diagnostic."""
    binary = require_tool("spirv-dis", diags)
    if binary is None:
        return None
    run = run_tool(binary, ["in.spv", "-o", "out.spvasm"], diags, inputs={"in.spv": spv},
                   outputs=("out.spvasm",), timeout=timeout)
    if run is None:
        return None
    if run.returncode != 0 or "out.spvasm" not in run.outputs:
        diags.error("E0704", f"spirv-dis failed: {run.text.strip()[-300:]}", notes=(NOTE,))
        return None
    return run.outputs["out.spvasm"].decode("utf-8", "replace")


# The last modules' declarations, by their bytes: ``check_link`` (``interface``) and
# ``reflect`` each read every module of a pass. Bounded (emptied when full); bytes are their
# own key, so a hit is the same module whatever object holds it.
_DECLARED: dict[bytes, tuple[tuple[int, tuple[int, ...]], ...]] = {}
DECLARED_MAX = 64


def _declarations(spv: bytes) -> tuple[tuple[int, tuple[int, ...]], ...]:
    """(opcode, operands) of each instruction before the first OpFunction (see the module
    docstring); ValueError where the words are not a SPIR-V module."""
    hit = _DECLARED.get(spv)
    if hit is None:
        if len(_DECLARED) >= DECLARED_MAX:
            _DECLARED.clear()
        hit = _DECLARED[spv] = tuple(_decode_declarations(spv))
    return hit


def _order(spv: bytes) -> str:
    """The module's byte order, as ``struct`` spells it (the magic number tells)."""
    return "<" if struct.unpack_from("<I", spv)[0] == MAGIC else ">"


def _decode_declarations(spv: bytes) -> list[tuple[int, tuple[int, ...]]]:
    if len(spv) < 20 or len(spv) % 4:
        raise ValueError("not a SPIR-V module (length)")
    order = _order(spv)
    words = struct.unpack(f"{order}{len(spv) // 4}I", spv)
    if words[0] != MAGIC:
        raise ValueError("not a SPIR-V module (magic number)")
    out: list[tuple[int, tuple[int, ...]]] = []
    i = 5
    while i < len(words):
        count, op = words[i] >> 16, words[i] & 0xFFFF
        if count == 0:
            raise ValueError(f"SPIR-V instruction with word count 0 at word {i}")
        if op == OP_FUNCTION:
            break
        out.append((op, words[i + 1:i + count]))
        i += count
    return out


def interface(spv: bytes) -> Interface:
    """The user inputs/outputs (by Location) of the module's entry point."""
    types: dict[int, str] = {}
    pointers: dict[int, int] = {}          # pointer type id -> pointee type id
    constants: dict[int, int] = {}
    variables: dict[int, tuple[int, int]] = {}   # id -> (pointer type, storage class)
    locations: dict[int, int] = {}
    builtins: set[int] = set()
    builtin_structs: set[int] = set()
    stage = "unknown"
    for op, a in _declarations(spv):
        if op == OP_ENTRY_POINT and stage == "unknown":
            stage = EXECUTION_MODELS.get(a[0], str(a[0]))
        elif op == OP_TYPE_BOOL:
            types[a[0]] = "bool"
        elif op == OP_TYPE_INT:
            types[a[0]] = "int" if a[2] else "uint"
        elif op == OP_TYPE_FLOAT:
            types[a[0]] = "float" if a[1] == 32 else f"float{a[1]}"
        elif op == OP_TYPE_VECTOR:
            base = types.get(a[1], "?")
            prefix = {"float": "", "int": "i", "uint": "u", "bool": "b"}.get(base, base + "_")
            types[a[0]] = f"{prefix}vec{a[2]}"
        elif op == OP_TYPE_MATRIX:
            col = types.get(a[1], "?")
            types[a[0]] = f"mat{a[2]}x{col[-1]}"
        elif op == OP_TYPE_ARRAY:
            types[a[0]] = f"{types.get(a[1], '?')}[{constants.get(a[2], '?')}]"
        elif op == OP_TYPE_STRUCT:
            types[a[0]] = "struct{" + ",".join(types.get(m, "?") for m in a[1:]) + "}"
        elif op == OP_TYPE_POINTER:
            pointers[a[0]] = a[2]
        elif op == OP_CONSTANT and len(a) >= 3:
            constants[a[1]] = a[2]
        elif op == OP_VARIABLE:
            variables[a[1]] = (a[0], a[2])
        elif op == OP_DECORATE and len(a) >= 2:
            if a[1] == DEC_LOCATION:
                locations[a[0]] = a[2]
            elif a[1] == DEC_BUILTIN:
                builtins.add(a[0])
        elif op == OP_MEMBER_DECORATE and len(a) >= 3 and a[2] == DEC_BUILTIN:
            builtin_structs.add(a[0])
    inputs: dict[int, str] = {}
    outputs: dict[int, str] = {}
    for vid, (ptr, sc) in variables.items():
        if sc not in (SC_INPUT, SC_OUTPUT) or vid in builtins:
            continue
        pointee = pointers.get(ptr, -1)
        if pointee in builtin_structs or vid not in locations:
            continue
        (inputs if sc == SC_INPUT else outputs)[locations[vid]] = types.get(pointee, "?")
    return Interface(stage, inputs, outputs)


def check_link(vertex: bytes, fragment: bytes, diags: Diagnostics, *, what: str = "pass") -> bool:
    """E0706 for every fragment input the vertex stage does not write with the same type."""
    try:
        vs, fs = interface(vertex), interface(fragment)
    except ValueError as e:
        diags.error("E0704", f"cannot read SPIR-V ({what}): {e}", notes=(NOTE,))
        return False
    ok = True
    for loc, ty in sorted(fs.inputs.items()):
        have = vs.outputs.get(loc)
        if have != ty:
            ok = False
            got = f"writes {have}" if have else "writes nothing"
            diags.error("E0706", f"{what}: fragment input at location {loc} ({ty}) does not "
                        f"match the vertex stage, which {got} there",
                        notes=(("back-end error: the stages' varyings must match by location "
                                "and type; this is an fxc bug", None),))
    return ok


# --- Resource reflection (what an engine binds: descriptor set/binding, block layout) ---------

OP_NAME, OP_MEMBER_NAME, OP_TYPE_IMAGE, OP_TYPE_SAMPLER, OP_TYPE_SAMPLED_IMAGE = 5, 6, 25, 26, 27
DEC_BLOCK, DEC_ARRAY_STRIDE, DEC_MATRIX_STRIDE, DEC_BINDING, DEC_DESCRIPTOR_SET, DEC_OFFSET = (
    2, 6, 7, 33, 34, 35)
SC_UNIFORM_CONSTANT, SC_UNIFORM = 0, 2
_IMAGE_DIMS = {0: "1D", 1: "2D", 2: "3D", 3: "CUBE"}


@dataclass(frozen=True, slots=True)
class BlockMember:
    """A member of a uniform block read back from SPIR-V: its type, Offset and size."""
    name: str
    type: str               # GLSL spelling: 'mat4', 'vec3', 'float[4]', 'struct Light'
    offset: int             # byte offset in the block (Offset decoration)
    size: int               # bytes it occupies (arrays: count * ArrayStride)


@dataclass(frozen=True, slots=True)
class Resource:
    """A uniform block, texture or sampler read back from SPIR-V: its descriptor set and
    binding, and for a block its size and members."""
    name: str               # the variable's name in the module (OpName)
    kind: str               # 'uniform_block' | 'texture' | 'sampler' | 'combined'
    set: int
    binding: int
    dim: str = ""           # textures: '1D', '2D', '3D', 'CUBE'
    block: str = ""         # uniform blocks: the block type's name (fxc_Globals)
    size: int = 0           # uniform blocks: declared size in bytes
    members: tuple[BlockMember, ...] = ()


class _Tables:
    """What ``reflect`` and ``wgsl_layout`` read of a module's declarations (a plain class:
    a dataclass costs every compile's start-up, tests/test_dataclass_startup.py)."""
    __slots__ = ("names", "member_names", "dec", "member_dec", "types", "pointers",
                 "constants", "variables")

    def __init__(self) -> None:
        self.names: dict[int, str] = {}
        self.member_names: dict[tuple[int, int], str] = {}
        self.dec: dict[int, dict[int, int]] = {}
        self.member_dec: dict[tuple[int, int], dict[int, int]] = {}
        self.types: dict[int, tuple] = {}
        self.pointers: dict[int, int] = {}
        self.constants: dict[int, int] = {}
        self.variables: list[tuple[int, int, int]] = []    # (id, pointer type, storage class)


def _tables(spv: bytes) -> _Tables:
    t = _Tables()
    for op, a in _declarations(spv):
        if op == OP_NAME:
            t.names[a[0]] = _string(a[1:])
        elif op == OP_MEMBER_NAME:
            t.member_names[(a[0], a[1])] = _string(a[2:])
        elif op == OP_DECORATE and len(a) >= 2:
            t.dec.setdefault(a[0], {})[a[1]] = a[2] if len(a) > 2 else 1
        elif op == OP_MEMBER_DECORATE and len(a) >= 3:
            t.member_dec.setdefault((a[0], a[1]), {})[a[2]] = a[3] if len(a) > 3 else 1
        elif op in (OP_TYPE_BOOL, OP_TYPE_INT, OP_TYPE_FLOAT, OP_TYPE_VECTOR, OP_TYPE_MATRIX,
                    OP_TYPE_ARRAY, OP_TYPE_STRUCT, OP_TYPE_IMAGE, OP_TYPE_SAMPLER,
                    OP_TYPE_SAMPLED_IMAGE):
            t.types[a[0]] = (op, *a[1:])
        elif op == OP_TYPE_POINTER:
            t.pointers[a[0]] = a[2]
        elif op == OP_CONSTANT and len(a) >= 3:
            t.constants[a[1]] = a[2]
        elif op == OP_VARIABLE:
            t.variables.append((a[1], a[0], a[2]))
    return t


def reflect(spv: bytes) -> list[Resource]:
    """The descriptor-bound resources of a module, in binding order.

    A uniform block's size is its last member's offset plus that member's size (what
    ``spirv-cross --reflect`` reports as ``block_size``); a member's size comes from its type
    and the ArrayStride/MatrixStride decorations, never from std140 rules recomputed here.
    """
    tables = _tables(spv)
    names, member_names, dec, member_dec = (tables.names, tables.member_names, tables.dec,
                                            tables.member_dec)
    types, pointers, constants, variables = (tables.types, tables.pointers, tables.constants,
                                             tables.variables)

    def spell(tid: int) -> str:
        t = types.get(tid, (0,))
        if t[0] == OP_TYPE_FLOAT:
            return "float"
        if t[0] == OP_TYPE_INT:
            return "int" if t[2] else "uint"
        if t[0] == OP_TYPE_BOOL:
            return "bool"
        if t[0] == OP_TYPE_VECTOR:
            return {"float": "", "int": "i", "uint": "u", "bool": "b"}[spell(t[1])] + f"vec{t[2]}"
        if t[0] == OP_TYPE_MATRIX:
            col = types.get(t[1], (0, 0, 0))
            rows = col[2]
            return f"mat{t[2]}" if rows == t[2] else f"mat{t[2]}x{rows}"
        if t[0] == OP_TYPE_ARRAY:
            return f"{spell(t[1])}[{constants.get(t[2], 0)}]"
        if t[0] == OP_TYPE_STRUCT:
            return f"struct {names.get(tid, tid)}"
        return "?"

    def size(tid: int, member: tuple[int, int] | None) -> int:
        t = types.get(tid, (0,))
        md = member_dec.get(member, {}) if member is not None else {}
        if t[0] in (OP_TYPE_FLOAT, OP_TYPE_INT):
            return t[1] // 8
        if t[0] == OP_TYPE_BOOL:
            return 4
        if t[0] == OP_TYPE_VECTOR:
            return t[2] * size(t[1], None)
        if t[0] == OP_TYPE_MATRIX:
            return t[2] * md.get(DEC_MATRIX_STRIDE, size(t[1], None))
        if t[0] == OP_TYPE_ARRAY:
            n = constants.get(t[2], 0)
            stride = dec.get(tid, {}).get(DEC_ARRAY_STRIDE, size(t[1], member))
            return n * stride
        if t[0] == OP_TYPE_STRUCT:
            return struct_size(tid)
        return 0

    def struct_size(sid: int) -> int:
        fields = types[sid][1:]
        last = len(fields) - 1          # the wgsl target's trailing pads are not the struct's
        while last >= 0 and layout.is_padding(member_names.get((sid, last), "")):
            last -= 1
        if last < 0:
            return 0
        off = member_dec.get((sid, last), {}).get(DEC_OFFSET, 0)
        return off + size(fields[last], (sid, last))

    out: list[Resource] = []
    for vid, ptr, sc in variables:
        d = dec.get(vid, {})
        if sc not in (SC_UNIFORM, SC_UNIFORM_CONSTANT) or DEC_BINDING not in d:
            continue
        tid = pointers.get(ptr, -1)
        t = types.get(tid, (0,))
        name, dset, binding = names.get(vid, ""), d.get(DEC_DESCRIPTOR_SET, 0), d[DEC_BINDING]
        if t[0] == OP_TYPE_STRUCT:
            members = tuple(
                BlockMember(member_names.get((tid, i), f"_m{i}"), spell(m),
                            member_dec.get((tid, i), {}).get(DEC_OFFSET, 0), size(m, (tid, i)))
                for i, m in enumerate(t[1:]))
            out.append(Resource(name, "uniform_block", dset, binding, block=names.get(tid, ""),
                                size=struct_size(tid), members=members))
        elif t[0] == OP_TYPE_IMAGE:
            out.append(Resource(name, "texture", dset, binding,
                                dim=_IMAGE_DIMS.get(t[2], str(t[2]))))
        elif t[0] == OP_TYPE_SAMPLER:
            out.append(Resource(name, "sampler", dset, binding))
        elif t[0] == OP_TYPE_SAMPLED_IMAGE:
            img = types.get(t[1], (0, 0, 0))
            out.append(Resource(name, "combined", dset, binding,
                                dim=_IMAGE_DIMS.get(img[2], str(img[2]))))
    return sorted(out, key=lambda r: (r.set, r.binding, r.name))


def wgsl_layout(spv: bytes) -> str | None:
    """Where a uniform block of the module is laid out (its Offset, ArrayStride and
    MatrixStride decorations: std140) otherwise than WGSL lays out the same types (naga
    writes WGSL types, which have no strides: ``array<f32, 4>`` has stride 4 where std140's is
    16), in words (``w: array stride 16, WGSL's 4``); None where every offset and stride
    agrees, so an upload of the block's std140 bytes is read where the WGSL reads it. WGSL's
    rules are fxc/back/layout.py's (``WGSL``), those the wgsl target's padded declarations
    follow (fxc/back/glsl/padded.py)."""
    tb = _tables(spv)
    memo: dict[int, tuple[int, int]] = {}

    def layout_of(tid: int, where: str) -> tuple[int, int]:
        """WGSL (size, alignment) of type ``tid``; raises _Mismatch where a decoration of
        what it holds differs from WGSL's."""
        if tid in memo:
            return memo[tid]
        t = tb.types.get(tid, (0,))
        if t[0] in (OP_TYPE_FLOAT, OP_TYPE_INT):
            out = layout.vector(1, t[1] // 8)
        elif t[0] == OP_TYPE_BOOL:
            out = layout.vector(1)
        elif t[0] == OP_TYPE_VECTOR:
            out = layout.vector(t[2], layout_of(t[1], where)[0])
        elif t[0] == OP_TYPE_MATRIX:
            out = layout.array(layout_of(t[1], where), t[2], layout.WGSL)[:2]
        elif t[0] == OP_TYPE_ARRAY:
            size, align, stride = layout.array(layout_of(t[1], f"{where}[]"),
                                               tb.constants.get(t[2], 0), layout.WGSL)
            declared = tb.dec.get(tid, {}).get(DEC_ARRAY_STRIDE, stride)
            if declared != stride:
                raise _Mismatch(f"{where}: array stride {declared}, WGSL's {stride}")
            out = (size, align)
        elif t[0] == OP_TYPE_STRUCT:
            names = [f"{where}.{tb.member_names.get((tid, i), i)}" if where else
                     tb.member_names.get((tid, i), str(i)) for i in range(len(t) - 1)]
            members = [layout_of(m, name) for m, name in zip(t[1:], names)]
            size, align, offsets = layout.struct(members, layout.WGSL)
            for i, (m, name, off) in enumerate(zip(t[1:], names, offsets)):
                md = tb.member_dec.get((tid, i), {})
                if md.get(DEC_OFFSET, off) != off:
                    raise _Mismatch(f"{name}: offset {md[DEC_OFFSET]}, WGSL's {off}")
                column = _matrix_column(tb, m)
                if column is not None and DEC_MATRIX_STRIDE in md:
                    stride = layout.array(layout_of(column, name), 1, layout.WGSL)[2]
                    if md[DEC_MATRIX_STRIDE] != stride:
                        raise _Mismatch(f"{name}: matrix column stride "
                                        f"{md[DEC_MATRIX_STRIDE]}, WGSL's {stride}")
            out = (size, align)
        else:
            out = (0, 1)
        memo[tid] = out
        return out

    for _, ptr, sc in tb.variables:
        tid = tb.pointers.get(ptr, -1)
        if sc == SC_UNIFORM and tb.types.get(tid, (0,))[0] == OP_TYPE_STRUCT:
            try:
                layout_of(tid, "")
            except _Mismatch as e:
                return str(e)
    return None


class _Mismatch(Exception):
    pass


def _matrix_column(tb: _Tables, tid: int) -> int | None:
    """The column type of a matrix or of the matrix an array (of arrays) holds."""
    t = tb.types.get(tid, (0,))
    while t[0] == OP_TYPE_ARRAY:
        t = tb.types.get(t[1], (0,))
    return t[1] if t[0] == OP_TYPE_MATRIX else None


def _string(words: tuple[int, ...]) -> str:
    """A SPIR-V literal string: UTF-8, NUL-terminated, packed little-endian into words."""
    raw = struct.pack(f"<{len(words)}I", *words)
    return raw.split(b"\0", 1)[0].decode("utf-8", "replace")


def rebind(spv: bytes, bindings: dict[tuple[int, int], int]) -> bytes:
    """``spv`` with the Binding decoration of each resource at (set, binding) in ``bindings``
    replaced by its value there; every other word is kept (the module stays valid: a binding
    number is a plain literal, no other instruction refers to it). For spirv-cross's
    ``--msl-decoration-binding``, which takes a binding as the Metal index
    (fxc/back/tools/spirv_cross.py ``metal_indices``)."""
    order = _order(spv)
    words = list(struct.unpack(f"{order}{len(spv) // 4}I", spv))
    sets: dict[int, int] = {}
    at: dict[int, int] = {}               # variable id -> index of its Binding literal
    i = 5                                 # each declaration's first word: they are in order
    for op, a in _declarations(spv):
        if op == OP_DECORATE and len(a) >= 3:
            if a[1] == DEC_BINDING:
                at[a[0]] = i + 3
            elif a[1] == DEC_DESCRIPTOR_SET:
                sets[a[0]] = a[2]
        i += 1 + len(a)
    for vid, j in at.items():
        new = bindings.get((sets.get(vid, 0), words[j]))
        if new is not None:
            words[j] = new
    return struct.pack(f"{order}{len(words)}I", *words)


def entry_point_name(spv: bytes) -> str:
    """The name of the module's (first) entry point, what Vulkan's ``pName`` takes ("" where
    it has none): OpEntryPoint's literal after the execution model and the function id."""
    for op, a in _declarations(spv):
        if op == OP_ENTRY_POINT and len(a) > 2:
            return _string(a[2:])
    return ""
