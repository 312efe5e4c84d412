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


def test_a_flattened_function_is_its_walk_however_deep():
    """``_flatten`` (a function's kept walk, by recursion) gives ``_walk``'s pre-order, also
    past the depth where it hands subtrees to ``_walk`` (a long ``+`` chain is that deep)."""
    terms = " + ".join(f"x * {i}" for i in range(3 * A._FLAT_DEPTH))
    src = (f"float f(float x) {{ return {terms}; }}\n"
           "float4 main(float4 c : COLOR) : COLOR { return f(c.x); }\n")
    comp = api.front_end(src, path="deep.fx")
    fns = _functions(comp.module) + _functions(api.front_end(BLOOM, defines={},
                                                             include_dirs=[]).module)
    for f in fns:
        assert [id(n) for n in A._flatten(f)] == [id(n) for n in A._walk(f)], f.name
    deep = A._flatten(fns[0])
    assert len(deep) > 6 * A._FLAT_DEPTH


def test_each_function_is_flattened_once_per_compile(monkeypatch):
    A._FLAT.clear()
    flattened: list[int] = []
    real = A._flatten

    def counting(node):
        if type(node) is A.Function:
            flattened.append(id(node))
        return real(node)
    monkeypatch.setattr(A, "_flatten", counting)
    walks = []
    memo = A.nodes            # (walk asks it too)

    def counting_nodes(node):
        if type(node) is A.Function:
            walks.append(id(node))
        return memo(node)
    monkeypatch.setattr(A, "nodes", counting_nodes)
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    effect = api.build(comp)
    for t in effect.techniques:
        for p in t.passes:
            api.compile_pass(comp, t.name, p.name, "glsl330")
    assert len(flattened) == len(set(flattened))          # never twice
    assert len(walks) >= 4 * len(flattened) > 0           # the stages walk them many times


def test_nodes_of_classes_are_the_walks_nodes_of_those_classes_in_walk_order():
    """``Nodes.of`` (the subsets the checks and the builder read instead of every node) is
    the plain walk filtered by class, in walk order, for one class or several, kept."""
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    seen: set[type] = set()
    for f in _functions(comp.module):
        plain = list(A._walk(f))
        kinds = sorted({type(n) for n in plain}, key=lambda c: c.__name__)
        seen.update(kinds)
        nodes = A.nodes(f)
        assert A.nodes(f) is nodes                          # kept with the walk
        for classes in [(k,) for k in kinds] + [(A.Call, A.Variable, A.Assign),
                                                (A.Ident, A.Block), (A.Discard,)]:
            want = [id(n) for n in plain if type(n) in classes]
            assert [id(n) for n in nodes.of(classes)] == want, classes
            assert nodes.of(classes) is nodes.of(classes)
    assert {A.Call, A.Variable, A.Ident, A.Block} <= seen
    body = A.nodes(_functions(comp.module)[0].body)         # any other node: not kept
    assert [id(n) for n in body.all] == [id(n) for n in A._walk(_functions(comp.module)[0].body)]


def test_the_memo_is_bounded(monkeypatch):
    monkeypatch.setattr(A, "FLAT_MAX", 3)
    A._FLAT.clear()
    comp = api.front_end(BLOOM, defines={}, include_dirs=[])
    for f in _functions(comp.module):
        list(A.walk(f))
        assert len(A._FLAT) <= 3
    A._FLAT.clear()
