"""Directives and the line loop of the preprocessor.

Input:  a file's tokens (a ``Stream``) and the stack of open conditionals.
Output: ``DirectiveHandler`` (a ``MacroExpander``): ``run_file`` runs one file's lines
        (text lines expanded and emitted, directive lines executed): ``#define``/``#undef``,
        ``#if``/``#ifdef``/``#ifndef``/``#elif``/``#else``/``#endif``, ``#line``,
        ``#pragma``, ``#error``/``#warning``; ``#include`` is ``d_include`` of
        ``fxc.front.pp_includes.IncludeHandler``.
Invariants:
- One output line per source line: directive lines, skipped groups and lines joined by
  backslash-newline or comments still produce their newlines.
- Diagnostics about a conditional point at the directive's name; an unterminated
  conditional is E0106 at its ``#if``; tokens after a directive that takes no more
  (``#endif FOO``) are a warning (W0105), as in gcc and MSVC.
- ``#line`` changes the origins of the lines that follow it in the same file.
"""
from __future__ import annotations

from dataclasses import dataclass

from fxc.diagnostics import Severity
from fxc.front.pp_expr import _Expr, _ExprError
from fxc.front.pp_lexer import BAD, ID, NL, NUM, PUNCT, STR, VNL, Tok, _spell, lex_file
from fxc.front.pp_macros import _BUILTINS, INDENT_KEPT, Macro, MacroExpander, Stream
from fxc.source import Origin

# Never a token of a file: what ``plain`` takes for the token before a file's first.
_START = Tok(NL, "", "<start>", 0, 0)
_CONDS = frozenset(("if", "ifdef", "ifndef", "elif", "else", "endif"))
# Pragmas D3D's fxc accepts that change nothing for us (Microsoft "#pragma Directive" docs).
_QUIET_PRAGMAS = frozenset(("def", "once", "include_alias", "optimize", "pack_matrix",
                            "message", "comment", "region", "endregion", "ruledisable"))


@dataclass(slots=True)
class _Cond:
    """One open ``#if``/``#ifdef`` group: whether its current branch is copied, whether any
    branch was taken yet, and whether ``#else`` was seen."""
    origin: Origin
    active: bool
    taken: bool
    else_seen: bool = False



class DirectiveHandler(MacroExpander):
    """Runs files line by line and executes their directives (see the module docstring)."""

    # --- files -------------------------------------------------------------------------------

    def run_file(self, text: str, path: str) -> None:
        self.sm.files[path] = text
        self.diags.files[path] = text
        if path not in self.includes:
            self.includes.append(path)
        self.include_stack.append(path)
        toks = lex_file(text, path, self.diags)
        st = Stream(toks)
        conds: list[_Cond] = []
        at_bol = True
        while True:
            if at_bol and not st.stack:
                if conds and not conds[-1].active:
                    self.skip(st)
                if st.i < len(toks) and toks[st.i].text == "#" and toks[st.i].kind == PUNCT:
                    self.directive(st, conds)
                    at_bol = False
                    continue
            at_bol = False
            if not st.stack and st.line_delta is None:
                at_bol = self.plain(st)
                if at_bol:
                    continue
            t = self.next_expanded(st)
            if t is None:
                break
            if t.kind == NL:
                self.newline()
                at_bol = True
            elif t.kind == VNL:
                self.newline()
            else:
                self.emit(t)
        for c in conds:
            self.diags.error("E0106", "unterminated conditional directive (missing #endif)",
                             c.origin)
        if self.prev is not None:
            self.newline()
        self.include_stack.pop()

    def plain(self, st: Stream) -> bool:
        """Emit file tokens up to a macro name or the end of the line (the fast path).

        Returns True when it stopped after a newline, i.e. at the start of a line."""
        toks, i, n = st.toks, st.i, len(st.toks)
        macros, emit, parts = self.macros, self.emit, self.parts
        append, add_start, add_text = parts.append, self.starts.append, self.texts.append
        sm_add = self.sm.add
        prev = self.prev
        pos = self.pos
        last = toks[i - 1] if i else _START     # the file token before ``t``
        while i < n:
            t = toks[i]
            k = t.kind
            if k == NL or k == VNL:
                append("\n")
                pos += 1
                prev = None
                last = t
                i += 1
                if k == NL:
                    self.pos, self.prev, st.i = pos, prev, i
                    return True
                continue
            if k == ID and (t.text in macros or t.text in _BUILTINS):
                break
            if (prev is last and t.line == prev.line and k != BAD
                    and (prev.kind != STR or "\n" not in prev.text)):
                # ``emit``'s own run, written here (a file's tokens one after another on a
                # line: the commonest case by far): ``prev`` is the file token before ``t``
                # as the lexer made it, so ``t`` keeps its source spacing and the SourceMap
                # run of ``prev`` already places it.
                gap = t.col - prev.col - len(prev.text)
                if gap:
                    append(" " * gap)
                    pos += gap
                add_start(pos)
                add_text(t.text)
                append(t.text)
                pos += len(t.text)
                prev = t
            elif prev is None and k != BAD and t.exp is None:
                # ``emit``'s start of a line, written here too (once a line): a file token
                # (``exp`` None) keeps its indentation, and the SourceMap a run from it
                col = t.col
                if 1 < col <= INDENT_KEPT:
                    append(" " * (col - 1))
                    pos += col - 1
                sm_add(pos, Origin(t.file, t.line, col, t.exp, t.macro))
                add_start(pos)
                add_text(t.text)
                append(t.text)
                pos += len(t.text)
                prev = t
            else:
                self.pos, self.prev = pos, prev
                emit(t)
                pos, prev = self.pos, self.prev
            last = t
            i += 1
        self.pos, self.prev, st.i = pos, prev, i
        return False

    def skip(self, st: Stream) -> None:
        """Skip the lines of an inactive group up to the next conditional directive."""
        toks, i, n = st.toks, st.i, len(st.toks)
        while i < n:
            t = toks[i]
            if t.kind == PUNCT and t.text == "#" and i + 1 < n and toks[i + 1].text in _CONDS:
                break
            while i < n and toks[i].kind != NL:
                if toks[i].kind == VNL:
                    self.newline()
                i += 1
            if i < n:
                self.newline()
                i += 1
        st.i = i

    # --- directives --------------------------------------------------------------------------

    def read_line(self, st: Stream) -> list[Tok]:
        """The tokens of the directive line at ``st.i`` (the newline stays in the stream)."""
        toks, i, n = st.toks, st.i, len(st.toks)
        j = i
        while j < n and toks[j].kind != NL:
            j += 1
        st.i = j
        line = [t for t in toks[i:j] if t.kind != VNL]
        if st.line_delta is not None:
            line = [st.raw(t) for t in line]
        return line

    def directive(self, st: Stream, conds: list[_Cond]) -> None:
        first_line = st.toks[st.i].line  # physical, before any #line mapping
        line = self.read_line(st)
        hash_tok, rest = line[0], line[1:]
        end = st.toks[st.i].line if st.i < len(st.toks) else st.toks[st.i - 1].line
        for _ in range(end - first_line):
            self.newline()  # lines joined by backslash-newline or a comment
        active = not conds or conds[-1].active
        if not rest:
            return  # the null directive
        name = rest[0]
        args = rest[1:]
        d = name.text
        if d in _CONDS:
            self.conditional(d, hash_tok, name, args, conds)
            return
        if not active:
            return
        for t in args:
            if t.kind == BAD and d not in ("error", "warning"):
                self.diags.error("E0102", "missing terminating quote", t.origin())
                return
        if name.kind == NUM:
            self.line_directive(st, hash_tok, rest)
            return
        handler = {
            "define": self.d_define, "undef": self.d_undef, "include": self.d_include,
            "pragma": self.d_pragma, "error": self.d_error, "warning": self.d_warning,
            "line": lambda h, a: self.line_directive(st, h, a),
        }.get(d) if name.kind == ID else None
        if handler is None:
            self.diags.error("E0113", f"unknown preprocessor directive '#{d}'", name.origin())
            return
        handler(name, args)

    def conditional(self, d: str, hash_tok: Tok, name: Tok, args: list[Tok],
                    conds: list[_Cond]) -> None:
        # Diagnostics about a conditional point at its name (E0105, E0106, E0107 alike).
        where = name.origin()
        if d in ("if", "ifdef", "ifndef"):
            if conds and not conds[-1].active:
                conds.append(_Cond(where, False, True))
                return
            if d == "if":
                val = self.eval_if(name, args)
            else:
                if not args or args[0].kind != ID:
                    self.diags.error("E0108", f"#{d} expects a macro name", name.origin())
                    val = False
                else:
                    val = (args[0].text in self.macros or args[0].text in ("__LINE__",
                                                                          "__FILE__"))
                    val = val if d == "ifdef" else not val
                    self.extra_tokens(d, args[1:])
            conds.append(_Cond(where, val, val))
            return
        if not conds:
            self.diags.error("E0105", f"#{d} without #if", name.origin())
            return
        c = conds[-1]
        # As gcc does, extra tokens are reported only where the enclosing group is read.
        outer_active = len(conds) < 2 or conds[-2].active
        if d == "endif":
            conds.pop()
            if outer_active:
                self.extra_tokens(d, args)
            return
        if c.else_seen:
            self.diags.error("E0107", f"#{d} after #else", name.origin())
            c.active = False
            return
        if d == "else":
            c.else_seen = True
            c.active = not c.taken
            c.taken = True
            if outer_active:
                self.extra_tokens(d, args)
            return
        # elif
        if c.taken:
            c.active = False
            return
        val = self.eval_if(name, args)
        c.active = c.taken = val

    def extra_tokens(self, d: str, extra: list[Tok]) -> None:
        """Warn about tokens after a directive that takes none (more): ``#endif FOO`` is
        common in old code (C89 forbids it; gcc and MSVC warn and ignore them)."""
        if extra:
            self.diags.warning("W0105", f"extra tokens at end of #{d} directive",
                               extra[0].origin())

    def eval_if(self, name: Tok, args: list[Tok]) -> bool:
        if not args:
            self.diags.error("E0111", f"#{name.text} with no expression", name.origin())
            return False
        # `defined X` / `defined(X)` is resolved before macro expansion (C99 6.10.1p1).
        toks: list[Tok] = []
        i = 0
        try:
            while i < len(args):
                t = args[i]
                if t.kind == ID and t.text == "defined":
                    j = i + 1
                    paren = j < len(args) and args[j].text == "("
                    if paren:
                        j += 1
                    if j >= len(args) or args[j].kind != ID:
                        raise _ExprError("E0111", "'defined' expects a macro name", t)
                    val = args[j].text in self.macros
                    if paren:
                        if j + 1 >= len(args) or args[j + 1].text != ")":
                            raise _ExprError("E0111", "missing ')' after 'defined'", t)
                        j += 1
                    toks.append(t.copy(kind=NUM, text="1" if val else "0"))
                    i = j + 1
                    continue
                toks.append(t)
                i += 1
            toks = self.expand_list(toks)
            return _Expr(toks, name).value() != 0
        except _ExprError as e:
            self.diags.error(e.code, e.msg, (e.tok or name).origin())
            return False

    def d_define(self, name: Tok, args: list[Tok]) -> None:
        if not args or args[0].kind != ID:
            self.diags.error("E0108", "#define expects a macro name",
                             (args[0] if args else name).origin())
            return
        mname = args[0]
        if mname.text == "defined":
            self.diags.error("E0108", "'defined' cannot be used as a macro name",
                             mname.origin())
            return
        params: tuple[str, ...] | None = None
        variadic = False
        i = 1
        if len(args) > 1 and args[1].text == "(" and not args[1].ws:
            plist: list[str] = []
            i = 2
            while True:
                if i >= len(args):
                    self.diags.error("E0108", "missing ')' in macro parameter list",
                                     args[-1].origin())
                    return
                t = args[i]
                if t.text == ")" and not plist:
                    i += 1
                    break
                if t.text == "...":
                    variadic = True
                    plist.append("__VA_ARGS__")
                elif t.kind == ID and t.text not in plist and t.text != "__VA_ARGS__":
                    plist.append(t.text)
                else:
                    self.diags.error("E0108", f"expected a parameter name, found '{t.text}'",
                                     t.origin())
                    return
                i += 1
                if i < len(args) and args[i].text == ")":
                    i += 1
                    break
                if variadic or i >= len(args) or args[i].text != ",":
                    where = args[i] if i < len(args) else args[-1]
                    self.diags.error("E0108", "expected ',' or ')' in macro parameter list",
                                     where.origin())
                    return
                i += 1
            params = tuple(plist)
        body = args[i:]
        if body:
            body[0] = body[0].copy(ws=False)
        if body and (body[0].text == "##" or body[-1].text == "##"):
            bad = body[0] if body[0].text == "##" else body[-1]
            self.diags.error("E0108", "'##' cannot appear at either end of a macro body",
                             bad.origin())
            return
        if params is not None:
            for k, t in enumerate(body):
                if t.text == "#" and (k + 1 >= len(body) or body[k + 1].text not in params):
                    self.diags.error("E0108", "'#' is not followed by a macro parameter",
                                     t.origin())
                    return
        old = self.macros.get(mname.text)
        if old is not None:
            if old.params == params and [t.text for t in old.body] == [t.text for t in body]:
                return  # an identical redefinition is allowed (C99 6.10.3p2)
            self.diags.warning("W0103", f"macro '{mname.text}' redefined", mname.origin(),
                               notes=(("previous definition is here", old.origin),))
        self.macros[mname.text] = Macro(mname.text, params, variadic, body, mname.origin())

    def d_undef(self, name: Tok, args: list[Tok]) -> None:
        if not args or args[0].kind != ID:
            self.diags.error("E0108", "#undef expects a macro name", name.origin())
            return
        self.extra_tokens("undef", args[1:])
        self.macros.pop(args[0].text, None)

    def d_error(self, name: Tok, args: list[Tok]) -> None:
        self.diags.error("E0114", "#error " + _spell(args), name.origin())

    def d_warning(self, name: Tok, args: list[Tok]) -> None:
        self.diags.warning("W0101", "#warning " + _spell(args), name.origin())

    def d_pragma(self, name: Tok, args: list[Tok]) -> None:
        if not args:
            return
        p = args[0].text
        rest = _spell(args[1:])
        if p == "once":
            self.once.add(self.include_stack[-1])
        elif p == "pack_matrix":
            inner = rest.strip("() ")
            if inner not in ("row_major", "column_major"):
                self.diags.error("E0108", "#pragma pack_matrix expects (row_major) or "
                                 "(column_major)", args[0].origin())
                return
            self.pragmas.append(("pack_matrix", inner, self.pos))
        elif p == "warning":
            self.warning_pragma(rest, args[0])
        elif p == "message":
            self.diags.add(Severity.NOTE, "W0104", "#pragma message: " + rest.strip("() "),
                           name.origin())
        elif p not in _QUIET_PRAGMAS:
            self.diags.warning("W0102", f"unknown #pragma '{p}' ignored", args[0].origin())

    def warning_pragma(self, rest: str, at: Tok) -> None:
        """``#pragma warning(disable: 3206)``: its rules hold from here on, for every sink
        that resolves spans through this source map (fxc/warning_pragma.py)."""
        from fxc.diagnostics import CODES
        from fxc.warning_pragma import parse
        rules, unmapped, bad = parse(rest, CODES)
        if bad is not None:
            self.diags.warning("W0107", f"malformed #pragma warning ignored: {bad}", at.origin())
            return
        for n in unmapped:
            if n not in self.unmapped_warnings:
                self.unmapped_warnings.add(n)
                self.diags.add(Severity.NOTE, "W0108", f"#pragma warning: fxc has no warning "
                               f"known to match fxc.exe's {n}; ignored", at.origin())
        if rules:
            self.pragmas.append(("warning", rest.strip(), self.pos))
            self.sm.warning_rules.extend((self.pos, r) for r in rules)

    def line_directive(self, st: Stream, hash_tok: Tok, args: list[Tok]) -> None:
        if not args or args[0].kind != NUM or not args[0].text.isdigit() or (
                len(args) > 1 and args[1].kind != STR):
            where = args[0] if args else hash_tok
            self.diags.error("E0108", "#line expects a line number and an optional file name",
                             where.origin())
            return
        if not 0 < int(args[0].text) <= 2147483647:  # C99 6.10.4p3
            self.diags.error("E0108", f"#line number {args[0].text} is out of range "
                             "(1 to 2147483647)", args[0].origin())
            return
        # The line after the directive gets number N; lines keep counting from there.
        phys = st.toks[st.i].line if st.i < len(st.toks) else args[0].line
        st.line_delta = int(args[0].text) - (phys + 1)
        if len(args) > 1:
            st.line_file = args[1].text[1:-1].replace("\\\\", "/").replace("\\", "/")


    def d_include(self, name: Tok, args: list[Tok]) -> None:
        """``#include``: defined by ``fxc.front.pp_includes.IncludeHandler``."""
        raise NotImplementedError
