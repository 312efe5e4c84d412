"""The uniform block as WebGPU can declare it (the wgsl target: ``GlslOptions.padded_block``):
the std140 members WGSL has no spelling for, declared with types of the same bytes.

Input:  the HLSL type of a uniform block member (a uniform); a writer (helper registration)
        and the GLSL code of a member's storage, to read a value back.
Output: ``needs(t)`` (whether ``t`` is declared otherwise); ``declaration(t, name)``, the
        member as declared; ``block_members(members)``, the block's declarations, gap floats
        among them; ``struct_lines(types)``, the padded structs those need;
        ``value(w, code, t)``, the HLSL value of storage ``code``; ``one_slot(t)``, whether
        an index into a padded array reads one slot (a read of ``w[i]`` is ``w[i].x``,
        of ``g[i][j]`` in an array of arrays ``g[i*3 + j].x``, never a copy of the whole
        array: fxc/back/glsl/expr.py ``padded_place``).

Invariants:
- Why: the block is std140 (fxc/back/glsl/writer.py): an array's stride is a multiple of 16,
  a matrix's column stride 16. naga translates the SPIR-V and writes WGSL, which has no
  stride of its own: ``array<f32, 4>`` has stride 4, ``mat2x2<f32>`` column stride 8; WGSL's
  uniform address space refuses the first (stride not a multiple of 16), naga's SPIR-V front
  end the second ("unsupported matrix stride 16"), and an array of ``mat2x2`` is taken with
  the wrong layout. So, for that target only:
- an array element of 1 or 2 components (``float``, ``int2``, ``bool``, a 1x2 matrix) is a
  4-component slot (``vec4 w[4]``), read as ``w[i].x`` / ``w[i].xy``;
- a matrix whose GLSL columns have 2 components (HLSL ``float2x2``, ``float3x2``,
  ``float4x2``: ``matNx2``) is ``matNx4`` (the same 16-byte columns), read as ``matNx2(m)``
  (GLSL's constructor keeps the upper-left part);
- a struct holding either, or whose WGSL size would be less than std140's (std140 rounds a
  struct up to 16 bytes), is a struct ``fxc_pad_<name>`` of such fields, with float fields
  ``fxc_pad<n>`` after the last one up to std140's size, read back through a helper;
- a struct or array member after a member of fewer than 16 bytes (``float t; S4 f;``):
  std140 starts it at a multiple of 16, WGSL at its own alignment (4 for a struct of
  floats), so float members ``fxc_gapN`` fill the hole first, in the block and in a padded
  struct (which a struct holding such a member is): they lie in bytes std140 skips, so no
  std140 offset moves, and WGSL then places the member where std140 does;
- every byte offset stays std140's, so the manifest's offsets and what an engine uploads do
  not change (the manifest leaves the gap and pad floats out: fxc/back/layout.py
  ``is_padding``); only the code reads them otherwise. A block that needs none of this is
  written exactly as for glsl450. What this does not reach (doubles: an array of them has
  std140's stride 16, WGSL's 8) is E0705 from the layout check before naga
  (fxc/back/tools/spirv.py ``wgsl_layout``), never a wrong layout unsaid.
- the layouts are fxc/back/layout.py's, the rules the layout check uses too.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Sequence

from fxc.back import layout as L
from fxc.back.glsl import flatten as F
from fxc.back.glsl import namer as N
from fxc.back.glsl.names import _flat_array
from fxc.sema import types as T
from fxc.sema.types import ArrayType, Numeric, StructType, Type

if TYPE_CHECKING:
    from fxc.back.glsl.types import WriterBase

_SLOT = {"float": "vec4", "int": "ivec4", "uint": "uvec4", "bool": "bvec4"}


def _slot(t: Numeric) -> tuple[str, str] | None:
    """(slot type, swizzle) of an array element of 1 or 2 components; None otherwise."""
    if T.glsl_is_mat(t):
        return None
    n = T.line_view(t).size
    if n > 2:
        return None
    return _SLOT[T.glsl_base(t.base)], ".x" if n == 1 else ".xy"


def _two_row(t: Type) -> bool:
    """A GLSL ``matNx2`` (columns of 2 components: HLSL float2x2, float3x2, float4x2)."""
    return isinstance(t, Numeric) and T.glsl_is_mat(t) and t.cols == 2


def needs(t: Type, in_array: bool = False) -> bool:
    """Whether ``t`` (a block member; ``in_array``: an array's element) is declared padded.
    Never where it holds a double (WGSL has no f64 in a uniform block: left to the layout
    check and naga)."""
    if _has_double(t):
        return False
    if isinstance(t, Numeric):
        return _two_row(t) or (in_array and _slot(t) is not None)
    if isinstance(t, ArrayType):
        return needs(_flat_array(t)[0], True)
    if isinstance(t, StructType):
        fields = F.glsl_fields(t)
        return any(needs(f.type) for f in fields) or _pad_floats(t) > 0 \
            or any(_gaps([f.type for f in fields])[0])
    return False


def _has_double(t: Type) -> bool:
    while isinstance(t, ArrayType):
        t = t.elem
    if isinstance(t, StructType):
        return any(_has_double(f.type) for f in F.glsl_fields(t))
    return isinstance(t, Numeric) and t.base == "double"


def _type_name(t: Type, in_array: bool = False) -> str:
    """The GLSL type of ``t``'s storage (an array's: of its element)."""
    if isinstance(t, Numeric):
        if not needs(t, in_array):
            return T.glsl_name(t)
        slot = _slot(t)
        return f"mat{t.rows}x4" if slot is None else slot[0]
    if isinstance(t, StructType):
        return f"fxc_pad_{N.struct_name(t.name)}" if needs(t) else N.struct_name(t.name)
    raise TypeError(t)


def declaration(t: Type, name: str) -> str:
    """The block member ``name`` of HLSL type ``t`` as declared (``vec4 w[4]``)."""
    if isinstance(t, ArrayType):
        leaf, n = _flat_array(t)
        return f"{_type_name(leaf, True)} {name}[{n}]"
    return f"{_type_name(t)} {name}"


# --- layouts: std140's and WGSL's of the declared storage (fxc/back/layout.py's rules) -------

def _layout(t: Type | None, rules: str, in_array: bool = False) -> L.Layout:
    """(size, alignment) of ``t``'s storage as declared (None: a gap or pad float); std140's
    of a padded type is the unpadded type's (the padding fills bytes std140 skips)."""
    if t is None:
        return L.vector(1)
    if isinstance(t, ArrayType):
        leaf, n = _flat_array(t)
        return L.array(_layout(leaf, rules, True), n, rules)[:2]
    if isinstance(t, Numeric):
        scalar = 8 if t.base == "double" else 4
        if T.glsl_is_mat(t):                    # t.rows GLSL columns of t.cols components
            column = L.vector(4 if needs(t) else t.cols, scalar)
            return L.array(column, t.rows, rules)[:2]
        if in_array and needs(t, True):     # a 1- or 2-component element: a 4-slot
            return L.vector(4, scalar)
        return L.vector(T.line_view(t).size, scalar)
    assert isinstance(t, StructType)
    if rules == L.STD140:
        return L.struct((_layout(f.type, rules) for f in F.glsl_fields(t)), rules)[:2]
    return L.struct((_layout(ft, rules) for ft, _ in _fields(t)), rules)[:2]


def _gaps(types: Sequence[Type]) -> tuple[list[int], int]:
    """The gap floats before each member of a block or struct of ``types``, so that WGSL
    places each where std140 does, and where the last one ends in WGSL. std140 starts a
    struct or an array at a multiple of 16; WGSL at the struct's, the element's own
    alignment (``float t; S4 f;``, S4 of four floats: std140 puts f at 16, WGSL at 4): the
    floats fill bytes std140 skips, so no std140 offset moves. A member WGSL would place
    after std140 (none that fxc declares) gets no gap: the layout check refuses it."""
    offsets = L.struct([_layout(t, L.STD140) for t in types], L.STD140)[2]
    gaps, end = [], 0
    for t, off in zip(types, offsets):
        size, align = _layout(t, L.WGSL)
        at = L.up(end, align)
        gaps.append((off - end) // 4 if at < off else 0)
        end = (off if at < off else at) + size
    return gaps, end


def _fields(t: StructType) -> list[tuple[Type | None, str]]:
    """The fields of ``t`` as its padded struct declares them: (HLSL type, GLSL name), the
    gap and pad floats with type None."""
    fields = F.glsl_fields(t)
    gaps, _ = _gaps([f.type for f in fields])
    out = _with_gaps([(f.type, N.field_name(f.name)) for f in fields], gaps)
    return out + [(None, f"{L.PAD}{i}") for i in range(_pad_floats(t))]


def _with_gaps(members: Sequence[tuple[Type, str]],
               gaps: Sequence[int]) -> list[tuple[Type | None, str]]:
    out: list[tuple[Type | None, str]] = []
    n = 0
    for (t, name), gap in zip(members, gaps):
        out += [(None, f"{L.GAP}{n + i}") for i in range(gap)]
        out.append((t, name))
        n += gap
    return out


def _pad_floats(t: StructType) -> int:
    """The float fields a padded struct ends with, so that its WGSL size is std140's."""
    fields = F.glsl_fields(t)
    _, end = _gaps([f.type for f in fields])
    align = max((_layout(f.type, L.WGSL)[1] for f in fields), default=4)
    gap = _layout(t, L.STD140)[0] - L.up(end, max(align, 4))
    return gap // 4 if gap > 0 else 0


# --- declarations ----------------------------------------------------------------------------

def block_members(members: Sequence[tuple[Type, str]]) -> list[str]:
    """The declarations of a uniform block's members (HLSL type, GLSL name), each padded
    where ``needs`` says, with gap floats ``fxc_gapN`` where WGSL would place one before
    std140 does (``_gaps``; the manifest leaves them out: fxc/back/targets.py)."""
    gaps, _ = _gaps([t for t, _ in members])
    return [_declare(t, name) for t, name in _with_gaps(members, gaps)]


def _declare(t: Type | None, name: str) -> str:
    return f"float {name}" if t is None else declaration(t, name)


def struct_lines(types: Sequence[Type]) -> list[str]:
    """The padded structs the block members of ``types`` need, each after those it holds."""
    done: list[StructType] = []

    def visit(t: Type) -> None:
        while isinstance(t, ArrayType):
            t = t.elem
        if isinstance(t, StructType) and needs(t) and t not in done:
            for f in F.glsl_fields(t):
                visit(f.type)
            done.append(t)

    for t in types:
        visit(t)
    out: list[str] = []
    for st in done:
        out.append(f"struct {_type_name(st)}")
        out.append("{")
        out += [f"    {_declare(ft, name)};" for ft, name in _fields(st)]
        out.append("};")
    return out


# --- reads -------------------------------------------------------------------------------------

def value(w: "WriterBase", code: str, t: Type, in_array: bool = False) -> str:
    """The HLSL value (as the writer stores it) of storage ``code`` of type ``t``."""
    if not needs(t, in_array):
        return code
    if isinstance(t, Numeric):
        slot = _slot(t)
        return f"{T.glsl_name(t)}({code})" if slot is None else f"{code}{slot[1]}"
    if isinstance(t, ArrayType):
        leaf, n = _flat_array(t)
        name = _helper(w, t, f"{w.tname(leaf)}[{n}]", f"{_type_name(leaf, True)} v[{n}]",
                       f"{w.tname(leaf)} r[{n}]; for (int i = 0; i < {n}; ++i) r[i] = "
                       f"{value(w, 'v[i]', leaf, True)}; return r;")
        return f"{name}({code})"
    assert isinstance(t, StructType)
    parts = [value(w, f"v.{N.field_name(f.name)}", f.type) for f in F.glsl_fields(t)]
    name = _helper(w, t, w.tname(t), f"{_type_name(t)} v",
                   f"return {F.build_struct(w, t, parts)};")
    return f"{name}({code})"


def _helper(w: "WriterBase", t: Type, ret: str, param: str, body: str) -> str:
    """The name of the helper that reads a padded ``t`` (one per type and stage)."""
    key = f"fxc_unpad:{t}"
    if key not in w.helpers:
        name = f"fxc_unpad{sum(1 for k in w.helpers if k.startswith('fxc_unpad:'))}"
        w.helper(key, f"{ret} {name}({param}) {{ {body} }}")
    return w.helpers[key].split("(", 1)[0].rsplit(" ", 1)[1]


def one_slot(t: ArrayType) -> bool:
    """Whether ``t`` is a padded array whose index reads one slot: not an array of arrays
    (stored flat: its full index ``m[i][j]`` reads the slot ``m[i*N + j]``, which
    fxc/back/glsl/expr.py ``padded_place`` finds by the flat index)."""
    return not isinstance(t.elem, ArrayType) and needs(t)
