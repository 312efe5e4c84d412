"""The pipeline's one direction (DESIGN.md, STYLE.md rule 1), asserted on the import graph.

The graph has one node per module of the ``fxc`` package and an edge for every import of
another fxc module, imports inside functions included (a cycle hidden in a function is still a
cycle); imports under ``if TYPE_CHECKING:`` are annotations only and are not edges. Rules:
- no cycles between modules;
- each folder imports only the layers before it in the pipeline (LAYERS below);
- the runtime consumes only the contracts (effect model, program, diagnostics, source) and the
  public facade ``fxc.api``; the back ends never import the front end.
"""
from __future__ import annotations

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "fxc"

# What each layer may import, besides itself. The order is the pipeline's; "contracts" are the
# plain-data modules every stage shares (and fxc.lazy, the on-first-use import every layer may
# use).
CONTRACTS = {"fxc", "fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.plain", "fxc.program",
             "fxc.effect", "fxc.effect.model", "fxc.lazy"}
LAYERS: dict[str, set[str]] = {
    "fxc.front": {"fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.lazy"},
    "fxc.sema": {"fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.lazy", "fxc.front"},
    "fxc.effect": CONTRACTS | {"fxc.front", "fxc.sema"},
    "fxc.ir": CONTRACTS | {"fxc.front", "fxc.sema", "fxc.effect", "fxc.back"},
    "fxc.back": CONTRACTS | {"fxc.sema", "fxc.front.ast"},
    "fxc.runtime": CONTRACTS | {"fxc.api"},
}
FRONT_END = {"fxc.front.preprocess", "fxc.front.parse", "fxc.front.typenames", "fxc.front.lexer",
             "fxc.front.lalr", "fxc.front.ast_builder", "fxc.front.syntax_errors"}


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict[str, pathlib.Path]:
    return {module_name(p): p for p in sorted(PKG.rglob("*.py")) if "__pycache__" not in p.parts}


def imports_of(path: pathlib.Path, known: set[str]) -> set[str]:
    """Every fxc module ``path`` imports, anywhere in its body; ``from a import b`` counts as
    ``a.b`` when that is a module, else as ``a``."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {id(n) for b in ast.walk(tree) if isinstance(b, ast.If)
                   and isinstance(b.test, ast.Name) and b.test.id == "TYPE_CHECKING"
                   for s in b.body for n in ast.walk(s)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            subs = {f"{mod}.{a.name}" for a in node.names} & known
            out.update(subs or {mod})
    return {m for m in out if m in known and m != name}


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: imports_of(p, set(mods)) for m, p in mods.items()}


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def layer_of(mod: str) -> str | None:
    return next((l for l in LAYERS if mod == l or mod.startswith(l + ".")), None)


def allowed(mod: str, target: str) -> bool:
    layer = layer_of(mod)
    if layer is None or layer_of(target) == layer:
        return True
    # a package's __init__ re-export counts as its layer's contract (fxc.effect -> model)
    return any(target == a or target.startswith(a + ".") for a in LAYERS[layer])


def test_the_graph_sees_in_function_imports():
    g = graph()
    assert "fxc.ir.lower" in g["fxc.api"], "api imports lowering inside a function"
    assert len(g) > 40


def test_no_import_cycles():
    found = cycles(graph())
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_each_layer_imports_only_the_layers_before_it():
    bad = [f"{m} imports {t}" for m, ts in graph().items() for t in sorted(ts) if not allowed(m, t)]
    assert not bad, "\n".join(bad)


def test_back_ends_do_not_import_the_front_end():
    g = graph()
    bad = {m: g[m] & FRONT_END for m in g if m.startswith("fxc.back") and g[m] & FRONT_END}
    assert not bad, bad


def test_a_cycle_is_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
