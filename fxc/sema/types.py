"""HLSL types as the checker and lowering see them, conversions between them, GLSL names.

Input:  type names as written (``ast.TypeRef``), resolved by ``fxc.sema.check``.
Output: immutable ``Type`` values; ``conversion(src, dst)`` says whether an implicit conversion
        exists and what it costs (overload resolution picks the cheapest); ``glsl_name`` gives
        the GLSL 330 spelling.

Invariants:
- Every numeric type is a ``Numeric(base, rows, cols, shape)``: scalars are 1x1 'scalar',
  vectors 1xN 'vector' (``float1`` is a vector of one), matrices RxC 'matrix'. ``half`` is
  its own base but lowers to GLSL ``float`` (desktop precision; DESIGN.md); ``double`` lowers
  to ``double``. The minimum-precision types compute as their base (``min16float``,
  ``min10float``: half; ``min16int``, ``min12int``: int; ``min16uint``: uint) and keep their
  spelling in ``Numeric.minprec``, which equality and hashing ignore (they are the same type
  for every conversion and operation) but which makes them types of their own in function
  signatures (``signature_key``: ``f(min16int)`` and ``f(int)`` are two overloads) and in
  overload ranking (``fxc.sema.overload``: ``int`` -> ``min16int`` narrows).
- Matrices follow fxc/program.py: HLSL ``floatRxC`` is GLSL ``matRxC`` whose column i is HLSL
  row i.
- Types compare by value (frozen dataclasses), so they can be dict keys.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass, field
from typing import Any, Iterable, Union

from fxc.codecache import regex
from fxc.source import slot_setters

# Base ranks: the common type of a binary expression takes the higher rank (HLSL promotes
# bool -> int -> uint -> half -> float -> double, as C does for the integer part).
BASE_RANK = {"bool": 0, "int": 1, "uint": 2, "half": 3, "float": 4, "double": 5}
BASE_ALIASES = {"min16float": "half", "min10float": "half", "min16int": "int", "min12int": "int",
                "min16uint": "uint", "dword": "uint", "unsigned int": "uint"}


@dataclass(frozen=True, slots=True)
class Numeric:
    """A scalar, vector or matrix type: base type, rows and columns, shape and min-precision
    spelling."""
    base: str            # 'bool' 'int' 'uint' 'half' 'float' 'double'
    rows: int = 1
    cols: int = 1
    shape: str = "scalar"    # 'scalar' | 'vector' | 'matrix'
    # 'min16int' ... as written, '' for the others; not part of equality (see the docstring).
    minprec: str = field(default="", compare=False)

    def __init__(self, base: str, rows: int = 1, cols: int = 1, shape: str = "scalar",
                 minprec: str = "") -> None:
        # written out (fxc/source.py's _FAST_INIT): the helpers share instances
        # (_numeric), but the checker and the writers still make some
        _n_base(self, base)
        _n_rows(self, rows)
        _n_cols(self, cols)
        _n_shape(self, shape)
        _n_minprec(self, minprec)

    def __eq__(self, other: object) -> bool:
        # the generated __eq__ (a tuple of the compared fields each side) with a test of
        # identity first: types are mostly shared instances, and the writers and conversion
        # rules compare them all the time. The same answers (a tuple compares its items by
        # identity first too); hashing stays the generated one.
        if self is other:
            return True
        if type(other) is not Numeric:      # as the generated one's class test: no subclass
            return NotImplemented
        return (self.base == other.base and self.rows == other.rows
                and self.cols == other.cols and self.shape == other.shape)

    @property
    def is_scalar(self) -> bool:
        return self.shape == "scalar"

    @property
    def is_vector(self) -> bool:
        return self.shape == "vector"

    @property
    def is_matrix(self) -> bool:
        return self.shape == "matrix"

    @property
    def size(self) -> int:
        """Number of components."""
        return self.rows * self.cols

    @property
    def is_float(self) -> bool:
        return self.base in ("half", "float", "double")

    @property
    def is_int(self) -> bool:
        return self.base in ("int", "uint")

    @property
    def spelled_base(self) -> str:
        """The base as written: ``min16int`` for a minimum-precision type, else ``base``."""
        return self.minprec or self.base

    def with_base(self, base: str) -> "Numeric":
        return _numeric(base, self.rows, self.cols, self.shape)

    def __str__(self) -> str:
        b = self.spelled_base
        if self.shape == "scalar":
            return b
        if self.shape == "vector":
            return f"{b}{self.cols}"
        return f"{b}{self.rows}x{self.cols}"


_n_base, _n_rows, _n_cols, _n_shape, _n_minprec = slot_setters(Numeric)


@dataclass(frozen=True, slots=True)
class ArrayType:
    """An array of ``elem``; size 0 when unsized."""
    elem: "Type"
    size: int            # 0 = unsized

    def __str__(self) -> str:
        return f"{self.elem}[{self.size or ''}]"


@dataclass(frozen=True, slots=True)
class StructField:
    """A struct member: its type, semantic, interpolation modifiers and written majority."""
    name: str
    type: "Type"
    semantic: str | None = None
    interpolation: tuple[str, ...] = ()
    row_major: bool | None = None        # written majority; None: the variable's (or pragma's)
    # where the semantic is written (a Span; an interface error about it is reported there)
    semantic_span: Any = field(default=None, compare=False, repr=False)

    def __init__(self, name: str, type: "Type", semantic: str | None = None,
                 interpolation: tuple[str, ...] = (), row_major: bool | None = None,
                 semantic_span: Any = None) -> None:
        # written out (fxc/source.py's _FAST_INIT): one per field of every struct declared
        _f_name(self, name)
        _f_type(self, type)
        _f_semantic(self, semantic)
        _f_interpolation(self, interpolation)
        _f_row_major(self, row_major)
        _f_semantic_span(self, semantic_span)


(_f_name, _f_type, _f_semantic, _f_interpolation, _f_row_major,
 _f_semantic_span) = slot_setters(StructField)


@dataclass(frozen=True, slots=True)
class StructType:
    """A struct type, by name, with its fields in order."""
    name: str
    fields: tuple[StructField, ...]

    def field(self, name: str) -> StructField | None:
        for f in self.fields:
            if f.name == name:
                return f
        return None

    def __str__(self) -> str:
        return self.name


# Objects: samplers, textures, state objects, shaders, strings.
SAMPLER_KINDS = {"sampler": None, "sampler1d": "1D", "sampler2d": "2D", "sampler3d": "3D",
                 "samplercube": "CUBE", "sampler_state": None}
TEXTURE_KINDS = {"texture": None, "texture1d": "1D", "texture2d": "2D", "texture3d": "3D",
                 "texturecube": "CUBE", "texture2dms": "2DMS", "texture2dmsarray": "2DMSARRAY",
                 "texture1darray": "1DARRAY",
                 "texture2darray": "2DARRAY", "texturecubearray": "CUBEARRAY"}
STATE_OBJECTS = {"samplerstate", "samplercomparisonstate", "blendstate", "depthstencilstate",
                 "rasterizerstate", "vertexshader", "pixelshader", "geometryshader",
                 "hullshader", "domainshader", "computeshader", "stateblock", "buffer"}


@dataclass(frozen=True, slots=True)
class ObjectType:
    """``name`` is the canonical lower-case class: 'sampler2d', 'texture2d', 'samplerstate',
    'samplercomparisonstate', 'string', 'vertexshader', ...; ``kind`` the texture dimension
    ('1D' '2D' '3D' 'CUBE', or None when generic); ``elem`` the template element type."""
    name: str
    kind: str | None = None
    elem: "Type | None" = None
    spelled: str = ""

    @property
    def is_sampler(self) -> bool:
        return self.name in SAMPLER_KINDS

    @property
    def is_texture(self) -> bool:
        return self.name in TEXTURE_KINDS

    @property
    def is_sampler_state(self) -> bool:
        return self.name in ("samplerstate", "samplercomparisonstate")

    def __str__(self) -> str:
        return self.spelled or self.name


@dataclass(frozen=True, slots=True)
class VoidType:
    """The type of a function that returns nothing."""
    def __str__(self) -> str:
        return "void"


@dataclass(frozen=True, slots=True)
class ErrorType:
    """The type of an expression that already produced an error (suppresses cascades)."""
    def __str__(self) -> str:
        return "<error>"


Type = Union[Numeric, ArrayType, StructType, ObjectType, VoidType, ErrorType]

VOID = VoidType()
ERROR = ErrorType()
BOOL = Numeric("bool")
INT = Numeric("int")
UINT = Numeric("uint")
FLOAT = Numeric("float")
HALF = Numeric("half")
DOUBLE = Numeric("double")
STRING = ObjectType("string", spelled="string")


# The Numeric types the helpers make, by their fields (no min-precision spelling): a type is
# a frozen value, so one instance serves every use (the checker asks for float3, bool2 ...
# thousands of times a batch, and a frozen dataclass is slow to build). Bounded: the valid
# combinations are a few hundred.
@functools.lru_cache(maxsize=1024)
def _numeric(base: str, rows: int, cols: int, shape: str) -> Numeric:
    return Numeric(base, rows, cols, shape)


def vec(base: str, n: int) -> Numeric:
    return _numeric(base, 1, n, "vector")


def mat(base: str, r: int, c: int) -> Numeric:
    return _numeric(base, r, c, "matrix")


def numeric(base: str, rows: int, cols: int, like: Numeric | None = None) -> Numeric:
    """A numeric type of ``rows``x``cols``; a 1x1 stays a scalar, 1xN a vector."""
    if rows == 1 and cols == 1 and (like is None or like.shape == "scalar"):
        return Numeric(base)
    if rows == 1:
        return vec(base, cols)
    return mat(base, rows, cols)


_NUM_RE = regex(r"^(bool|int|uint|half|float|double|dword|min16float|min10float|min16int|"
                r"min12int|min16uint)([1-4])?(?:x([1-4]))?$")


# Pure in ``name`` and asked for every type reference the checker meets (the same few names
# again and again, in every effect a process compiles); the types are immutable, so one
# instance per name may be shared. Bounded: the names of a long process's structs and
# typedefs (which miss) come and go.
@functools.lru_cache(maxsize=1024)
def parse_builtin(name: str) -> Type | None:
    """The built-in type called ``name`` (case-sensitive for numerics, as HLSL), or None."""
    if name == "void":
        return VOID
    if name == "vector":
        return vec("float", 4)
    if name == "matrix":
        return mat("float", 4, 4)
    if name == "string":
        return STRING
    m = _NUM_RE.match(name)
    if m:
        base = BASE_ALIASES.get(m.group(1), m.group(1))
        prec = m.group(1) if m.group(1).startswith("min") else ""
        if m.group(3):
            return Numeric(base, int(m.group(2)), int(m.group(3)), "matrix", prec)
        if m.group(2):
            return Numeric(base, 1, int(m.group(2)), "vector", prec)
        return Numeric(base, minprec=prec)
    low = name.lower()
    if low in SAMPLER_KINDS:
        return ObjectType("sampler" if low == "sampler_state" else low, SAMPLER_KINDS[low],
                          spelled=name)
    if low in TEXTURE_KINDS:
        return ObjectType(low, TEXTURE_KINDS[low], spelled=name)
    if low in STATE_OBJECTS:
        return ObjectType(low, spelled=name)
    if low.startswith(("rwtexture", "structuredbuffer", "rwbuffer", "rwstructuredbuffer",
                       "byteaddressbuffer", "appendstructuredbuffer", "inputpatch",
                       "outputpatch", "pointstream", "linestream", "trianglestream")):
        return ObjectType(low, spelled=name)
    return None


# --------------------------------------------------------------------------------------------
# Conversions

# Costs (lower is better); overload resolution sums them per argument.
EXACT = 0
PROMOTION = 1        # bool->int, int->uint, half->float, float->double (widening within kind)
CONVERSION = 2       # int<->float, float->bool, ...
SPLAT = 4            # scalar -> vector / matrix (plus any base conversion)
TRUNCATION = 8       # vector -> smaller vector, matrix -> smaller matrix (warns)
NONE = None


@dataclass(frozen=True, slots=True)
class Conversion:
    """The cost of an implicit conversion (the costs above, summed) and whether it truncates."""
    cost: int
    truncates: bool = False


def base_cost(src: str, dst: str) -> int:
    if src == dst:
        return EXACT
    if (src, dst) in (("half", "float"), ("float", "double"), ("half", "double"),
                      ("bool", "int"), ("int", "uint"), ("uint", "int")):
        return PROMOTION
    return CONVERSION


_EXACT = Conversion(EXACT)


def conversion(src: Type, dst: Type) -> Conversion | None:
    """Whether ``src`` converts implicitly to ``dst`` (HLSL rules, as fxc.exe accepts them)."""
    if isinstance(src, ErrorType) or isinstance(dst, ErrorType):
        return _EXACT
    if src == dst:
        return _EXACT
    if isinstance(src, Numeric) and isinstance(dst, Numeric):
        bc = base_cost(src.base, dst.base)
        if src.shape == dst.shape and src.rows == dst.rows and src.cols == dst.cols:
            return Conversion(bc)
        if src.size == 1:                                      # scalar / float1 -> anything
            return Conversion(SPLAT + bc) if not (src.is_vector and dst.is_scalar) else Conversion(bc)
        if dst.is_scalar:                                      # vector/matrix -> scalar: .x
            return Conversion(TRUNCATION + bc, truncates=True)
        if src.is_vector and dst.is_vector and dst.cols < src.cols:
            return Conversion(TRUNCATION + bc, truncates=True)
        if src.is_matrix and dst.is_matrix and dst.rows <= src.rows and dst.cols <= src.cols:
            return Conversion(TRUNCATION + bc, truncates=True)
        # Same component count between vector and matrix (float4 <-> float2x2) is allowed.
        if src.size == dst.size and (src.is_vector or dst.is_vector) and (src.is_matrix or dst.is_matrix):
            return Conversion(CONVERSION + bc)
        # Otherwise a matrix and a vector convert only when the matrix is 1xN or Nx1 and the
        # component count shrinks (fxc.exe X3017). Two matrices never take this path (a 1x4
        # is no 3x1: they must nest, above), and a vector, being a row, shrinks into a 1xN
        # matrix but not into an Nx1 one (float4 -> float1x3 is allowed, float4 -> float3x1 is
        # refused before SM 6).
        line = (lambda t: t.is_vector or t.rows == 1 or t.cols == 1)
        if src.is_matrix and dst.is_matrix:
            return None
        if src.is_vector and dst.is_matrix and dst.rows > 1:
            return None
        if line(src) and line(dst) and dst.size < src.size:
            return Conversion(TRUNCATION + bc, truncates=True)
        return None
    if isinstance(src, ObjectType) and isinstance(dst, ObjectType):
        if src.is_sampler and dst.is_sampler and (src.kind is None or dst.kind is None):
            return Conversion(PROMOTION)
        if src.is_texture and dst.is_texture and (src.kind is None or dst.kind is None):
            return Conversion(PROMOTION)
        return None
    if isinstance(src, ArrayType) and isinstance(dst, ArrayType):
        if src.elem == dst.elem and (dst.size in (0, src.size)):
            return Conversion(EXACT)
        # Two arrays of the same components in the same order convert whatever their shapes
        # (float[3][2] -> float[2][3] or float[6]; float2[3] -> float[6]): D3D compares array
        # types componentwise. Another component type (int[2] -> float[2]) or count is refused.
        if dst.size and src.size and all_numeric(src) and \
                component_bases(src) == component_bases(dst):
            return Conversion(CONVERSION)
        return None
    return None


def component_bases(t: Type) -> list[str]:
    """The component types of ``t`` in HLSL order (numeric, arrays and structs of them);
    empty for objects."""
    if isinstance(t, Numeric):
        return [t.base] * t.size
    if isinstance(t, ArrayType):
        return component_bases(t.elem) * max(t.size, 1)
    if isinstance(t, StructType):
        return [b for f in t.fields for b in component_bases(f.type)]
    return []


def component_types(t: Type) -> list[Type]:
    """The type of each component slot of ``t`` in an initializer list, in HLSL order: a
    numeric component's scalar type, each object one slot of its own type
    (``len(component_types(t)) == component_count(t)``)."""
    if isinstance(t, Numeric):
        return [_numeric(t.base, 1, 1, "scalar")] * t.size
    if isinstance(t, ArrayType):
        return component_types(t.elem) * t.size
    if isinstance(t, StructType):
        return [c for f in t.fields for c in component_types(f.type)]
    if isinstance(t, ObjectType):
        return [t]
    return []


def component_spellings(t: Type) -> list[str]:
    """``component_bases`` with minimum-precision types as written (``min16int``)."""
    if isinstance(t, Numeric):
        return [t.spelled_base] * t.size
    if isinstance(t, ArrayType):
        return component_spellings(t.elem) * max(t.size, 1)
    if isinstance(t, StructType):
        return [b for f in t.fields for b in component_spellings(f.type)]
    return []


def signature_key(t: Type) -> tuple[Type, str]:
    """What makes two parameter types the same in a function signature: the type and its
    minimum-precision spelling (``f(min16int)`` does not redefine ``f(int)``)."""
    e = t
    while isinstance(e, ArrayType):
        e = e.elem
    return (t, e.minprec if isinstance(e, Numeric) else "")


def add_struct_closure(t: "Type | None", names: set[str]) -> None:
    """Add to ``names`` the struct ``t`` is (through arrays) and every struct its fields use,
    so a program declares each struct it needs, nested ones included."""
    while isinstance(t, ArrayType):
        t = t.elem
    if isinstance(t, StructType) and t.name not in names:
        names.add(t.name)
        for f in t.fields:
            add_struct_closure(f.type, names)


def struct_closure(types: "Iterable[Type | None]") -> set[str]:
    names: set[str] = set()
    for t in types:
        add_struct_closure(t, names)
    return names


def flat_size(t: Type) -> int:
    """Number of scalar components (for constructors and C-style casts)."""
    if isinstance(t, Numeric):
        return t.size
    if isinstance(t, ArrayType):
        return flat_size(t.elem) * t.size
    if isinstance(t, StructType):
        return sum(flat_size(f.type) for f in t.fields)
    return 0


def view_positions(operand: Type, cast: Type) -> list[int]:
    """The components of a cast lvalue ``(cast)x`` (``(float2)p = v``) as indices into x's
    components in componentwise order: the first ``flat_size(cast)``; the upper-left block
    when both are matrices; x's one component once per component of the view when x is a
    scalar (``(float3)(float)p = v`` writes v.x, v.y, then v.z into p.x). The GLSL writer
    (fxc.back.glsl.lvalue) and the interpreter both use this."""
    if isinstance(operand, Numeric) and operand.is_matrix and isinstance(cast, Numeric) \
            and cast.is_matrix:
        return [r * operand.cols + c for r in range(cast.rows) for c in range(cast.cols)]
    if flat_size(operand) == 1:
        return [0] * flat_size(cast)
    return list(range(flat_size(cast)))


def component_count(t: Type) -> int:
    """Components of ``t`` in an initialiser list: ``flat_size``, with each object (a texture,
    a sampler, a compiled shader, also as a struct field) counting as one, as D3D counts."""
    if isinstance(t, ObjectType):
        return 1
    if isinstance(t, ArrayType):
        return component_count(t.elem) * t.size
    if isinstance(t, StructType):
        return sum(component_count(f.type) for f in t.fields)
    return flat_size(t)


def object_cast(src: Type, dst: Type) -> bool:
    """``(dst)src`` between structs/arrays that hold objects: componentwise (an object is one
    component), the destination takes the first components of the source, and each object
    lands on an object of the same type (numeric components convert as in any cast)."""
    def slots(t: Type) -> list[str] | None:
        if isinstance(t, Numeric):
            return ["n"] * t.size
        if isinstance(t, ObjectType):
            return [t.name]
        if isinstance(t, ArrayType) and t.size:
            inner = slots(t.elem)
            return None if inner is None else inner * t.size
        if isinstance(t, StructType):
            out: list[str] = []
            for f in t.fields:
                inner = slots(f.type)
                if inner is None:
                    return None
                out += inner
            return out
        return None
    a, b = slots(src), slots(dst)
    return a is not None and b is not None and 0 < len(b) <= len(a) and a[:len(b)] == b


def all_numeric(t: Type) -> bool:
    """Whether every leaf of ``t`` (through arrays and struct fields) is numeric, so it can be
    taken apart component by component (casts, constructors, initialiser lists)."""
    if isinstance(t, Numeric):
        return True
    if isinstance(t, ArrayType):
        return t.size > 0 and all_numeric(t.elem)
    if isinstance(t, StructType):
        return bool(t.fields) and all(all_numeric(f.type) for f in t.fields)
    return False


def explicit_cast(src: Type, dst: Type) -> bool:
    """Whether ``(dst)src`` is a valid C-style cast between types made of numeric components.

    HLSL casts componentwise: a single component broadcasts to any shape; otherwise the
    destination takes the first components of the source in order, so the source needs at
    least as many. Matrices are stricter (fxc.exe X3017): a matrix of 2+ rows as destination,
    or a matrix of 2+ rows and columns as source, needs exactly as many components, unless
    both are matrices (then the upper-left part is kept). A 1xN matrix behaves as a vector."""
    s, d = flat_size(src), flat_size(dst)
    if s == 1:
        return True
    both_matrices = isinstance(src, Numeric) and src.is_matrix and \
        isinstance(dst, Numeric) and dst.is_matrix
    if both_matrices:
        return True
    if isinstance(dst, Numeric) and dst.is_matrix and dst.rows > 1 and s != d:
        return False
    if glsl_is_mat(src) and s != d:
        return False
    return s >= d


def common_base(a: str, b: str) -> str:
    return a if BASE_RANK[a] >= BASE_RANK[b] else b


def common_type(a: Numeric, b: Numeric) -> tuple[Numeric | None, bool]:
    """The type a binary arithmetic op on ``a`` and ``b`` computes in, and whether one side is
    implicitly truncated (HLSL: scalars broadcast; mismatched vectors truncate to the shorter)."""
    base = common_base(a.base, b.base)
    if a.size == 1 and b.size == 1:
        if a.is_matrix and b.is_matrix:
            return mat(base, 1, 1), False           # float1x1 op float1x1 stays a matrix
        return (Numeric(base) if a.is_scalar or b.is_scalar else vec(base, 1)), False
    if a.size == 1:
        return b.with_base(base), False
    if b.size == 1:
        return a.with_base(base), False
    if a.shape == b.shape == "vector":
        return vec(base, min(a.cols, b.cols)), a.cols != b.cols
    if a.shape == b.shape == "matrix":
        # One matrix must fit inside the other (float3x3 with float2x2 computes in float2x2;
        # float2x4 with float3x2 is an error, as in fxc.exe).
        if not ((a.rows <= b.rows and a.cols <= b.cols) or (b.rows <= a.rows and b.cols <= a.cols)):
            return None, False
        r, c = min(a.rows, b.rows), min(a.cols, b.cols)
        return mat(base, r, c), (a.rows, a.cols) != (b.rows, b.cols)
    # vector with matrix: allowed when component counts agree (result takes the matrix shape?
    # fxc takes the vector's). Otherwise the shorter wins only when it is a vector.
    if a.size == b.size:
        v = a if a.is_vector else b
        return v.with_base(base), False
    return None, False


SWIZZLE_SETS = ("xyzw", "rgba")


# Memoised: the checker, the constant folder and the writers each parse every swizzle they
# meet (~15,000 instructions a parse of generators, ~1,000 a hit); a few distinct names serve
# a whole batch, and the bound keeps a hostile file's many names from growing it.
@functools.lru_cache(maxsize=1024)
def parse_swizzle(name: str, n: int) -> tuple[int, ...] | None:
    """Component indices of a vector swizzle on a vector of ``n`` (xyzw or rgba, not mixed)."""
    if not 1 <= len(name) <= 4:
        return None
    for s in SWIZZLE_SETS:
        if all(c in s for c in name):
            idx = tuple(s.index(c) for c in name)
            return idx if all(i < n for i in idx) else None
    return None


# --------------------------------------------------------------------------------------------
# GLSL names

_GLSL_BASE = {"half": "float", "float": "float", "double": "double", "int": "int",
              "uint": "uint", "bool": "bool"}


def glsl_base(base: str) -> str:
    return _GLSL_BASE[base]


_VEC_PREFIX = {"float": "vec", "double": "dvec", "int": "ivec", "uint": "uvec", "bool": "bvec"}


def glsl_name(t: Type) -> str:
    """GLSL 330 spelling of a numeric or void type (structs/objects are named by the writer)."""
    if isinstance(t, Numeric):
        return _glsl_numeric_name(t)
    if isinstance(t, VoidType):
        return "void"
    raise TypeError(f"no GLSL name for {t}")


# Numeric type -> its GLSL name: the writers ask for every declaration and conversion they
# write. Bounded by the set of numeric types (6 bases by 4x4 shapes; ``minprec`` is no part
# of a Numeric's equality, nor of its GLSL name).
@functools.lru_cache(maxsize=256)
def _glsl_numeric_name(t: Numeric) -> str:
    b = _GLSL_BASE[t.base]
    if t.is_scalar or (t.is_vector and t.cols == 1):
        return b
    if t.is_vector:
        return f"{_VEC_PREFIX[b]}{t.cols}"
    if not glsl_is_mat(t):
        # A 1xN or Nx1 matrix (GLSL has no mat1xN) is a vector of its N components in
        # row-major order: element (r, c) at index r * cols + c; 1x1 is a scalar.
        return b if t.size == 1 else f"{_VEC_PREFIX[b]}{t.size}"
    # Matrices: floatRxC -> matRxC (program.py); GLSL has float/double matrices only.
    pre = "dmat" if b == "double" else "mat"
    return f"{pre}{t.rows}" if t.rows == t.cols else f"{pre}{t.rows}x{t.cols}"


def glsl_is_mat(t: Type) -> bool:
    """Whether ``t`` is a GLSL ``mat``: an HLSL matrix with at least 2 rows and 2 columns.
    Line matrices (1xN, Nx1, 1x1) are stored as vectors/scalars (``glsl_name``)."""
    return isinstance(t, Numeric) and t.is_matrix and t.rows > 1 and t.cols > 1


def line_view(t: Numeric) -> Numeric:
    """The vector (or scalar) type a 1xN / Nx1 matrix is stored as; other types unchanged."""
    if t.is_matrix and not glsl_is_mat(t):
        return Numeric(t.base) if t.size == 1 else vec(t.base, t.size)
    return t


def glsl_row_type(t: Numeric) -> Numeric:
    """The type of ``M[i]`` (one HLSL row = one GLSL column)."""
    return vec(t.base, t.cols)


def is_numeric(t: Type) -> bool:
    return isinstance(t, Numeric)


def scalar_of(t: Numeric) -> Numeric:
    return Numeric(t.base)
