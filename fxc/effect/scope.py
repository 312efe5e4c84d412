"""Which of an effect's warnings concern the techniques a command compiles (``fxc compile -t``).

Input:  the parsed module, the checked module, the Effect built from them (its passes'
        bindings: entries and compile arguments), the names of the techniques compiled, and
        the diagnostics of loading and compiling.
Output: ``for_techniques(...)``: the same diagnostics less the warnings about code that none
        of those techniques compiles, in their order.

Invariants:
- fxc.exe compiles only what the entry points it compiles reach and says nothing of the
  rest. So a warning is left out when it is inside the block of a technique not compiled
  (its W0580 asm stage, its states), or inside a function that only the techniques not
  compiled reach (through their entries, compile arguments, the functions those call and
  the initialisers of the globals they read: ``fxc.sema.reach.used``).
- Everything else is kept: errors always; the effect's own warnings (preprocessor,
  declarations, annotations, the pragmas); those in a function a compiled technique
  reaches, or that no technique reaches (nothing can say it is another technique's).
- Places are compared as (file, line, column) against each block's first and last
  character: a warning from a macro's text is at the macro, so it is kept.
"""
from __future__ import annotations

from collections.abc import Iterable

from fxc.diagnostics import Diagnostic, Diagnostics, Severity
from fxc.effect.build import technique_items
from fxc.effect.model import Effect
from fxc.front import ast
from fxc.sema import reach
from fxc.sema.symbols import CheckedModule, FuncSym

Range = tuple[str, tuple[int, int], tuple[int, int]]


def for_techniques(diags: Diagnostics, module: ast.Module, checked: CheckedModule | None,
                   effect: Effect, techniques: Iterable[str]) -> Diagnostics:
    """``diags`` without the warnings about what only other techniques compile (without the
    checker, ``checked`` None: those in the other techniques' blocks only)."""
    chosen = set(techniques)
    if chosen >= {t.name for t in effect.techniques}:
        return diags
    away = _ranges(module, checked, effect, chosen)
    kept = [d for d in diags.items if not _inside(d, away)]
    return Diagnostics(source_map=diags.source_map, items=kept, files=diags.files)


def _ranges(module: ast.Module, checked: CheckedModule | None, effect: Effect,
            chosen: set[str]) -> list[Range]:
    mine: set[int] = set()
    theirs: dict[int, FuncSym] = {}
    for t in effect.techniques:
        for p in t.passes:
            pb = p._binding
            if pb is None or checked is None:
                continue
            entries = [f for f in map(checked.entry, pb.entries) if f is not None]
            for f in reach.used(checked, entries, pb.arg_exprs)[1]:
                if t.name in chosen:
                    mine.add(id(f))
                else:
                    theirs[id(f)] = f
    sm = module.source_map
    spans = [f.decl.span for k, f in theirs.items() if k not in mine]
    spans += [block.span for (block, _), t in zip(technique_items(module), effect.techniques)
              if t.name not in chosen]
    out: list[Range] = []
    for span in spans:
        if sm is None or span.end <= span.start:
            continue
        first, last = sm.origin(span.start), sm.origin(span.end - 1)
        if first.file == last.file:
            out.append((first.file, (first.line, first.col), (last.line, last.col)))
    return out


def _inside(d: Diagnostic, away: list[Range]) -> bool:
    if d.severity is not Severity.WARNING or d.origin is None:
        return False
    at = (d.origin.line, d.origin.col)
    return any(d.origin.file == file and first <= at <= last for file, first, last in away)

