"""The pipeline's one direction (DESIGN.md, STYLE.md rule 1), asserted on the import graph.

- runtime/ consumes only the effect model: it may import fxc.effect, fxc.program,
  fxc.diagnostics, fxc.source and the public facade fxc.api, never the front end or lowering.
- back ends (fxc/emit, fxc/tools) never import the front end (preprocess, parse, ast transforms).
"""
from __future__ import annotations

import ast
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
RUNTIME_ALLOWED = {"fxc", "fxc.effect", "fxc.program", "fxc.diagnostics", "fxc.source", "fxc.api",
                   "fxc.runtime"}
FRONT_END = {"fxc.preprocess", "fxc.parse"}


def imports_of(path: pathlib.Path, package: str) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # resolve relative imports against the module's package
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            out.add(mod)
            out.update(f"{mod}.{a.name}" for a in node.names if mod in ("fxc", "fxc.runtime"))
    return out


def fxc_modules(names: set[str]) -> set[str]:
    return {n for n in names if n == "fxc" or n.startswith("fxc.")}


def test_runtime_imports_only_the_effect_model():
    files = sorted((ROOT / "runtime").rglob("*.py"))
    assert files, "runtime/ has no modules"
    for f in files:
        used = fxc_modules(imports_of(f, "fxc.runtime"))
        bad = {m for m in used if not any(m == a or m.startswith(a + ".") and a != "fxc"
                                          for a in RUNTIME_ALLOWED)}
        bad = {m for m in bad if not m.startswith("fxc.runtime")}
        assert not bad, f"{f.relative_to(ROOT)} imports {sorted(bad)}"


def test_back_ends_do_not_import_the_front_end():
    for sub in ("emit", "tools"):
        for f in sorted((ROOT / "fxc" / sub).rglob("*.py")):
            used = fxc_modules(imports_of(f, f"fxc.{sub}"))
            assert not (used & FRONT_END), f"{f.relative_to(ROOT)} imports {sorted(used & FRONT_END)}"
