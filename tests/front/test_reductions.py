"""The parser's reductions (fxc/front/reduce.py, written out by fxc/front/reduce_gen.py): the written-out module is what the grammar
generates, and the written-out functions build the same tree as the generic one, so a
grammar edited without regenerating still parses right (only more slowly)."""
from __future__ import annotations

import pathlib

from fxc.diagnostics import Diagnostics
from fxc.front import lalr as L
from fxc.front import parse as P
from fxc.front import preprocess, reduce, reduce_gen, reductions

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_the_checked_in_module_is_what_the_grammar_generates():
    want = reduce_gen.generate(reduce_gen.grammar_specs())
    got = (ROOT / "fxc" / "front" / "reductions.py").read_text(encoding="utf-8")
    assert got == want, "fxc/front/reductions.py is stale: run `python -m fxc.front.reduce_gen`"


def test_another_grammar_gets_the_generic_reductions(monkeypatch):
    """A written-out reduction splices its children by how the rules below it are shaped,
    which its own key does not say: a grammar other than the generated one (fx.lark edited
    without regenerating) gets no written-out function at all."""
    specs = L.get_table().specs
    assert any(fn in reductions.WRITTEN.values() for fn, _n, _o in L._reductions(specs))
    monkeypatch.setattr(L, "GRAMMAR", "another grammar's")
    assert not any(fn in reductions.WRITTEN.values() for fn, _n, _o in L._reductions(specs))


def test_every_rule_but_the_pass_throughs_is_written_out():
    table = L.get_table()
    generic = [spec for spec, (fn, _n, _o) in zip(table.specs, table.reduces)
               if fn is not reduce._first_child and spec[0] != "start"
               and reduce.spec_key(spec) not in reductions.WRITTEN]
    assert generic == []
    assert len(reductions.WRITTEN) > 300


def _parse_all(monkeypatch, reduces: list) -> list:
    """Every sample and tests/fx effect, and three small texts, parsed with ``reduces``: the
    reprs of their trees and their diagnostics."""
    monkeypatch.setattr(L.get_table(), "reduces", reduces)
    out = []
    files = sorted((ROOT / "samples").glob("*.fx")) + sorted((ROOT / "tests" / "fx").glob("*.fx"))
    assert len(files) > 10
    for path in files:
        d = Diagnostics()
        pp = preprocess.preprocess(path.read_text(encoding="utf-8"), str(path), defines={},
                                   include_dirs=[], diags=d)
        m = P.parse(pp, d)
        out.append((repr(m.items), d.render("caret")))
    # a syntax error and a builder diagnostic (W0201) go the same way in both
    for text in ("float4 f() { return 1 +; }", "float x < string s = \"a\" > = 1;",
                 "technique T { pass P { VertexShader = compile vs_2_0 f(); } }"):
        d = Diagnostics()
        pp = preprocess.preprocess(text, "t.fx", defines={}, include_dirs=[], diags=d)
        m = P.parse(pp, d)
        out.append((repr(m.items), d.render("caret")))
    return out


def _generic_reductions(specs: list) -> list:
    out = []
    for spec in specs:
        fn = reduce.reduction(spec, None)
        out.append((L._unwrap_start(fn) if spec[0] == "start" else fn, len(spec[4]), spec[0]))
    return out


def test_written_out_and_generic_reductions_build_the_same_trees(monkeypatch):
    specs = L.get_table().specs
    written = _parse_all(monkeypatch, L._reductions(specs))
    monkeypatch.undo()
    generic = _parse_all(monkeypatch, _generic_reductions(specs))
    assert written == generic
    assert any("W0201" in diags for _items, diags in written)
    assert any("error[E02" in diags for _items, diags in written)


def test_a_rule_the_module_does_not_know_gets_the_generic_reduction():
    spec = ("var", None, False, False, (("IDENT", True, False), ("SEMICOLON", True, True)))
    assert reduce.spec_key(spec) not in reductions.WRITTEN
    fn = reduce.reduction(spec, reductions.WRITTEN)
    assert fn.__name__ == "generic"
    # and it reduces like the written-out one would: the kept name, the span of both tokens
    from fxc.front.ast_builder import _ToAst
    from fxc.front.tokens import Token
    v = fn([Token("IDENT", "x", 4, 5), Token("SEMICOLON", ";", 5, 6)],
           _ToAst("", Diagnostics()))
    assert (v.value.name, v.start_pos, v.end_pos) == ("x", 4, 6)
