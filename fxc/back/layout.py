"""The two memory layouts of a uniform block fxc writes for: std140 (the GLSL block, its
SPIR-V Offset/ArrayStride/MatrixStride decorations, what the manifest's offsets and an
engine's upload follow) and WGSL's uniform address space (WGSL spec, "Alignment and Size").

Input:  the (size, alignment) of what a type holds, and the rule set (``STD140``, ``WGSL``).
Output: the (size, alignment) of a vector, an array (a matrix is an array of its columns) or a
        struct, and a struct's member offsets.
Invariants: the one statement of both rule sets; fxc/back/glsl/padded.py (what the wgsl
        target declares padded, and how) and fxc/back/tools/spirv.py ``wgsl_layout`` (the
        check of the SPIR-V before naga) both lay out through these functions, so the
        declaration and the check cannot disagree.
- a vector: the same in both: of 2 components 2 scalars aligned, of 3 or 4, 4 scalars;
- an array: std140 rounds the element's alignment, so the stride, up to 16 (a vec4's); WGSL
  keeps the element's alignment, its stride the element's size rounded up to it;
- a struct: its alignment is its largest member's (std140: rounded up to 16), its size the
  end of its last member rounded up to that; each member at the first offset of its own
  alignment after the one before.
"""
from __future__ import annotations

import re
from typing import Iterable

STD140, WGSL = "std140", "wgsl"
Layout = tuple[int, int]                        # (size, alignment) in bytes
# The floats the wgsl target's GLSL declares in bytes std140 skips (fxc/back/glsl/padded.py):
# a gap ``fxc_gap0`` before a member, so that WGSL places it where std140 does, and a pad
# ``fxc_pad0`` at the end of a padded struct, so that its WGSL size is std140's. naga writes
# them ``fxc_gap0_``. No HLSL name is spelled so (the GLSL namer gives a user's ``fxc_`` name
# a ``_fx`` suffix); the manifest leaves them out, and a struct's size ends at its last
# member that is not one of them (as glsl450's does).
GAP, PAD = "fxc_gap", "fxc_pad"
_PADDING = re.compile(f"(?:{GAP}|{PAD})" + r"[0-9]+_?")


def is_padding(name: str) -> bool:
    """Whether a member of this name (in the GLSL, SPIR-V or naga's WGSL) is a gap or pad."""
    return _PADDING.fullmatch(name) is not None


def up(n: int, a: int) -> int:
    """``n`` rounded up to a multiple of ``a``."""
    return (n + a - 1) // a * a


def vector(n: int, scalar: int = 4) -> Layout:
    """A vector of ``n`` scalars of ``scalar`` bytes (``n == 1``: the scalar)."""
    return n * scalar, scalar * (1 if n == 1 else 2 if n == 2 else 4)


def array(elem: Layout, n: int, rules: str) -> tuple[int, int, int]:
    """(size, alignment, stride) of ``n`` elements of layout ``elem``; a matrix is the array
    of its columns."""
    size, align = elem
    if rules == STD140:
        align = up(align, 16)
    stride = up(size, align)
    return stride * n, align, stride


def struct(members: Iterable[Layout], rules: str) -> tuple[int, int, list[int]]:
    """(size, alignment, member offsets) of a struct of members of these layouts."""
    offsets: list[int] = []
    end, align = 0, 4
    for size, a in members:
        offsets.append(up(end, a))
        end = offsets[-1] + size
        align = max(align, a)
    if rules == STD140:
        align = up(align, 16)
    return up(end, align), align, offsets
