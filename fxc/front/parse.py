"""The FX parser: preprocessed text -> ``fxc.front.ast.Module``.

Input:  ``Preprocessed`` (the expanded text and its source map) and a ``Diagnostics`` sink.
Output: a ``Module`` whose items are the top-level declarations in source order.

Invariants:
- The grammar is fx.lark (LALR(1)); lark compiles it into a parse table once, which is
  cached on disk (fxc/front/lalr.py), so a process that finds the table never imports lark.
  Lexing and the LALR loop are ours, for speed: ``_lex`` is a single regex that asks the
  parser's current state which terminals it accepts (what lark's contextual lexer does), and
  ``_run`` drives the table, calling one ``_ToAst`` method per reduction. No lark ``Tree`` is
  built and none escapes this module. Text from the preprocessor is not lexed again: the
  lexer takes its tokens (``Preprocessed.tokens``), giving the same tokens as the text.
- Every node's span is a pair of offsets into ``pp.text`` covering all of its tokens.
- Type names are known before parsing: built-in types plus every ``struct``/``typedef`` name
  found by a pre-scan of the text (C's "lexer hack"), so ``(T)x`` parses as a cast.
- No exception escapes ``parse``: syntax errors become located E02xx diagnostics. After an
  error the offending top-level declaration is blanked out (offsets kept) and the text is
  parsed again, so one run reports one error per broken declaration, up to ``MAX_ERRORS``.
  Diagnostics of the AST builder (reserved names, W0201) come from the final, clean parse.
- ``parse`` is thread-safe (one lock around the shared parser state).

Layout (one concern a module): ``typenames`` (the type-name pre-scan), ``lexer``, ``lalr``
(the table and the driver), ``ast_builder`` (``_ToAst``), ``syntax_errors`` (reporting).
This module is the entry point and keeps the public names (re-exported below).
"""
from __future__ import annotations

import gc
import threading

from fxc.front import ast as A
from fxc.front.ast_builder import RESERVED, _ToAst
from fxc.front.lalr import GRAMMAR_FILE, _Table, _builder, _run, get_parser, get_table
from fxc.front.lexer import _MASTER, Tokens
from fxc.front.nesting import too_deep
from fxc.front.tokens import UnexpectedInput
from fxc.front.typenames import _names, is_builtin_type, prescan_type_names
from fxc.diagnostics import Diagnostics
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits, limit_hint
from fxc.source import Preprocessed, Span

TYPE_CHECKING = False  # typing.TYPE_CHECKING, without importing typing for it
if TYPE_CHECKING:
    from fxc.front.syntax_errors import _Scan

# Public names of the parser, importable from here as before the split.
__all__ = ["GRAMMAR_FILE", "MAX_ERRORS", "RESERVED", "get_parser", "get_table",
           "is_builtin_type", "parse", "prescan_type_names", "_MASTER"]

MAX_ERRORS = 20

_lock = threading.Lock()

# --------------------------------------------------------------------------------------------
# Entry point


def parse(pp: Preprocessed, diags: Diagnostics, limits: Limits = DEFAULT_LIMITS) -> A.Module:
    """Parse preprocessed FX text; syntax errors go to ``diags`` (never raised). Text that
    nests deeper than ``limits.nesting_depth`` (fxc/front/nesting.py) is one E0210 error and
    an empty module: no stage after this one recurses that deep."""
    if diags.source_map is None:
        diags.source_map = pp.source_map
    deep = too_deep(pp.text, limits.nesting_depth)
    if deep is not None:
        pos, what = deep
        diags.error("E0210", f"{what} nests deeper than {limits.nesting_depth} levels "
                    f"({limit_hint('nesting_depth', limits)})", Span(pos, pos + 1))
        items: list = []
    else:
        items = _parse_items(pp.text, diags, pp.tokens)
    pragmas = tuple((name, rest, Span(off, off)) for name, rest, off in pp.pragmas)
    path = pp.includes[0] if pp.includes else next(iter(pp.source_map.files), "<input>")
    return A.Module(tuple(items), pp.source_map, pragmas, path)


def _parse_items(text: str, diags: Diagnostics, tokens: "Tokens | None" = None) -> list:
    """Parse, reporting each error and blanking its top-level declaration until the rest
    parses. An error at the first token after a blanked region is a knock-on error (the
    region ended too early, e.g. at a ';' inside an annotation) and is not reported.
    Diagnostics of the AST builder (reserved names, ...) come from the last, good parse."""
    table = get_table()
    # The AST is acyclic; the collector's passes over the young objects it allocates by the
    # hundred thousand would cost a third of the parse time.
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        return _parse_items_locked(table, text, diags, tokens)
    finally:
        if gc_was_enabled:
            gc.enable()


def _parse_items_locked(table: "_Table", text: str, diags: Diagnostics,
                        tokens: "Tokens | None") -> list:
    scan: _Scan | None = None
    work = text
    reported = 0
    last_end = -1
    with _lock:
        _names.user_types = prescan_type_names(text)
        for _attempt in range(4 * MAX_ERRORS):
            attempt = Diagnostics(source_map=diags.source_map)
            _builder.ast = _ToAst(text, attempt)
            try:
                # the preprocessor's tokens while the text is its own; a repaired or
                # blanked text is lexed
                items = _run(table, work, tokens if work is text else None)
            except UnexpectedInput as err:
                # imported by the first syntax error: a text that parses never needs it
                from fxc.front.syntax_errors import (_blank, _enclosing_item, _error_pos,
                                                     _next_token_start, _report, _scan)
                if scan is None:
                    scan = _scan(text)
                pos = _error_pos(err, len(work))
                knock_on = last_end >= 0 and pos == _next_token_start(work, last_end)
                blame = pos
                if not knock_on:
                    if reported >= MAX_ERRORS:
                        diags.error("E0208", f"too many syntax errors; stopping after "
                                    f"{MAX_ERRORS}", Span(pos, pos))
                        return []
                    blame, code = _report(table.terms, work, err, diags, scan)
                    reported += 1
                    if code == "E0202" and blame < pos and work[blame:blame + 1].isspace():
                        # Repair a missing ';' in place (offsets kept) instead of losing the
                        # declaration: `float a = 1` + newline + `float b;` keeps both.
                        work = work[:blame] + ";" + work[blame + 1:]
                        last_end = blame + 1
                        continue
                if pos >= len(work):
                    return []
                # Blank the declaration the error is blamed on: for a missing ';' that is the
                # one before the token where the parser noticed it (`float4 C = {..}` + newline).
                blanked = work
                if blame < pos:
                    start, end = _enclosing_item(scan, max(0, blame - 1), len(work))
                    blanked = _blank(work, start, end)
                if blanked == work:
                    start, end = _enclosing_item(scan, pos, len(work))
                    if end <= pos:
                        end = len(work)
                    blanked = _blank(work, start, end)
                if blanked == work:
                    return []
                work = blanked
                last_end = end
                continue
            except Exception as e:  # a bug must still be a located message, not a traceback
                cause = getattr(e, "orig_exc", e)
                diags.error("E0000", f"internal parser error: {type(cause).__name__}: {cause}",
                            Span(0, 0))
                return []
            finally:
                _builder.ast = None
            diags.items.extend(attempt.items)
            return items
    return []


