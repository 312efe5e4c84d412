"""The flat constant file of a shader_test and its mapping onto a program's uniforms.

Input:  ``uniform <offset> <type> v...`` lines (32-bit words at component offsets: offset 4 is
        c1.x) and the ``UniformInfo`` reflection of a compiled program.
Output: per uniform, its HLSL-level values in HLSL element order (matrices row by row, array
        elements one after another), ready to be encoded for the GL uniform.
Invariants (d3dcompiler's SM1-3 constant table, fxc.program.UniformInfo.registers):
- A uniform starts at register ``registers[0]``; scalars and vectors take one register per
  array element, components from ``.x``.
- A ``floatRxC`` takes C registers when column_major (the default): register c holds column c,
  so element (r, c) is at component ``4*c + r``; row_major takes R registers, (r, c) at ``4*r + c``.
- Words keep their bit patterns (as vkd3d uploads them): a float uniform reads the bits as
  float32. In SM2/SM3 integer and bool uniforms live in float ``c`` registers (ints are emulated
  with floats), so they read the word as a float; from SM4 they read the bits as int/uint; the
  ``i`` and ``b`` register sets read int bits.
- Words never written hold 0x7f7f7f7f (vkd3d fills with byte 127).
- ``UniformInfo.offset`` (the compiler's flat offset; SM4 cbuffer packing) wins over
  ``registers``; ``cbuffer_offsets`` packs SM4 ``$Globals`` when the compiler gave neither.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from typing import Any

FILL_WORD = 0x7F7F7F7F


@dataclass(frozen=True, slots=True)
class HlslType:
    base: str        # 'float', 'int', 'uint', 'bool'
    rows: int        # 1 for scalars and vectors
    cols: int        # vector size (1 for scalars)
    matrix: bool = False

    @property
    def count(self) -> int:
        return self.rows * self.cols


_BASES = {"float": "float", "half": "float", "double": "float", "min16float": "float",
          "min10float": "float", "int": "int", "min16int": "int", "dword": "uint",
          "uint": "uint", "min16uint": "uint", "bool": "bool"}


def parse_type(t: str) -> HlslType:
    """'float' 'float3' 'float4x4' 'half2x3' 'int2' 'bool' 'matrix' 'vector' -> HlslType."""
    t = t.strip()
    if t == "matrix":
        return HlslType("float", 4, 4, True)
    if t == "vector":
        return HlslType("float", 1, 4)
    m = re.fullmatch(r"([a-z0-9]+?)([1-4])?(?:x([1-4]))?", t)
    if not m or m.group(1) not in _BASES:
        raise ValueError(f"unsupported uniform type '{t}'")
    base = _BASES[m.group(1)]
    if m.group(3):
        return HlslType(base, int(m.group(2)), int(m.group(3)), True)
    return HlslType(base, 1, int(m.group(2) or 1))


def element_offsets(t: HlslType, row_major: bool) -> list[int]:
    """Component offsets (from the element's first register) in HLSL row-major element order."""
    if not t.matrix:
        return list(range(t.cols))
    if row_major:
        return [4 * r + c for r in range(t.rows) for c in range(t.cols)]
    return [4 * c + r for r in range(t.rows) for c in range(t.cols)]


def element_registers(t: HlslType, row_major: bool) -> int:
    if not t.matrix:
        return 1
    return t.rows if row_major else t.cols


@dataclass(slots=True)
class ConstantFile:
    """32-bit words by component offset; each remembers how it was written ('f', 'i', 'u')."""
    words: dict[int, tuple[int, str]] = field(default_factory=dict)

    def write(self, offset: int, words: list[tuple[int, str]]) -> None:
        for i, w in enumerate(words):
            self.words[offset + i] = w

    def bits(self, offset: int) -> int:
        return self.words.get(offset, (FILL_WORD, "f"))[0]


def _as_float(bits: int) -> float:
    return struct.unpack("<f", struct.pack("<I", bits & 0xFFFFFFFF))[0]


def _as_int(bits: int) -> int:
    return struct.unpack("<i", struct.pack("<I", bits & 0xFFFFFFFF))[0]


def read_value(bits: int, base: str, sm: float, register_set: str = "c") -> float | int:
    """One component as the shader sees it (see the module docstring)."""
    if register_set == "b":
        return int(bits != 0)
    if register_set == "i":
        return _as_int(bits)
    if base == "float" or sm < 4:
        f = _as_float(bits)
        return f if base != "bool" else int(f != 0.0)
    if base == "int":
        return _as_int(bits)
    if base == "uint":
        return bits & 0xFFFFFFFF
    return int(bits != 0)


def uniform_offsets(info, sm: float, start: int | None = None) -> list[int]:
    """Flat component offsets of every value of a uniform, in HLSL element order.

    ``start`` is the first component if given, else ``info.offset`` (the compiler's flat
    offset: SM4 cbuffer packing), else ``4 * info.registers[0]``.
    """
    t = parse_type(info.type)
    if start is None:
        start = getattr(info, "offset", None)
    if start is None:
        if info.registers is None:
            raise ValueError(f"uniform '{info.parameter}' has no constant register")
        start = 4 * info.registers[0]
    per = element_offsets(t, info.row_major)
    stride = 4 * element_registers(t, info.row_major)
    out: list[int] = []
    for e in range(max(info.array_size, 1)):
        out += [start + e * stride + o for o in per]
    return out


def uniform_values(info, constants: ConstantFile, sm: float,
                   start: int | None = None) -> list[float | int]:
    """The values of one uniform read from the flat constant file."""
    t = parse_type(info.type)
    return [read_value(constants.bits(o), t.base, sm, info.register_set)
            for o in uniform_offsets(info, sm, start)]


def cbuffer_offsets(uniforms) -> dict[str, int]:
    """SM4 ``$Globals`` packing (D3D10 packing rules), in the given order: component offsets.

    Vectors do not straddle a 16-byte register; arrays, matrices and structs start a register;
    every array element and matrix column (row when row_major) starts a register.
    """
    pos = 0
    out: dict[str, int] = {}
    for info in uniforms:
        t = parse_type(info.type)
        regs_like = t.matrix or info.array_size > 0
        if regs_like or (pos % 4) + t.cols > 4:
            pos = (pos + 3) // 4 * 4
        out[info.name] = pos
        if regs_like:
            per_elem = 4 * element_registers(t, info.row_major)
            last = (t.rows if not info.row_major else t.cols) if t.matrix else t.cols
            n = max(info.array_size, 1)
            pos += (n - 1) * per_elem + (per_elem - 4) + last
        else:
            pos += t.cols
    return out


# --- struct uniforms -------------------------------------------------------------------------
# fxc.program says struct members are reported one UniformInfo each ('Light.pos'); when a
# compiler reports the whole struct instead, its members are read back from the emitted GLSL
# struct declaration (GLSL ``matAxB`` is HLSL ``floatAxB`` by fxc.program's convention).

@dataclass(frozen=True, slots=True)
class Member:
    name: str            # GLSL uniform name, e.g. 's.a' or 's.arr[0]' base 's.arr'
    parameter: str
    type: str            # HLSL type
    array_size: int = 0
    row_major: bool = False
    registers: tuple[int, int] | None = None
    register_set: str = "c"
    offset: int | None = None


_GLSL_TO_HLSL = {"float": "float", "int": "int", "uint": "uint", "bool": "bool"}


def glsl_to_hlsl(t: str) -> str | None:
    if t in _GLSL_TO_HLSL:
        return _GLSL_TO_HLSL[t]
    m = re.fullmatch(r"([iub]?)vec([234])", t)
    if m:
        return {"": "float", "i": "int", "u": "uint", "b": "bool"}[m.group(1)] + m.group(2)
    m = re.fullmatch(r"mat([234])(?:x([234]))?", t)
    if m:
        return f"float{m.group(1)}x{m.group(2) or m.group(1)}"
    return None


def glsl_structs(code: str) -> dict[str, list[tuple[str, str, int]]]:
    """struct name -> [(glsl type, member, array size)] from emitted GLSL."""
    out: dict[str, list[tuple[str, str, int]]] = {}
    for m in re.finditer(r"\bstruct\s+(\w+)\s*\{([^}]*)\}", code):
        members = []
        for mm in re.finditer(r"(\w+)\s+(\w+)\s*(?:\[\s*(\d+)\s*\])?\s*;", m.group(2)):
            members.append((mm.group(1), mm.group(2), int(mm.group(3) or 0)))
        out[m.group(1)] = members
    return out


def hlsl_row_major_members(hlsl: str) -> dict[tuple[str, str], bool]:
    """(struct, member) -> row_major, from the HLSL source: an explicit row_major/column_major,
    else the ``#pragma pack_matrix`` in force where the struct is declared (column_major)."""
    out: dict[tuple[str, str], bool] = {}
    default = False
    for m in re.finditer(r"#pragma\s+pack_matrix\s*\(\s*(row_major|column_major)\s*\)|"
                         r"\bstruct\s+(\w+)\s*\{([^}]*)\}", hlsl):
        if m.group(1):
            default = m.group(1) == "row_major"
            continue
        for mm in re.finditer(r"((?:\w+\s+)*?)(\w+(?:<[^>]*>)?)\s+(\w+)\s*(?:\[[^\]]*\])?\s*"
                              r"(?::\s*\w+\s*)?;", m.group(3)):
            mods = mm.group(1).split()
            out[(m.group(2), mm.group(3))] = ("row_major" in mods or
                                              (default and "column_major" not in mods))
    return out


def expand_struct(info, code: str, sm: float, hlsl: str = "") -> list[Member]:
    """The members of a struct-typed uniform at their SM1 registers (or SM4 packing)."""
    structs = glsl_structs(code)
    majors = hlsl_row_major_members(hlsl)
    start = getattr(info, "offset", None)
    if start is None:
        start = 4 * (info.registers[0] if info.registers else 0)
    out: list[Member] = []

    def walk(prefix: str, sname: str, pos: int) -> int:
        for gtype, name, n in structs[sname]:
            full = f"{prefix}.{name}"
            row_major = majors.get((sname, name), False)
            if gtype in structs:
                pos = (pos + 3) // 4 * 4
                for e in range(max(n, 1)):
                    pos = walk(f"{full}[{e}]" if n else full, gtype, pos)
                continue
            htype = glsl_to_hlsl(gtype)
            if htype is None:
                raise ValueError(f"struct member type '{gtype}' not understood")
            t = parse_type(htype)
            if sm >= 4:
                regs_like = t.matrix or n > 0
                if regs_like or (pos % 4) + t.cols > 4:
                    pos = (pos + 3) // 4 * 4
            else:
                pos = (pos + 3) // 4 * 4
            out.append(Member(full, full, htype, n, row_major, None, info.register_set, pos))
            if sm >= 4 and not (t.matrix or n > 0):
                pos += t.cols
            else:
                per = 4 * element_registers(t, row_major)
                last = (t.cols if row_major else t.rows) if t.matrix else t.cols
                pos += (max(n, 1) - 1) * per + (per - 4) + last
        return pos

    pos = start
    n = getattr(info, "array_size", 0)
    for e in range(max(n, 1)):     # an array of structs: element after element, each on a register
        pos = walk(f"{info.name}[{e}]" if n else info.name, info.type, (pos + 3) // 4 * 4)
    return out


# --- sampler and texture registers ---------------------------------------------------------

_ELEMENT = re.compile(r"(\w+)((?:\[\d+\])+)")


def _element(source: str, name: str | None) -> tuple[str, int] | None:
    """``(array, flat index)`` for an element name ``a[i]`` / ``a[i][j]`` (row-major over the
    array's declared sizes, as D3D lays arrays of objects on consecutive registers); None for
    a plain name."""
    m = _ELEMENT.fullmatch(name or "")
    if not m:
        return None
    idx = [int(x) for x in re.findall(r"\d+", m.group(2))]
    d = re.search(rf"\b{m.group(1)}\s*((?:\[\s*\d+\s*\]\s*)+)", source)
    dims = [int(x) for x in re.findall(r"\d+", d.group(1))] if d else []
    if len(dims) != len(idx):
        dims = [i + 1 for i in idx]
    flat = 0
    for i, n in zip(idx, dims):
        flat = flat * n + i
    return m.group(1), flat


def _base(name: str) -> str:
    """The array an element name belongs to (the name itself for a plain name)."""
    m = _ELEMENT.fullmatch(name)
    return m.group(1) if m else name


def _explicit_register(source: str, name: str | None, kind: str) -> int | None:
    """The register ``register(<kind>N)`` gives ``name`` in the source; an element of an
    array declared with one: N + its flat index."""
    if not name:
        return None
    el = _element(source, name)
    base = el[0] if el else name
    m = re.search(rf"\b{re.escape(base)}\s*(?:\[[^\]]*\]\s*)*:\s*register\s*\(\s*{kind}(\d+)\s*\)",
                  source, re.I)
    return int(m.group(1)) + (el[1] if el else 0) if m else None


def _positions(source: str, name: str) -> list[int]:
    """Offsets of the whole-word occurrences of ``name`` in ``source``; for an array element
    ``a[i][j]``, of ``a [ i ] [ j ]``."""
    m = _ELEMENT.fullmatch(name)
    if m:
        pat = rf"\b{m.group(1)}" + "".join(rf"\s*\[\s*{i}\s*\]"
                                           for i in re.findall(r"\d+", m.group(2)))
    else:
        pat = rf"\b{re.escape(name)}\b"
    return [x.start() for x in re.finditer(pat, source)]


def _declared_at(source: str, name: str) -> tuple[int, int]:
    """Where ``name`` is declared (its first occurrence; an element: its array's, then its
    flat index), for ordering; (0, 0) without source."""
    el = _element(source, name)
    base, idx = el if el else (name, 0)
    pos = _positions(source, base)
    return (pos[0] if pos else 0, idx)


def _first_use(source: str, name: str) -> int:
    """Where ``name`` is first read: its first occurrence after the declaration (an element:
    its first ``a[i]``)."""
    pos = _positions(source, name)
    if _ELEMENT.fullmatch(name):
        return pos[0] if pos else 0
    return pos[1] if len(pos) > 1 else (pos[0] if pos else 0)


def _number(names: list[str], source: str = "") -> dict[str, int]:
    """Consecutive registers for ``names`` in order; the elements of an array ``a[i]`` take a
    block of their own (through the highest flat index used) at the place of the first one,
    so ``a[i]`` is the block's start + its flat index."""
    top: dict[str, int] = {}
    for n in names:
        el = _element(source, n)
        if el:
            top[el[0]] = max(top.get(el[0], 0), el[1])
    out: dict[str, int] = {}
    start: dict[str, int] = {}
    nxt = 0
    for n in names:
        el = _element(source, n)
        if el:
            if el[0] not in start:
                start[el[0]] = nxt
                nxt += top[el[0]] + 1
            out[n] = start[el[0]] + el[1]
        elif n not in out:
            out[n] = nxt
            nxt += 1
    return out


def implicit_registers(infos, code: str, sm: float, source: str = "") -> dict[str, tuple[int, int]]:
    """Program sampler -> the (t#, s#) registers d3dcompiler gives it without ``register()``,
    over the samplers the code really reads (a SamplerState only combined with a texture,
    ``t.Sample(s, ...)``, takes no register of its own at SM1-3). ``source`` is the HLSL, for
    the orders below (without it, the compiler's unit order stands in).
    SM1-3: one s#N serves both. Arrays come before single samplers; within each, the samplers
    that texture objects are combined into come first (in the order their sampler states are
    declared), then the samplers read by tex2D & co. in declaration order; an array takes a
    block through its highest element read.
    SM4: textures and sampler states are numbered apart; a sampler read without a texture
    (``tex2D(s, ...)``) gets a texture of its own, numbered before the declared textures, in
    the order the code first reads it (an array: a block, where it is first read).
    (vkd3d's tests say so of d3dcompiler.)"""
    body = "\n".join(ln for ln in code.splitlines() if not re.search(r"\buniform\b", ln))
    used = [i for i in sorted(infos, key=lambda i: int(i.unit))
            if re.search(rf"\b{re.escape(i.name)}\b", body)]
    out: dict[str, tuple[int, int]] = {}
    if sm < 4:
        def combined(i: Any) -> bool:
            return bool(getattr(i, "pair", False))

        def key(i: Any) -> str:          # what the register is numbered by
            return f"{i.texture}|{i.sampler}" if combined(i) else (i.sampler or i.name)

        def array(i: Any) -> bool:
            return bool(_ELEMENT.fullmatch(i.texture or "" if combined(i) else key(i)))
        comb = sorted((i for i in used if combined(i)),
                      key=lambda i: (_declared_at(source, i.sampler),
                                     _declared_at(source, i.texture or "")))
        plain = sorted((i for i in used if not combined(i)),
                       key=lambda i: _declared_at(source, key(i)))
        order = [i for g in (comb, plain) for i in g if array(i)] + \
            [i for g in (comb, plain) for i in g if not array(i)]
        regs = _number([key(i) if not combined(i) or not array(i) else i.texture
                        for i in order], source)
        for info in order:
            n = regs[key(info) if not combined(info) or not array(info) else info.texture]
            out[info.name] = (n, n)
        return out
    # An array's elements stay together, in index order, where the array is first read.
    loose = [i for i in used if not i.texture]
    group: dict[str, int] = {}
    for i in loose:
        base = _base(i.sampler or i.name)
        use = _first_use(source, i.sampler or i.name)
        group[base] = min(group.get(base, use), use)
    loose.sort(key=lambda i: (group[_base(i.sampler or i.name)],
                              _declared_at(source, i.sampler or i.name)))
    bare = _number([i.sampler or i.name for i in loose], source)
    nbare = max(bare.values(), default=-1) + 1
    # Declared textures (an array: a block) after them, in the order the code reads them.
    textures = _number(list(dict.fromkeys(i.texture for i in used if i.texture)), source)
    states = _number(list(dict.fromkeys(i.sampler or i.name for i in used)), source)
    for info in used:
        t = nbare + textures[info.texture] if info.texture else bare[info.sampler or info.name]
        out[info.name] = (t, states[info.sampler or info.name])
    return out


def sampler_slots(info, source: str, sm: float,
                  implicit: tuple[int, int] | None = None) -> tuple[int, int]:
    """(srv index, sampler index) a program sampler reads: [srv N] and [sampler N].

    SM1-3: one sampler register s#N serves both; SM4: the texture's t#N and the SamplerState's
    s#N. An explicit ``register(...)`` in the source wins; otherwise ``implicit``
    (``implicit_registers``), else the compiler's unit.
    """
    unit = int(info.unit)
    it, is_ = implicit if implicit is not None else (unit, unit)
    if sm < 4:
        s = _explicit_register(source, info.sampler or info.name, "s")
        return (is_, is_) if s is None else (s, s)
    t = _explicit_register(source, info.texture, "t")
    s = _explicit_register(source, info.sampler, "s")
    return (it if t is None else t, is_ if s is None else s)
