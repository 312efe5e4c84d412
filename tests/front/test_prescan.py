"""The type-name pre-scan (fxc/front/typenames.py) searches ``struct``/``typedef`` as literals
and tests their word boundaries itself: it must find what the ``\\b`` patterns find."""
from __future__ import annotations

import random
import re

from fxc.front import typenames

STRUCT = re.compile(r"\bstruct\s+([A-Za-z_]\w*)")
TYPEDEF = re.compile(r"\btypedef\b")
PIECES = ["struct", "typedef", " ", "\n", "\t", "x", "_", "9", "é", "Ω", ";", "{", "}", "[2]",
          "S", "float4", "mystruct", "typedefs", "é struct", "struct struct A", "xstruct"]


def test_literal_search_finds_what_the_word_boundary_patterns_find():
    rnd = random.Random(12)
    for _ in range(3000):
        text = "".join(rnd.choice(PIECES) for _ in range(rnd.randrange(1, 14)))
        assert typenames._bounded(typenames._STRUCT_NAME, text, 1) == STRUCT.findall(text), text
        assert typenames._bounded(typenames._TYPEDEF, text, 0) == \
            [m.end() for m in TYPEDEF.finditer(text)], text


def test_a_struct_name_inside_a_longer_word_is_not_one():
    # `xstruct struct A`: the first `struct` is part of a word; the second declares A
    assert typenames.prescan_type_names("xstruct struct A { float a; };") == {"A"}
    assert typenames.prescan_type_names("mystruct B; éstruct C; typedefs D; typedef float E;") \
        == {"E"}
