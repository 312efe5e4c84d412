"""Type names known before parsing (C's "lexer hack"): built-in HLSL types and the
struct/typedef names a pre-scan finds in the text.

Input:  a name (``is_builtin_type``) or the preprocessed text (``prescan_type_names``).
Output: whether a name is a built-in type; the frozenset of user type names in the text.
Invariants:
- ``_names.user_types`` is the one piece of mutable state: the names of the text being parsed,
  set by ``fxc.front.parse`` under its lock and read by the lexer and the error reporter.
- The pre-scan ignores comments and strings, so a word there never becomes a type.
"""
from __future__ import annotations

import re
from collections.abc import Iterable

from fxc.codecache import regex

# --------------------------------------------------------------------------------------------
# Type names

_SCALARS = ("bool", "int", "uint", "dword", "half", "float", "double", "min16float",
            "min10float", "min16int", "min12int", "min16uint", "int64_t", "uint64_t",
            "float16_t", "int16_t", "uint16_t")
_NUMERIC_TYPE = regex(r"(?:%s)(?:[1-4](?:x[1-4])?)?\Z" % "|".join(_SCALARS))

# HLSL object and effect types (case as written in D3D10+ code).
_OBJECT_TYPES = frozenset("""
void vector matrix string
SamplerState SamplerComparisonState sampler_state_t
Texture1D Texture1DArray Texture2D Texture2DArray Texture2DMS Texture2DMSArray Texture3D
TextureCube TextureCubeArray Buffer RWBuffer RWTexture1D RWTexture1DArray RWTexture2D
RWTexture2DArray RWTexture3D StructuredBuffer RWStructuredBuffer ByteAddressBuffer
RWByteAddressBuffer AppendStructuredBuffer ConsumeStructuredBuffer
PointStream LineStream TriangleStream InputPatch OutputPatch
GeometryShader HullShader DomainShader ComputeShader
BlendState DepthStencilState RasterizerState DepthStencilView RenderTargetView
""".split())
# D3D9 effect object types are case-insensitive (`texture`, `Texture`, `sampler2D`, `VertexShader`).
_CI_TYPES = frozenset("""
texture texture1d texture2d texture3d texturecube sampler sampler1d sampler2d sampler3d
samplercube vertexshader pixelshader stateblock
""".split())

# Searched as literals, their word boundaries tested on the match (``_word_at``): a pattern
# that starts with ``\b`` makes Python's re try every offset of the text (1.8 ms for the
# samples' 48 KB, where the literal's fast search takes 0.03 ms).
_STRUCT_NAME = regex(r"struct\s+([A-Za-z_]\w*)")
_TYPEDEF = regex(r"typedef")
_WORD = regex(r"[A-Za-z_]\w*")


def type_name_candidates(user: Iterable[str]) -> list[str]:
    """The type names a misspelt one is compared with for a 'did you mean' hint: the numeric
    types of the common bases in every size, the object types, the user's types (``user``:
    the parser's prescan of the text it parses, the checker's structs and typedefs of the
    module it checks: the prescan is of whatever text was parsed last)."""
    sizes = ("", "2", "3", "4", "2x2", "3x3", "4x4", "3x4", "4x3")
    numeric = [f"{b}{n}" for b in ("float", "half", "int", "uint", "bool", "double") for n in sizes]
    return numeric + sorted(_OBJECT_TYPES) + sorted(_CI_TYPES) + sorted(user)


def is_builtin_type(name: str) -> bool:
    return (name in _OBJECT_TYPES or name.lower() in _CI_TYPES
            or _NUMERIC_TYPE.match(name) is not None)


# Strings as an unrolled loop ("[^"\\]*(\\.[^"\\]*)*"): an alternation inside a repetition
# makes Python's re keep one backtracking frame per character (a 1 MB string took 360 MB).
_COMMENT_OR_STRING = regex(r'//[^\n]*|/\*.*?\*/|"[^"\\\n]*(?:\\.[^"\\\n]*)*"', re.S)


def prescan_type_names(text: str) -> frozenset[str]:
    """Names declared by ``struct X`` or ``typedef ... X;`` anywhere in ``text`` (comments
    and strings do not count: text that skipped the preprocessor may still have them)."""
    if "/" in text or '"' in text:
        text = _COMMENT_OR_STRING.sub(" ", text)
    names = set(_bounded(_STRUCT_NAME, text, 1))
    for pos in _bounded(_TYPEDEF, text, 0):
        semi = text.find(";", pos)
        brace = text.find("{", pos)
        if brace != -1 and (semi == -1 or brace < semi):   # typedef struct {...} Name;
            close = text.find("}", brace)
            semi = text.find(";", close) if close != -1 else -1
        if semi == -1:
            continue
        chunk = re.sub(r"\[[^\]]*\]", "", text[pos:semi].rsplit("}", 1)[-1])
        words = _WORD.findall(chunk)
        if words:
            names.add(words[-1])
    return frozenset(names)


def _word_at(text: str, i: int) -> bool:
    """Whether ``text[i]`` is a word character as re's ``\\w`` reads it (0 <= i < len)."""
    c = text[i]
    return c.isalnum() or c == "_"


def _bounded(pattern: re.Pattern[str], text: str, group: int) -> list:
    """The matches of ``pattern`` that start a word, as ``\\b`` + pattern would find them:
    group 1's texts (``_STRUCT_NAME``); or, for ``group`` 0, the end offsets of the matches
    that are also a whole word (``\\btypedef\\b``)."""
    out: list = []
    pos = 0
    n = len(text)
    search = pattern.search
    while (m := search(text, pos)) is not None:
        start, end = m.span()
        if (start and _word_at(text, start - 1)) or (not group and end < n and _word_at(text, end)):
            pos = start + 1          # no match here: the next may start inside this one
            continue
        out.append(m.group(group) if group else end)
        pos = end
    return out


class _TypeNames:
    """The struct/typedef names of the text being parsed (set under ``fxc.front.parse._lock``)."""

    def __init__(self) -> None:
        self.user_types: frozenset[str] = frozenset()


_names = _TypeNames()
