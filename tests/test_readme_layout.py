"""README's "How it is built" table matches the tree, and the tests mirror the packages
(issue 8: a newcomer finds a module by its name there, so a moved, renamed or new file must
show in the table).

Checked on README.md and fxc/: every path in a row's first column exists; every file or
folder a row names in its second column (``name.py``, ``name.lark``, ``name.cfg``, ``sub/``)
exists in that row's folder or in one of its subfolders (``fxc/...`` paths from the root);
every folder of fxc/ has its own row and every module of fxc/ is named by some row.
"""
from __future__ import annotations

import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "fxc"
NAMED = re.compile(r"`((?:[\w.]+/)*[\w.]+\.(?:py|lark|cfg)|\w+/)`")


def table(readme: str) -> list[tuple[list[str], str]]:
    """(first-column paths, second-column text) of each row of the section's table."""
    sec = readme[readme.index("## How it is built"):]
    nxt = sec.find("\n## ", 5)
    sec = sec if nxt < 0 else sec[:nxt]
    rows = [line.split("|") for line in sec.splitlines() if line.startswith("| `")]
    return [(re.findall(r"`([^`]+)`", r[1]), "|".join(r[2:-1])) for r in rows]


def problems(root: pathlib.Path, readme: str) -> list[str]:
    out: list[str] = []
    named: set[pathlib.Path] = set()
    for where, what in table(readme):
        for w in where:
            p = root / w
            if not p.exists():
                out.append(f"row {w}: no such path")
                continue
            named.add(p.resolve())
            if not p.is_dir():
                continue
            for n in NAMED.findall(what):
                at = root / n if n.startswith("fxc/") else p / n
                hits = [at] if at.exists() else [q for q in p.rglob(pathlib.Path(n).name)
                                                 if "__pycache__" not in q.parts]
                if not hits:
                    out.append(f"row {w}: names {n}, which is not there")
                named.update(h.resolve() for h in hits)
    pkg = root / "fxc"
    for d in sorted(q for q in pkg.iterdir() if q.is_dir() and q.name != "__pycache__"):
        if d.resolve() not in named:
            out.append(f"folder {d.relative_to(root)}/ has no row")
    for f in sorted(pkg.rglob("*")):
        if f.suffix in (".py", ".lark", ".cfg") and f.name != "__init__.py" \
                and "__pycache__" not in f.parts and f.resolve() not in named:
            out.append(f"{f.relative_to(root)} is named by no row")
    return out


def test_the_readme_table_matches_the_tree():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert len(table(readme)) >= 10
    assert problems(ROOT, readme) == []


def test_the_check_finds_a_stale_table(tmp_path):
    (tmp_path / "fxc" / "front").mkdir(parents=True)
    (tmp_path / "fxc" / "ir").mkdir()
    (tmp_path / "fxc" / "front" / "parse.py").write_text("")
    (tmp_path / "fxc" / "front" / "lexer.py").write_text("")
    (tmp_path / "fxc" / "api.py").write_text("")
    readme = ("## How it is built\n\n| where | what |\n|---|---|\n"
              "| `fxc/front/` | `parse.py`, `gone.py` |\n| `fxc/old.py` | moved |\n")
    assert problems(tmp_path, readme) == [
        "row fxc/front/: names gone.py, which is not there", "row fxc/old.py: no such path",
        "folder fxc/ir/ has no row", "fxc/api.py is named by no row",
        "fxc/front/lexer.py is named by no row"]


def unmirrored(root: pathlib.Path) -> list[str]:
    """Each package under fxc/ (a folder with ``__init__.py``) without its tests: a folder of
    the same path under tests/ (fxc/sema -> tests/sema), or, for a subpackage, a test module
    named for it in its parent's tests folder (fxc/back/tools -> tests/back/test_tools.py)."""
    out = []
    for init in sorted((root / "fxc").rglob("__init__.py")):
        rel = init.parent.relative_to(root / "fxc")
        if not rel.parts or "__pycache__" in rel.parts:
            continue
        tests = root / "tests" / rel
        if tests.is_dir() and any(tests.glob("test_*.py")):
            continue
        if len(rel.parts) > 1 and (tests.parent / f"test_{rel.name}.py").exists():
            continue
        out.append(f"fxc/{rel.as_posix()}")
    return out


def test_the_tests_mirror_the_packages(tmp_path):
    assert unmirrored(ROOT) == []
    # the check can fail
    for pkg in ("fxc/ir", "fxc/back/tools", "fxc/back/glsl"):
        (tmp_path / pkg).mkdir(parents=True)
        (tmp_path / pkg / "__init__.py").write_text("")
    (tmp_path / "tests" / "back").mkdir(parents=True)
    (tmp_path / "tests" / "back" / "test_tools.py").write_text("")
    assert unmirrored(tmp_path) == ["fxc/back/glsl", "fxc/ir"]
