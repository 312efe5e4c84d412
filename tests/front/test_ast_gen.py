"""The AST's node classes come from one table (fxc/front/ast.cfg through fxc/front/ast_gen.py)
and behave as the ``@dataclass(frozen=True, slots=True)`` classes they replace."""
from __future__ import annotations

import copy
import dataclasses
import pickle

import pytest

from fxc.front import ast, ast_gen
from fxc.diagnostics import Diagnostics
from fxc.front.parse import parse
from fxc.source import Preprocessed, SourceMap, Span

S = Span(3, 7)


def test_the_checked_in_module_is_what_the_table_generates():
    want = ast_gen.generate(ast_gen.CFG.read_text(encoding="utf-8"))
    assert ast_gen.OUT.read_text(encoding="utf-8") == want, \
        "fxc/front/ast_nodes.py is stale: run `python -m fxc.front.ast_gen`"


def test_every_table_node_is_a_class_with_its_fields_in_order():
    sections = ast_gen.parse(ast_gen.CFG.read_text(encoding="utf-8"))
    nodes = [n for s in sections for n in s.items if isinstance(n, ast_gen.NodeSpec)]
    assert len(nodes) >= 50
    for spec in nodes:
        cls = getattr(ast, spec.name)
        assert [f.name for f in dataclasses.fields(cls)] == [f.name for f in spec.fields]
        assert cls.__slots__ == cls.__match_args__ == tuple(f.name for f in spec.fields)
        assert issubclass(cls, ast.Node)


def test_nodes_behave_as_frozen_slotted_dataclasses():
    a, b = ast.IntLit(S, 1), ast.IntLit(S, 1, "")
    assert a == b and hash(a) == hash(b) and a != ast.IntLit(S, 2)
    assert a != ast.FloatLit(S, 1.0, "1")              # another class is never equal
    assert repr(a) == "IntLit(span=Span(start=3, end=7), value=1, suffix='')"
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.value = 3                                     # type: ignore[misc]
    with pytest.raises(AttributeError):
        a.other = 1                                     # type: ignore[attr-defined]
    with pytest.raises(TypeError):
        ast.IntLit(S)                                   # type: ignore[call-arg]
    assert dataclasses.is_dataclass(a)
    assert dataclasses.replace(a, value=5) == ast.IntLit(S, 5)
    assert dataclasses.asdict(ast.Break(S)) == {"span": {"start": 3, "end": 7}}
    assert pickle.loads(pickle.dumps(a)) == a and copy.deepcopy(a) == a
    match ast.Binary(S, "+", a, b):
        case ast.Binary(_, op, ast.IntLit(_, 1), _):
            assert op == "+"
        case _:
            raise AssertionError("match by position failed")


def test_compare_false_and_repr_false_fields_are_honoured():
    v1 = ast.Variable(S, "x", ast.TypeRef(S, "float"), name_span=Span(0, 1))
    v2 = ast.Variable(S, "x", ast.TypeRef(S, "float"), name_span=Span(5, 6))
    assert v1 == v2 and hash(v1) == hash(v2)           # name_span: compare=False
    assert "name_span=Span(start=0" in repr(v1)
    m = ast.Module((), None)                            # type: ignore[arg-type]
    assert "source_map" not in repr(m)                  # source_map: repr=False
    assert [f.default for f in dataclasses.fields(ast.Module)][2:] == [(), "<input>"]


def test_a_parsed_tree_walks_and_round_trips_through_pickle():
    src = ("float4 PS(float2 uv : TEXCOORD0) : COLOR { return float4(uv, 0, 1); }\n"
           "technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    d = Diagnostics()
    m = parse(Preprocessed(src, SourceMap.identity(src, "x.fx")), d)
    assert not d.items
    kinds = {type(n).__name__ for n in ast.walk(m)}
    assert {"Module", "Function", "Param", "Return", "Constructor", "Technique", "Pass",
            "StateAssign", "CompileExpr"} <= kinds
    again = pickle.loads(pickle.dumps(m.items))
    assert again == m.items


@pytest.mark.parametrize("bad, why", [
    ("Foo\n    span Span\n", "expected 'name: type"),
    ("Foo\n    a: int = 1\n    b: int\n", "without a default after"),
    ("Foo\n    a: int [hash=False]\n", "unknown flag"),
    ("    a: int\n", "outside a node"),
    ("Foo\n    a: int\n    | late doc\n", "docstring must come before"),
])
def test_a_bad_table_line_is_reported_with_its_line(bad, why):
    with pytest.raises(ast_gen.SpecError, match=why) as e:
        ast_gen.parse(bad)
    assert str(e.value).startswith("ast.cfg:")
