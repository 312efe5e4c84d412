"""``json_text.dumps_indent2`` spells what ``json.dumps(value, indent=2)`` spells, byte for
byte, on plain data of every shape (hypothesis draws it) and on what it hands back to json
(non-str keys, NaN, subclasses, cycles)."""
from __future__ import annotations

import collections
import json
import math

from hypothesis import given, settings, strategies as st

from fxc.build import json_text
from fxc.build.json_text import dumps_indent2

_SCALARS = (st.none() | st.booleans() | st.integers() | st.floats()
            | st.text(alphabet=st.characters(), max_size=12))
_PLAIN = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=4)
                      | st.tuples(inner, inner)
                      | st.dictionaries(st.text(max_size=6), inner, max_size=4), max_leaves=30)


@settings(max_examples=400, deadline=None)
@given(_PLAIN)
def test_plain_data_is_spelled_as_json_spells_it(value):
    assert dumps_indent2(value) == json.dumps(value, indent=2)


@settings(max_examples=200, deadline=None)
@given(_PLAIN, st.integers(min_value=1, max_value=3))
def test_nested_depth_levels_in_is_json_with_every_line_break_indented(value, depth):
    # what the manifest's programs_text asks for (depth 1); NaN's fallback to json too
    want = json.dumps(value, indent=2).replace("\n", "\n" + "  " * depth)
    assert dumps_indent2(value, depth) == want
    assert dumps_indent2([value, math.nan], depth) == json.dumps(
        [value, math.nan], indent=2).replace("\n", "\n" + "  " * depth)


def test_what_json_spells_its_own_way_is_json_s():
    class Number(int):
        def __repr__(self) -> str:
            return "not json's spelling"
    odd = [{1: "int key", None: 2, 2.5: True}, [math.nan, math.inf, -math.inf],
           collections.OrderedDict(b=1, a=[]), Number(7), {"s": "\u00e9\n\"\\\x00"}]
    for value in odd:
        assert dumps_indent2(value) == json.dumps(value, indent=2)
    cycle: list = []
    cycle.append(cycle)
    try:
        json.dumps(cycle, indent=2)
    except ValueError as e:
        want = str(e)
    try:
        dumps_indent2(cycle)
    except ValueError as e:
        assert str(e) == want
    else:
        raise AssertionError("a cycle must fail as json fails")


def test_a_manifest_s_programs_are_spelled_without_json_s_encoder(monkeypatch):
    # the common case never reaches json.dumps (which is what made it slow)
    programs = [{"technique": "T", "pass": "P", "stages": {"vertex": {"file": "T_P.vert"}},
                 "uniforms": [{"name": "World", "d3d": {"registers": [0, 4], "set": None}}],
                 "half_pixel_offset": True, "samplers": [], "scale": 0.5}]
    want = json.dumps(programs, indent=2)
    monkeypatch.setattr(json_text.json, "dumps", None)
    assert dumps_indent2(programs) == want
