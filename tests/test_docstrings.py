"""Every fxc module opens with a docstring that says what it takes, what it gives and what
stays true (STYLE.md; issue 8: a newcomer reads a module's first lines, not its body).

Checked on the source tree: each module under fxc/ (package ``__init__`` files describe their
folder, ``__main__`` only calls the CLI, and fxc/front/ast_nodes.py is generated from
ast.cfg, so those three are exempt) has a docstring with an ``Input:`` and an ``Output:``
line, and names its invariants. The modules listed in ``INVARIANTS_IN_PROSE`` state theirs
under other words (rules, conventions, "always") and are to be given the heading; the list
must shrink, never grow: a new module without one fails, and so does a listed module that
has gained one (take it off the list).
"""
from __future__ import annotations

import ast
import pathlib
import re

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "fxc"
EXEMPT = {"__init__.py", "__main__.py"}
GENERATED = {"fxc/front/ast_nodes.py"}

INVARIANTS_IN_PROSE: set[str] = set()


def checked_modules() -> dict[str, str]:
    """Path (relative, '/') -> docstring of every module the rule applies to."""
    out = {}
    for p in sorted(PKG.rglob("*.py")):
        rel = p.relative_to(ROOT).as_posix()
        if "__pycache__" in p.parts or p.name in EXEMPT or rel in GENERATED:
            continue
        out[rel] = ast.get_docstring(ast.parse(p.read_text(encoding="utf-8"))) or ""
    return out


def missing(doc: str) -> list[str]:
    """What a module docstring lacks: an ``Input:`` line, an ``Output:`` line, invariants."""
    want = {"Input": r"^\s*Inputs?:", "Output": r"^\s*Outputs?:", "Invariants": r"Invariants?\b"}
    return [k for k, pat in want.items() if not re.search(pat, doc, re.M)]


def test_every_module_says_its_input_and_output():
    mods = checked_modules()
    assert len(mods) > 150
    bad = {m: miss for m, doc in mods.items() if (miss := [x for x in missing(doc)
                                                          if x != "Invariants"])}
    assert not bad, "module docstrings without Input:/Output: lines: " + repr(bad)


def test_every_module_names_its_invariants_and_the_prose_list_only_shrinks():
    mods = checked_modules()
    without = {m for m, doc in mods.items() if "Invariants" in missing(doc)}
    assert without - INVARIANTS_IN_PROSE == set(), "new modules without invariants"
    assert INVARIANTS_IN_PROSE - without == set(), "these have invariants now: unlist them"


def test_the_check_reads_docstrings_as_written():
    assert missing('Input:  x\nOutput: y\nInvariants: z') == []
    assert missing("Input: x. Output: y") == ["Output", "Invariants"]   # one line is not two
    assert missing("") == ["Input", "Output", "Invariants"]
