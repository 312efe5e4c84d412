"""The character-count bound that lets ``nesting.too_deep`` skip its token loop
(fxc/front/nesting.py ``depth_bound``): never below the depth the token count reaches, so the
fast answer "not too deep" is the token loop's answer; deep text still gets the located
refusal."""
from __future__ import annotations

import pathlib

import pytest

from fxc.front import nesting as N

ROOT = pathlib.Path(__file__).resolve().parents[2]
TEXTS = [p.read_text() for p in sorted((ROOT / "samples").glob("*.fx"))] + [
    "float f() { return " + "(" * 40 + "1" + ")" * 40 + "; }",
    "void f() { if (a) {} " + "else if (b) {} " * 30 + "}",
    "float x = " + "a ? b : " * 25 + "c;",
    "float y = " + "- " * 50 + "x;",
    "float z = " + " + ".join(["a"] * 700) + ";",
    "float w = !!!~~-+-x ? (a[b[c[d]]]) : {1, {2, {3}}};",
]


@pytest.mark.parametrize("text", TEXTS, ids=range(len(TEXTS)))
def test_the_bound_is_never_below_the_counted_depth(text):
    bound = N.depth_bound(text)
    assert N._count(text, bound) is None              # the tokens never go past it
    # and the bound is not vacuous here: some limit below it is refused by the tokens
    deepest = next(lim for lim in range(bound, -1, -1) if N._count(text, lim) is not None)
    assert deepest < bound


def test_deep_text_is_still_refused_where_the_bound_cannot_clear_it():
    text = "float f() { return " + "(" * 300 + "1" + ")" * 300 + "; }"
    assert N.depth_bound(text) > 256
    got = N.too_deep(text, 256)
    assert got is not None and "brackets" in got[1]
    # the '(' that makes 257 levels: the file's and the body's, then the 255th of the run
    assert got[0] == text.index("((") + 254
