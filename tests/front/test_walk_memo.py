"""``ast.walk`` of a function reuses the node list of its first walk (fxc/front/ast.py): the
same nodes in the same order, each function's tree flattened once per compile however many
stages and passes walk it (counted), and the memo stays bounded."""
from __future__ import annotations

import pathlib

from fxc import api
from fxc.front import ast as A

BLOOM = str(pathlib.Path(__file__).resolve().parents[2] / "samples" / "bloom.fx")


def _functions(module: A.Module) -> list[A.Function]:
    return [n for n in module.items if isinstance(n, A.Function)]


def test_a_memoised_walk_is_the_plain_walk():
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    fns = _functions(comp.module)
    assert len(fns) >= 5
    for f in fns:
        plain = list(A._walk(f))
        assert [id(n) for n in A.walk(f)] == [id(n) for n in plain]
        assert [id(n) for n in A.walk(f)] == [id(n) for n in plain]       # from the memo
        assert plain[0] is f and len(plain) > 1


def test_each_function_is_flattened_once_per_compile(monkeypatch):
    A._FLAT.clear()
    flattened: list[int] = []
    real = A._walk

    def counting(node):
        if type(node) is A.Function:
            flattened.append(id(node))
        return real(node)
    monkeypatch.setattr(A, "_walk", counting)
    walks = []
    memo = A.walk

    def counting_walk(node):
        if type(node) is A.Function:
            walks.append(id(node))
        return memo(node)
    monkeypatch.setattr(A, "walk", counting_walk)
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    effect = api.build(comp)
    for t in effect.techniques:
        for p in t.passes:
            api.compile_pass(comp, t.name, p.name, "glsl330")
    assert len(flattened) == len(set(flattened))          # never twice
    assert len(walks) >= 4 * len(flattened) > 0           # the stages walk them many times


def test_the_memo_is_bounded(monkeypatch):
    monkeypatch.setattr(A, "FLAT_MAX", 3)
    A._FLAT.clear()
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    for f in _functions(comp.module):
        list(A.walk(f))
        assert len(A._FLAT) <= 3
    A._FLAT.clear()
