"""HLSL's ``#pragma warning(...)``: which of fxc's warnings a source disables, makes errors or
shows once, from the pragma's line on.

Input:  the text between the pragma's parentheses (``disable: 3206``, ``error: W0401; once:
        3206 3206``), as the preprocessor reads it (fxc/front/pp_directives.py), and later each
        warning a stage reports, with its offset in the expanded text (``Diagnostics.add``).
Output: ``parse``: the rules of one pragma, ``(action, fxc codes)`` each, and the numbers it
        could not map; ``action_at``: what the rules in force at an offset say of a code
        ('disable', 'error', 'once' or 'default').

Invariants:
- The syntax is fxc.exe's (Microsoft, "warning pragma Directive", HLSL): ``#pragma warning(
  specifier : numbers [; specifier : numbers ...])``, specifiers ``disable``, ``default``,
  ``error``, ``once`` and the levels ``1``-``4`` (which, as in fxc.exe, turn the warning back
  on: 'default' here). HLSL has no ``push``/``pop`` (the same page: "does not support the push
  and pop functionality"): they are a malformed pragma, warned about, not silently taken.
- A number is fxc.exe's (``3206``, written ``X3206`` in its messages) mapped through ``FXC_EXE``
  to fxc's code, or fxc's own warning code (``W0401``, taken by its form: one fxc has no
  warning of is never matched). ``FXC_EXE`` holds only numbers whose meaning is known to be
  the fxc warning's; any other is named in a note (once per number, a note: it does not
  fail ``-W``), never dropped without a word.
- A rule applies from the pragma's place in the expanded text on (a warning at an earlier
  line is reported as before), as fxc.exe reads the file top to bottom; the last rule naming
  a code wins. A warning given with no offset (an ``Origin``: a later stage's) gets the
  rules in force at the end of the file.
"""
from __future__ import annotations

import re

# fxc.exe's warning number -> fxc's code, for the numbers whose meaning matches (checked
# against fxc.exe's message text): X3206 "implicit truncation of vector type".
FXC_EXE: dict[int, str] = {
    3206: "W0401",
}

_ACTIONS = {"disable": "disable", "default": "default", "error": "error", "once": "once",
            "1": "default", "2": "default", "3": "default", "4": "default"}

Rule = tuple[str, tuple[str, ...]]          # (action, fxc codes)


def parse(inner: str, codes: dict[str, str]) -> tuple[list[Rule], list[str], str | None]:
    """(the rules, the numbers no fxc warning matches, what is malformed or None) of the text
    inside ``#pragma warning( ... )``; ``codes``: fxc's diagnostic codes."""
    rules: list[Rule] = []
    unmapped: list[str] = []
    text = inner.strip()
    if not (text.startswith("(") and text.endswith(")")):
        return [], [], "expected '(' specifier ':' numbers ')'"
    for part in text[1:-1].split(";"):
        if not part.strip():
            continue
        spec, colon, numbers = part.partition(":")
        action = _ACTIONS.get(spec.strip().lower())
        if action is None:
            return [], [], (f"unknown specifier '{spec.strip()}' (disable, default, error, once "
                            "or a level 1-4; HLSL has no push or pop)")
        if not colon or not numbers.split():
            return [], [], f"'{spec.strip()}' names no warning number"
        mapped: list[str] = []
        for n in numbers.split():
            code = _code(n, codes)
            if code is None:
                if not re.fullmatch(r"[A-Za-z]?\d+", n):
                    return [], [], f"'{n}' is not a warning number"
                unmapped.append(n)
            else:
                mapped.append(code)
        if mapped:
            rules.append((action, tuple(mapped)))
    return rules, unmapped, None


def _code(n: str, codes: dict[str, str]) -> str | None:
    # fxc's own code by its form, not by the table: the modules that add their warnings to
    # ``codes`` (fxc/sema, fxc/ir) are imported after the preprocessor in a new process, so
    # a lookup made the pragma's meaning (and the cache entry it recorded) depend on what
    # the process had imported before (a warm server's, a batch's second effect's)
    if re.fullmatch(r"W\d{4}", n.upper()):
        return n.upper()
    m = re.fullmatch(r"[Xx]?(\d+)", n)
    return FXC_EXE.get(int(m.group(1))) if m else None


def action_at(rules: list[tuple[int, Rule]], code: str, offset: int | None) -> str:
    """What the rules placed at or before ``offset`` (all of them for None) say of ``code``."""
    action = "default"
    for at, (what, named) in rules:
        if offset is not None and at > offset:
            break
        if code in named:
            action = what
    return action
