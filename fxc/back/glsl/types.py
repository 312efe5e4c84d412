"""The GLSL writer's state and its type layer: GLSL type names and declarations, and every
implicit HLSL conversion written out explicitly (fxc/back/glsl/writer.py).

Input:  a ``StageIR``, its names (``glsl.namer.StageNames``), the checker's side tables,
        ``GlslOptions``.
Output: ``WriterBase``: the per-stage state (body lines, helpers, temporaries, local names) and
        ``tname``/``decl``/``convert``/``truth``/``bvec``/``zero``; ``type_name`` /
        ``declaration``, the same spellings without a writer.
Invariants: a conversion returns code of exactly the destination type (``float3 x = 0`` ->
``vec3(0)``, truncation -> swizzle/constructor, int <-> float, bool contexts); helpers are
registered once per key (``helper``).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

from fxc.back.glsl import flatten as F, matrix as M
from fxc.back.glsl import namer as N
from fxc.front import ast
from fxc.back.glsl.names import _flat_array, EmitError, GlslOptions, paren, scalar_lit
from fxc.sema import types as T
from fxc.sema.check import CheckedModule
from fxc.sema.symbols import Convert
from fxc.sema.types import ArrayType, ErrorType, Numeric, ObjectType, StructType, Type

if TYPE_CHECKING:
    from fxc.ir.stage import StageIR


def type_name(t: Type) -> str:
    """The GLSL spelling of an HLSL type (arrays of arrays flat: ``float[6]``)."""
    if isinstance(t, Numeric):
        return T.glsl_name(t)
    if isinstance(t, StructType):
        return N.struct_name(t.name)
    if isinstance(t, T.VoidType):
        return "void"
    if isinstance(t, ArrayType):
        leaf, n = _flat_array(t)
        return f"{type_name(leaf)}[{n}]"
    if isinstance(t, ObjectType) and t.is_sampler:
        kind = t.kind or "2D"
        return {"1D": "sampler1D", "2D": "sampler2D", "3D": "sampler3D",
                "CUBE": "samplerCube"}[kind]
    raise EmitError(f"type '{t}' cannot be used here in GLSL")


def declaration(t: Type, name: str) -> str:
    """``vec4 name`` / ``float name[4]``."""
    if isinstance(t, ArrayType):
        # Arrays of arrays need GLSL 4.30: they are stored flat, row by row.
        leaf, n = _flat_array(t)
        return f"{type_name(leaf)} {name}[{n}]"
    return f"{type_name(t)} {name}"


class WriterBase:
    """State of one stage being written and its types/conversions; the expression,
    call and statement layers build on it (expr, calls, stmt)."""

    def __init__(self, ir: "StageIR", names: N.StageNames, cm: CheckedModule,
                 options: GlslOptions, source_map: Any = None):
        self.ir = ir
        self.names = names
        self.cm = cm
        self.o = options
        self.sm = source_map
        self.profile = ir.profile
        self.helpers: dict[str, str] = {}
        self.body: list[str] = []
        self.body_map: dict[int, tuple[str, int]] = {}
        self.indent = 0
        self.tmp_count = 0
        self.local_names: dict[int, str] = {}
        self.prototypes: list[str] = []
        # read for every expression written: the checker's types, the SM 2/3 folds (often none)
        self.types: dict[int, Type] = cm.types
        self.folds: dict[int, Any] = getattr(ir, "folded", None) or {}

    # --- LowerCtx protocol for intrinsics ----------------------------------------------------
    @property
    def glsl_version(self) -> int:
        return self.o.version

    @property
    def es(self) -> bool:
        return self.o.es

    def helper(self, key: str, code: str) -> None:
        if key not in self.helpers:
            self.helpers[key] = code

    def tmp(self) -> str:
        self.tmp_count += 1
        return f"fxc_t{self.tmp_count}"

    # --- types ----------------------------------------------------------------------------
    def tname(self, t: Type) -> str:
        return type_name(t)

    def decl(self, t: Type, name: str) -> str:
        """``vec4 name`` / ``float name[4]``."""
        return declaration(t, name)

    # --- conversions ------------------------------------------------------------------------
    def convert(self, code: str, src: Type, dst: Type) -> str:
        """``code`` of HLSL type ``src`` as a value of ``dst`` (HLSL implicit/explicit rules)."""
        if isinstance(src, ErrorType) or isinstance(dst, ErrorType) or src == dst:
            return code
        if isinstance(src, Numeric) and isinstance(dst, Numeric):
            return self._convert_num(code, src, dst)
        if isinstance(dst, StructType) and isinstance(src, Numeric) and src.size == 1:
            return self.splat_struct(code, src, dst)
        if isinstance(dst, ArrayType) and isinstance(src, Numeric) and src.size == 1:
            inner = self.convert(code, src, dst.elem)
            return f"{self.tname(dst)}({', '.join([inner] * dst.size)})"
        if isinstance(src, ObjectType) and isinstance(dst, ObjectType):
            return code
        if isinstance(src, ArrayType) and isinstance(dst, ArrayType):
            # Arrays are stored flat: arrays of the same leaf type are the same GLSL array
            # whatever their HLSL shapes (float[3][2] and float[2][3] are both float[6]);
            # other componentwise-equal arrays (float2[3] -> float[6]) are rebuilt.
            if _flat_array(src)[0] == _flat_array(dst)[0] or not T.all_numeric(src):
                return code
            return f"{F.cast_helper(self, src, dst)}({code})"
        if isinstance(src, StructType) and isinstance(dst, StructType) and src.name == dst.name:
            return code
        reshaped = self._reshape(code, src, dst)
        if reshaped is not None:
            return reshaped
        raise EmitError(f"cannot convert '{src}' to '{dst}'")

    def _reshape(self, code: str, src: Type, dst: Type) -> str | None:
        """C-style casts between vectors and arrays of the same flat size (``(float[4])v``,
        ``(float4)arr``): D3D9's compiler accepted them; the components keep their order. A
        helper function evaluates ``code`` once. None where either side is another shape."""
        def comps(t: Type) -> list[tuple[str, Numeric]] | None:
            # access suffix and scalar type of each component, in HLSL order
            if isinstance(t, Numeric) and not t.is_matrix:
                sc = T.vec(t.base, 1)
                return [("" if t.size == 1 else f"[{i}]", sc) for i in range(t.size)]
            if isinstance(t, ArrayType) and t.size and isinstance(t.elem, Numeric) \
                    and not t.elem.is_matrix:
                inner = comps(t.elem)
                return None if inner is None else [
                    (f"[{i}]{a}", sc) for i in range(t.size) for a, sc in inner]
            return None

        sc, dc = comps(src), comps(dst)
        if sc is None or dc is None or len(sc) != len(dc) or src == dst:
            return None
        vals = [self._convert_num(f"v{a}", st, dt) for (a, st), (_, dt) in zip(sc, dc)]
        if isinstance(dst, ArrayType):
            elem = dst.elem
            assert isinstance(elem, Numeric)
            k = elem.size
            parts = [vals[i] if k == 1 else f"{T.glsl_name(elem)}({', '.join(vals[i:i + k])})"
                     for i in range(0, len(vals), k)]
        else:
            parts = vals
        name = f"fxc_reshape{sum(1 for x in self.helpers if x.startswith('fxc_reshape:'))}"
        key = f"fxc_reshape:{src}->{dst}"
        if key in self.helpers:
            name = self.helpers[key].split(" ", 2)[1].split("(")[0]
        else:
            rt = self.tname(dst)
            self.helper(key, f"{rt} {name}({self.decl(src, 'v')}) {{ return "
                             f"{rt}({', '.join(parts)}); }}")
        return f"{name}({code})"

    def splat_struct(self, code: str, src: Numeric, dst: StructType) -> str:
        parts = [self.convert(code, src, f.type) for f in dst.fields]
        return f"{self.tname(dst)}({', '.join(parts)})"

    def _convert_num(self, code: str, src: Numeric, dst: Numeric) -> str:
        if M.needs_line_conversion(src, dst):
            done = M.convert(code, paren(code), src, dst)
            if done is not None:
                return done
            src, dst = T.line_view(src), T.line_view(dst)
        gs, gd = T.glsl_name(src), T.glsl_name(dst)
        same_shape = src.size == dst.size and src.is_matrix == dst.is_matrix
        if same_shape:
            if gs == gd:
                return code
            if dst.is_matrix:
                return code                     # GLSL matrices are float only
            return f"{gd}({code})"
        if src.size == 1:
            if dst.is_matrix:
                col = self._convert_num(code, src, T.vec("float", dst.cols))
                return f"{gd}({', '.join([col] * dst.rows)})"
            if dst.size == 1:
                return code if gs == gd else f"{gd}({code})"
            return f"{gd}({code})"
        if dst.size == 1:                        # vector/matrix -> scalar: first component
            first = f"{paren(code)}[0][0]" if src.is_matrix else f"{paren(code)}.x"
            return first if T.glsl_base(src.base) == gd else f"{gd}({first})"
        if src.is_vector and dst.is_vector:
            if dst.cols < src.cols:
                sw = f"{paren(code)}.{'xyzw'[:dst.cols]}"
                return sw if T.glsl_base(src.base) == T.glsl_base(dst.base) else f"{gd}({sw})"
            raise EmitError(f"cannot widen '{src}' to '{dst}'")
        if src.is_matrix and dst.is_matrix:
            return f"{gd}({code})"              # GLSL takes the upper-left part, as HLSL
        if src.is_vector and dst.is_matrix:
            v = code if src.size == dst.size else f"{paren(code)}.{'xyzw'[:dst.size]}"
            return f"{gd}({v})"
        if src.is_matrix and dst.is_vector:
            rows = [f"{paren(code)}[{i}]" for i in range(src.rows)]
            full = f"vec{src.size}({', '.join(rows)})" if src.size <= 4 else None
            if full is None:
                raise EmitError(f"cannot convert '{src}' to '{dst}'")
            return self._convert_num(full, T.vec(src.base, src.size), dst)
        raise EmitError(f"cannot convert '{src}' to '{dst}'")

    def truth(self, code: str, conv: Convert) -> str:
        """``code`` converted to bool as the checker's condition record says: a numeric
        scalar or vector of the record's shape is spelled as a comparison with zero (what
        ``bool(x)`` / ``bvec(v)`` mean), anything else (a vector used as one bool: its first
        component) as the conversion."""
        src, dst = conv.src, conv.dst
        if isinstance(src, Numeric) and isinstance(dst, Numeric) and dst.base == "bool" \
                and src.base != "bool" and not T.glsl_is_mat(src) and src.size == dst.size:
            return self.bvec(code, src)
        return self.convert(code, src, dst)

    def bvec(self, code: str, t: Numeric) -> str:
        if t.base == "bool":
            return code
        if t.size == 1:
            return f"({code} != {self.zero(Numeric(t.base))})"
        return f"notEqual({code}, {self.zero(t)})"

    def zero(self, t: Numeric) -> str:
        if t.size == 1:
            return scalar_lit(T.glsl_base(t.base), 0)
        return f"{T.glsl_name(t)}(0)"

    # --- samplers (the namer's spelling of the IR's sampler bindings) --------------------
    def param_sampler_type(self, p: Any) -> str:
        """The GLSL sampler type of a sampler parameter (its declared kind, else the kind
        the stage samples it as)."""
        kind = p.type.kind if isinstance(p.type, ObjectType) and p.type.kind else \
            self.ir.sampler_kinds.get(id(p), "2D")
        return N.sampler_type(kind)

    def combined_sampler(self, tex: Any, samp: Any, shadow: bool) -> str:
        """What a texture method samples through: the (texture, sampler state) pair the
        builder collected (never a new one), bound through the function copy's binding."""
        tname = self._resource(tex)
        sname = self._resource(samp) if samp is not None else ""
        if tname is None or sname is None:
            raise EmitError("texture objects and sampler states must be global variables "
                            "here", tex.span)
        b = self.ir.combined.get((tname, sname, shadow))
        if b is None:
            raise EmitError(f"texture '{tname}' was not collected", tex.span)
        return N.sampler_use(b, self.o.separate_samplers)

    def _resource(self, e: Any) -> str | None:
        """The global resource an object expression names, as the builder keyed it: a
        global through the copy's binding, or a constant array element (``ir.element_at``)."""
        if id(e) in self.ir.element_at:
            return self.ir.element_at[id(e)]
        sym = self.cm.refs.get(id(e)) if isinstance(e, ast.Ident) else None
        sym = self.binding.get(id(sym), sym) if sym is not None else None
        return sym.name if sym is not None else None

    # --- the function being written (set by StmtWriter.function, read by calls) ---------
    spec: Any = None
    binding: dict[int, Any] = {}
    # id of each uniform the block declares padded (GlslOptions.padded_block, the wgsl
    # target: fxc/back/glsl/padded.py); its reads go through ``ExprWriter.padded_place``.
    padded: "set[int] | frozenset[int]" = frozenset()
