"""How HLSL matrices are stored in GLSL, and conversions that involve 1xN / Nx1 matrices.

Input:  GLSL code of a value (already parenthesised where a postfix follows: ``pc``) and its
        HLSL ``Numeric`` type.
Output: GLSL code for an element, a row, the flat component list, or the value converted to
        another numeric type.

Invariants (``fxc.sema.types.glsl_name``):
- An RxC matrix with R, C >= 2 is a GLSL ``matRxC`` whose column i is HLSL row i, so element
  (r, c) is ``m[r][c]``; GLSL matrices are float, whatever the HLSL base.
- GLSL has no ``mat1xN``/``matNx1``: a 1xN or Nx1 matrix (a *line* matrix) is a vector of the
  HLSL base with its N components in row-major order (element (r, c) at index r * cols + c);
  a 1x1 matrix is a scalar. ``M[i]`` of a 1xN is the whole vector, of an Nx1 the component i.
- Conversions follow HLSL: same component count keeps the components in row-major order
  (float4 <-> float1x4 <-> float4x1 <-> float2x2), a scalar (or any 1-component value)
  splats, a matrix truncated to a smaller matrix keeps its upper-left part, anything else
  truncated keeps its first components in row-major order.
"""
from __future__ import annotations

from fxc.sema import types as T
from fxc.sema.types import Numeric

_XYZW = "xyzw"


def is_line(t: object) -> bool:
    """A 1xN, Nx1 or 1x1 HLSL matrix (stored as a GLSL vector or scalar)."""
    return isinstance(t, Numeric) and t.is_matrix and not T.glsl_is_mat(t)


def elem(pc: str, t: Numeric, r: int, c: int) -> str:
    """Element (r, c) of matrix ``t`` (or component c of a vector)."""
    if T.glsl_is_mat(t):
        return f"{pc}[{r}][{c}]"
    if t.size == 1:
        return pc
    i = r * t.cols + c if t.is_matrix else c
    return f"{pc}.{_XYZW[i]}"


def row(pc: str, t: Numeric, idx: str) -> str:
    """``M[idx]``: row ``idx`` of matrix ``t`` (HLSL type ``float<cols>``)."""
    if T.glsl_is_mat(t) or (t.rows > 1 and t.size > 1):
        return f"{pc}[{idx}]"               # a mat's column, or an Nx1's component
    return pc                                  # 1xN: the only row is the whole vector


def rows(pc: str, t: Numeric) -> list[str]:
    """The value as constructor arguments, in row-major component order."""
    if T.glsl_is_mat(t):
        return [f"{pc}[{i}]" for i in range(t.rows)]
    return [pc]


def components(pc: str, t: Numeric) -> list[str]:
    """Every scalar component in row-major order."""
    if t.is_matrix:
        return [elem(pc, t, r, c) for r in range(t.rows) for c in range(t.cols)]
    if t.size == 1:
        return [pc]
    return [f"{pc}.{_XYZW[i]}" for i in range(t.size)]


def needs_line_conversion(src: Numeric, dst: Numeric) -> bool:
    return is_line(src) or is_line(dst)


def convert(code: str, pc: str, src: Numeric, dst: Numeric) -> str | None:
    """``code`` (``pc`` parenthesised) of ``src`` as ``dst`` when either is a line matrix;
    None when the plain vector/scalar rules of the caller apply to the storage types."""
    gd = T.glsl_name(dst)
    sv, dv = T.line_view(src), T.line_view(dst)
    if src.size == 1 or src.size == dst.size:
        if not T.glsl_is_mat(src) and not T.glsl_is_mat(dst):
            return None                         # vector/scalar storage on both sides
        if src.size == 1:
            return None                         # scalar splat to a full matrix
        return f"{gd}({', '.join(rows(pc, src))})"    # same count, row-major order
    if dst.size > src.size:
        return None                             # the caller reports it
    if src.is_matrix and dst.is_matrix and dst.rows <= src.rows and dst.cols <= src.cols:
        picks = [elem(pc, src, r, c) for r in range(dst.rows) for c in range(dst.cols)]
    else:
        picks = components(pc, src)[:dst.size]
    if not T.glsl_is_mat(src) and src.size > 1:
        # Storage is one vector: a swizzle of it, then the base conversion.
        sw = f"{pc}.{''.join(p.rsplit('.', 1)[1] for p in picks)}"
        tv = T.glsl_name(dv.with_base(src.base))
        return sw if tv == gd else f"{gd}({sw})"
    stored = "double" if src.base == "double" else "float"      # a GLSL mat's components
    return picks[0] if dst.size == 1 and stored == gd else f"{gd}({', '.join(picks)})"
