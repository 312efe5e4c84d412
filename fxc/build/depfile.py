"""Make/Ninja depfiles: ``target1 target2: dep1 dep2 ...``.

Input:  the files a compile produced and every file it read (the effect, each include, the
        textures where the command reads them).
Output: the text of a depfile both GNU Make and Ninja read (``-MD -MF out.d``/``--depfile``).

Invariants:
- Escaping follows what GCC writes and Ninja's depfile parser accepts: a space or ``#`` is
  escaped with a backslash, ``$`` is doubled; a backslash before a space is doubled too. A
  name with a newline cannot be written in Make syntax and is an error for the caller.
- Dependencies are listed once each, in the order they were read (the effect first).
- Every dependency also gets an empty rule of its own (GCC's ``-MP``), so deleting an include
  makes the next build recompile instead of failing with "no rule to make target". In a
  depfile of several rules (a batch) they come once each, after every rule (Ninja's parser
  takes no new dependency after them).
"""
from __future__ import annotations

from collections.abc import Iterable


def escape(path: str) -> str:
    if "\n" in path or "\r" in path:
        raise ValueError(f"a file name with a newline cannot go in a depfile: {path!r}")
    out: list[str] = []
    for i, ch in enumerate(path):
        if ch == " " or ch == "#":
            # backslashes right before the space are doubled, then the space escaped
            n = 0
            while out and out[-1] == "\\" and n < i:
                out.pop()
                n += 1
            out.append("\\" * (2 * n) + "\\" + ch)
        elif ch == "$":
            out.append("$$")
        else:
            out.append(ch)
    return "".join(out)


def depfile_rules(rules: Iterable[tuple[Iterable[str], Iterable[str]]]) -> str:
    """The rules of one depfile (one per input: a single compile's has one), then the empty
    rules of every dependency, once each, after all of them. Ninja reads several rules when
    their targets are the build edge's outputs and takes their dependencies together; it
    refuses a new dependency once an empty rule has named a target it already had as a
    dependency ("inputs may not also have inputs"), so the empty rules go last, never between
    two rules."""
    lines: list[str] = []
    seen: dict[str, None] = {}
    for targets, deps in rules:
        mine: dict[str, None] = dict.fromkeys(deps)
        seen.update(mine)
        tlist = [escape(t) for t in targets]
        if not tlist:
            raise ValueError("a depfile needs at least one target")
        lines.append(" ".join(tlist) + ":" + "".join(f" \\\n  {escape(d)}" for d in mine))
    if not lines:
        raise ValueError("a depfile needs at least one target")
    lines += [f"{escape(d)}:" for d in seen]
    return "\n\n".join(lines) + "\n"


def write_depfile(path: str, rules: list[tuple[list[str], list[str]]], read: list[str]) -> None:
    """Write the depfile of ``rules`` to ``path``, only where its text changed, never over one
    of the files the command ``read``; an ``FxcError`` (E0507) where it cannot be written
    (``fxc compile`` and ``fxc render`` say it the same way)."""
    from fxc.build.outputs import check_not_read, write_if_changed
    from fxc.diagnostics import Diagnostics, FxcError
    try:
        check_not_read(path, read)
        # ValueError: a path Make syntax cannot spell (a newline), from depfile_rules
        write_if_changed(path, depfile_rules(rules))
    except (OSError, ValueError) as e:
        d = Diagnostics()
        d.error("E0507", f"cannot write depfile '{path}': {getattr(e, 'strerror', None) or e}")
        raise FxcError(d) from None
