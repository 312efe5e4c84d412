"""The C-style preprocessor for FX files.

Input:  the text of the main effect file and its path, ``-D`` defines, ``-I`` folders, a
        ``Diagnostics`` sink and optionally a ``read_file(path) -> str`` callback (tests).
Output: ``Preprocessed``: the expanded text (comments removed, macros expanded, includes
        inlined, one output line per source line where possible), a ``SourceMap`` with one
        entry per emitted token, the emitted tokens themselves (offsets and spellings, for
        the parser), the ``#pragma pack_matrix`` directives and every file read.

Invariants:
- Every emitted token maps to the exact file/line/column where the user wrote it: tokens from a
  macro body point into the ``#define`` (arguments point at their place in the invocation) and
  carry ``expanded_from`` = the invocation site and ``macro`` = the macro's name; ``#line``
  changes the origins that follow it.
- Tokens keep their original spelling (strings verbatim, with quotes); tokens are separated by a
  space wherever the source had whitespace or where joining them would lex differently, so a
  lexer of the output sees exactly the preprocessor's tokens.
- Macro expansion follows C99 6.10.3 with Prosser's hide sets (a macro is not re-expanded inside
  its own expansion), arguments are fully expanded before substitution except next to ``#`` and
  ``##``, and results are rescanned. Budgets on expansion steps and on the tokens expansion
  produces turn runaway expansion into an error (E0116) within seconds instead of a hang.
- ``#include`` looks in the including file's folder, then each ``-I`` folder; where the exact
  path does not exist, each path component is matched ignoring letter case (effects written
  on Windows), an exact name winning, and the file is then known by its name on disk. A name
  with folders that is still not found (``F:/SDK/Media/Quad.fxh``) is looked up by its base
  name in the same folders, with a warning (W0106).
- Path policy (fxc/limits.py): a candidate outside the main effect's folder, the ``-I``
  folders and ``--allow-path`` folders is never opened (E0117, unless ``--allow-any-path``);
  a file on disk that does not look like HLSL is refused without quoting it (E0118); the source read,
  includes counted, is bounded (E0119, ``--limit source-size=N``).
- Every problem is a located diagnostic (codes E01xx/W01xx); processing recovers and goes on.
  Diagnostics about a conditional point at the directive's name; tokens after a directive
  that takes no more (``#endif FOO``) are a warning (W0105), as in gcc and MSVC.

The work is split by concern: ``pp_lexer`` (tokens), ``pp_macros`` (state, output, macro
expansion), ``pp_directives`` (the line loop and directives), ``pp_includes`` (``#include``),
``pp_expr`` (``#if`` expressions). This module is the entry point and keeps their public names.
"""
from __future__ import annotations

import os
from typing import Callable

from fxc.diagnostics import Diagnostics
from fxc.front.pp_includes import MAX_INCLUDE_DEPTH, IncludeHandler
from fxc.front.pp_lexer import BAD, CHR, ID, NL, NUM, OTHER, PUNCT, STR, VNL, Tok, lex
from fxc.front.pp_macros import (MAX_ARG_NESTING, MAX_EXPANSION_STEPS, MAX_EXPANSION_TOKENS,
                                 Macro, Stream)
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits
from fxc.source import Origin, Preprocessed

__all__ = ["BAD", "CHR", "ID", "MAX_ARG_NESTING", "MAX_EXPANSION_STEPS", "MAX_EXPANSION_TOKENS",
           "MAX_INCLUDE_DEPTH", "NL", "NUM", "OTHER", "PUNCT", "STR", "VNL", "Macro",
           "Preprocessor", "Stream", "Tok", "lex", "preprocess"]


class Preprocessor(IncludeHandler):
    """The whole preprocessor: state and macros (pp_macros), directives (pp_directives),
    includes (pp_includes)."""


def preprocess(text: str, path: str, *, defines: dict[str, str], include_dirs: list[str],
               diags: Diagnostics, read_file: Callable[[str], str] | None = None,
               limits: Limits = DEFAULT_LIMITS,
               handler: "Preprocessor | None" = None,
               pack_matrix: str | None = None) -> Preprocessed:
    """Preprocess the effect ``text`` read from ``path`` (see the module docstring).

    ``handler``: an unused ``Preprocessor`` (subclass) made with these same arguments, for a
    caller that wants more of the run than ``Preprocessed`` (the compile cache's direct mode
    records the include lookups: fxc/build/pp_record.py). ``pack_matrix`` ('row_major' or
    'column_major', fxc.exe's /Zpr and /Zpc): the packing in force from the first line, as a
    ``#pragma pack_matrix`` there would be (a pragma in the effect still changes it)."""
    pp = handler if handler is not None else \
        Preprocessor(defines, include_dirs, diags, read_file, limits)
    if pack_matrix is not None:
        pp.pragmas.append(("pack_matrix", pack_matrix, 0))
    # Includes may come from the effect's own folder (and below), besides the -I folders.
    pp.roots.insert(0, os.path.dirname(path) if path and not path.startswith("<") else "")
    # A UTF-8 byte-order mark is not a character of line 1 (editors do not count it), so
    # columns on that line would be one too far; included files are decoded with utf-8-sig.
    text = text.removeprefix("\ufeff")
    if not pp.count_source(len(text), Origin(path, 1, 1)):
        return Preprocessed("", pp.sm, [], [path])
    try:
        pp.run_file(text, path)
    except RecursionError:  # macro arguments nested hundreds deep
        diags.error("E0116", "macro invocations nested too deeply", Origin(path, 1, 1))
    out = "".join(pp.parts)
    pp.sm.text = out
    return Preprocessed(out, pp.sm, pp.pragmas, pp.includes,
                        {"steps": pp.steps, "tokens": pp.tokens, "source_bytes": pp.source_bytes},
                        (pp.starts, pp.texts))


def line_marked(pp: Preprocessed) -> str:
    """The expanded text as a file again (fxc.exe's and cl's ``/P``): a ``#line N "file"``
    before each line that is not the line after the one before it in the same file (an
    include's first line, the includer's next one), text made by a macro placed at its
    invocation, and each ``#pragma pack_matrix`` and ``#pragma warning`` the compile acts on
    written back where it took effect (the expanded text leaves directives out; without them
    the file would compile with another packing, or warn where the effect does not)."""
    sm = pp.source_map
    pragmas = sorted((off, f"#pragma {name}({inner})" if name == "pack_matrix"
                      else f"#pragma warning{inner}") for name, inner, off in pp.pragmas
                     if name in ("pack_matrix", "warning"))
    def marker(file: str, line: int) -> str:
        name = file.replace("\\", "\\\\").replace('"', '\\"')
        return f'#line {line} "{name}"'

    main = pp.includes[0] if pp.includes else "<input>"
    out: list[str] = [marker(main, 1)]
    # the (file, line) the next line of the output continues
    expect: tuple[str, int] | None = (main, 1)
    offset = 0
    for line in pp.text.split("\n"):
        while pragmas and pragmas[0][0] <= offset + len(line):
            out.append(pragmas.pop(0)[1])
            expect = None                        # the pragma took a line of the output
        body = len(line) - len(line.lstrip())
        if body < len(line):
            o = sm.origin(offset + body)
            while o.expanded_from is not None:
                o = o.expanded_from
            if expect != (o.file, o.line):
                out.append(marker(o.file, o.line))
            expect = (o.file, o.line + 1)
        elif expect is not None:
            expect = (expect[0], expect[1] + 1)
        out.append(line)
        offset += len(line) + 1
    return "\n".join(out)
