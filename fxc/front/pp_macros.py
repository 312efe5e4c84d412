"""Macro expansion and output for the preprocessor: the shared state and the expander.

Input:  ``-D`` defines, ``-I`` folders, a ``Diagnostics`` sink, an optional ``read_file``
        callback and ``Limits``; then token ``Stream``s to expand.
Output: ``MacroExpander``, the base of ``fxc.front.preprocess.Preprocessor``: it holds every
        piece of the preprocessor's state (macros, output text, ``SourceMap``, include stack,
        budgets), writes tokens to the output (``emit``/``newline``) and expands macros
        (``next_expanded``, ``expand_list``, ``subst``, ``paste``).
Invariants:
- Macro expansion follows C99 6.10.3 with Prosser's hide sets (a macro is not re-expanded
  inside its own expansion), arguments are fully expanded before substitution except next to
  ``#`` and ``##``, and results are rescanned.
- Tokens from a macro body point into the ``#define`` (arguments at their place in the
  invocation) and carry ``expanded_from`` = the invocation site and ``macro`` = its name.
- Budgets on expansion steps, on produced tokens and on argument nesting turn runaway
  expansion into one E0116 at the invocation the user wrote, within seconds.
- ``emit`` writes each token at its source column where it can and separates tokens wherever
  joining them would lex differently; the ``SourceMap`` gets one entry per emitted run, and
  ``starts``/``texts`` one entry per token written (``Preprocessed.tokens``).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from fxc.diagnostics import Diagnostics
from fxc.front.pp_lexer import (BAD, ID, NL, NUM, STR, VNL, Tok, _lex_one, _needs_space,
                                _stringize, lex)
from fxc.limits import DEFAULT as DEFAULT_LIMITS, Limits, limit_hint
from fxc.source import Origin, SourceMap

# Budgets that turn runaway expansion into E0116 within a few seconds (fxc/limits.py, settable
# with --limit expansion-steps=N / expansion-tokens=N). Steps count macro invocations; tokens
# count what substitution produces, checked *before* a substitution is built (an argument used
# ten times, nested six deep, is 10^6 tokens from seven invocations). Real effects stay far
# below both.
MAX_EXPANSION_STEPS = DEFAULT_LIMITS.expansion_steps
MAX_EXPANSION_TOKENS = DEFAULT_LIMITS.expansion_tokens
# Macro invocations nested inside arguments (F(F(F(...)))): each level pre-expands its arguments
# recursively, so the limit is ours, not Python's recursion limit (which other stages raise).
MAX_ARG_NESTING = 200
_BUILTINS = frozenset(("__LINE__", "__FILE__"))


@dataclass(slots=True)
class Macro:
    """A ``#define``: object-like (``params`` None) or function-like, with the replacement
    tokens and where it was defined."""
    name: str
    params: tuple[str, ...] | None  # None: object-like
    variadic: bool
    body: list[Tok]
    origin: Origin


class Stream:
    """Tokens to read: a pushback stack (expansions, reversed) over a file's token list."""

    __slots__ = ("stack", "toks", "i", "line_delta", "line_file")

    def __init__(self, toks: list[Tok]) -> None:
        self.stack: list[Tok] = []
        self.toks = toks
        self.i = 0
        self.line_delta: int | None = None  # set by #line
        self.line_file: str | None = None

    def raw(self, t: Tok) -> Tok:
        if self.line_delta is None:
            return t
        return t.copy(line=t.line + self.line_delta, file=self.line_file or t.file)

    def next(self) -> Tok | None:
        if self.stack:
            return self.stack.pop()
        if self.i < len(self.toks):
            t = self.toks[self.i]
            self.i += 1
            return self.raw(t) if self.line_delta is not None else t
        return None

    def push(self, toks: list[Tok]) -> None:
        self.stack.extend(reversed(toks))

    def peek_lparen(self) -> bool:
        """Whether the next token that is not a newline is '(' (may look onto later lines)."""
        for t in reversed(self.stack):
            if t.kind != VNL:
                return t.text == "("
        toks, i, n = self.toks, self.i, len(self.toks)
        while i < n:
            t = toks[i]
            if t.kind == VNL:
                i += 1
                continue
            if t.kind != NL:
                return t.text == "("
            if i + 1 < n and toks[i + 1].text == "#":
                return False  # a directive line cannot hold the argument list
            i += 1
        return False


# A line's first token keeps its indentation when it starts at a column up to this one (so
# the expanded text's columns match the user's); deeper indents start at column 1 (no line of
# thousands of spaces in the text a cache key and the parser read). ``emit`` applies it, and
# pp_directives.plain, which writes a line's first file token itself.
INDENT_KEPT = 80

class MacroExpander:
    """The preprocessor's state, its output and macro expansion (see the module docstring)."""

    def __init__(self, defines: dict[str, str], include_dirs: list[str], diags: Diagnostics,
                 read_file: Callable[[str], str] | None,
                 limits: Limits = DEFAULT_LIMITS) -> None:
        self.diags = diags
        self.limits = limits
        self.roots: list[str] = list(include_dirs)   # folders includes may come from
        self.source_bytes = 0
        self.include_dirs = list(include_dirs)
        self.read_file = read_file
        self.macros: dict[str, Macro] = {}
        self.sm = SourceMap()
        if diags.source_map is None:        # its include sites serve the preprocessor's own
            diags.source_map = self.sm      # diagnostics too (api.front_end sets the same)
        self.parts: list[str] = []
        # the tokens written, by offset in the text and spelling (``Preprocessed.tokens``)
        self.starts: list[int] = []
        self.texts: list[str] = []
        self.pos = 0
        self.prev: Tok | None = None  # last token emitted on the current output line
        self.pragmas: list[tuple[str, str, int]] = []
        self.includes: list[str] = []
        self.once: set[str] = set()
        self.unmapped_warnings: set[str] = set()   # #pragma warning numbers noted once
        self.include_stack: list[str] = []
        self.include_sites: list[Origin] = []  # the #include that opened include_stack[i + 1]
        self.steps = 0
        self.max_steps = limits.expansion_steps
        self.tokens = 0
        self.max_tokens = limits.expansion_tokens
        self.nesting = 0
        self.runaway = False
        builtin = Origin("<built-in>", 1, 1)
        self.macros["FXC"] = Macro("FXC", None, False, [Tok(NUM, "1", "<built-in>", 1, 1)],
                                   builtin)
        # Each -D is line k of a pseudo-file "<command line>" holding "NAME=VALUE", so an error
        # in a value shows that line with a caret like any other source line.
        file = "<command line>"
        shown: list[str] = []
        for k, (name, value) in enumerate(defines.items(), start=1):
            value = value if value is not None else "1"
            shown.append(f"{name}={value}")
            body = [t for t in lex(" " * (len(name) + 1) + value, file) if t.kind != NL]
            for t in body:
                t.line = k
            self.macros[name] = Macro(name, None, False, body, Origin(file, k, 1))
        if shown:
            diags.files.setdefault(file, "\n".join(shown) + "\n")

    # --- output ------------------------------------------------------------------------------

    def emit(self, t: Tok) -> None:
        if t.kind == BAD:
            self.diags.error("E0102", "missing terminating quote", t.origin())
            return
        prev = self.prev
        parts = self.parts
        if prev is None:
            # Keep the indentation (of the invocation, for a macro's tokens): columns match.
            col = t.col
            if t.exp is not None:
                root = t.exp
                while root.expanded_from is not None:
                    root = root.expanded_from
                col = root.col
            if 1 < col <= INDENT_KEPT:
                parts.append(" " * (col - 1))
                self.pos += col - 1
        else:
            # Tokens written side by side in one place keep their spacing, so the SourceMap
            # run of ``prev`` already gives ``t`` its exact column and ``add`` is not needed.
            if (t.line == prev.line and t.exp is prev.exp and t.file == prev.file
                    and t.macro == prev.macro and (prev.kind != STR or "\n" not in prev.text)):
                gap = t.col - prev.col - len(prev.text)
                # gap 0: the two were adjacent in the source, where the lexer split them, so
                # they cannot merge, unless one was made by # or ##.
                if gap > 0 or (gap == 0 and (not (prev.made or t.made)
                                             or not _needs_space(prev, t))):
                    if gap:
                        parts.append(" " * gap)
                        self.pos += gap
                    self.starts.append(self.pos)
                    self.texts.append(t.text)
                    parts.append(t.text)
                    self.pos += len(t.text)
                    self.prev = t
                    return
            if t.ws or _needs_space(prev, t):
                parts.append(" ")
                self.pos += 1
        self.sm.add(self.pos, Origin(t.file, t.line, t.col, t.exp, t.macro))
        self.starts.append(self.pos)
        self.texts.append(t.text)
        parts.append(t.text)
        self.pos += len(t.text)
        self.prev = t

    def newline(self) -> None:
        self.parts.append("\n")
        self.pos += 1
        self.prev = None

    # --- macro expansion ---------------------------------------------------------------------

    def next_expanded(self, st: Stream) -> Tok | None:
        """The next token of ``st`` that is not a macro invocation (expanding those met)."""
        macros = self.macros
        while True:
            t = st.next()
            if t is None or t.kind != ID:
                return t
            m = macros.get(t.text)
            if m is None or t.text in t.hs or self.runaway:
                if t.text == "__LINE__" or t.text == "__FILE__":
                    return self.builtin(t)
                return t
            self.steps += 1
            if self.steps > self.max_steps or len(st.stack) > self.max_steps:
                self.run_away(t, "expansion_steps",
                              f"more than {self.max_steps} macro invocations")
                st.stack.clear()
                return t
            if m.params is None:
                if self.tokens + len(m.body) > self.max_tokens:
                    self.run_away(t, "expansion_tokens",
                                  f"more than {self.max_tokens} tokens from macros")
                    st.stack.clear()
                    return t
                st.push(self.subst(m, t, {}, {}, t.hs | {m.name}))
                continue
            if not st.peek_lparen():
                return t
            got = self.collect_args(st, t, m)
            if got is None:
                return t.copy(hs=t.hs | {m.name})
            raw_args, rparen, newlines = got
            if raw_args is None:  # wrong number of arguments: the invocation is dropped
                st.push(newlines)
                continue
            expanded = {p: self.expand_list(a) for p, a in raw_args.items()}
            if self.runaway:
                return t
            # The size of the substitution, known before it is built: a parameter used k times
            # copies its expanded argument k times (``#define F(x) x x x x x x x x x x``).
            size = sum(len(expanded.get(b.text, raw_args.get(b.text, ()))) if b.text in raw_args
                       else 1 for b in m.body)
            if self.tokens + size > self.max_tokens:
                self.run_away(t, "expansion_tokens",
                              f"more than {self.max_tokens} tokens from macros")
                st.stack.clear()
                return t
            hs = (t.hs & rparen.hs) | {m.name}
            st.push(self.subst(m, t, raw_args, expanded, hs) + newlines)

    def run_away(self, t: Tok, key: str, what: str) -> None:
        """Report E0116 once, at the invocation the user wrote, naming the limit met."""
        if not self.runaway:
            root = t.origin()
            while root.expanded_from is not None:
                root = root.expanded_from
            self.diags.error("E0116", f"macro expansion runs away ({what}; "
                             f"{limit_hint(key, self.limits)}); expansion stopped", root)
        self.runaway = True

    def builtin(self, t: Tok) -> Tok:
        root = t.origin()
        while root.expanded_from is not None:
            root = root.expanded_from
        if t.text == "__LINE__":
            return t.copy(kind=NUM, text=str(root.line), made=True)
        return t.copy(kind=STR, text='"' + root.file.replace("\\", "/") + '"', made=True)

    def expand_list(self, toks: list[Tok]) -> list[Tok]:
        """Fully macro-expand ``toks`` on their own (C99 6.10.3.1 argument pre-expansion)."""
        macros = self.macros
        if not any(t.kind == ID and (t.text in macros or t.text in _BUILTINS) for t in toks):
            return toks
        if self.nesting >= MAX_ARG_NESTING:
            if not self.runaway:
                root = toks[0].origin()
                while root.expanded_from is not None:
                    root = root.expanded_from
                self.diags.error("E0116", f"macro invocations nested more than "
                                 f"{MAX_ARG_NESTING} deep in arguments; expansion stopped", root)
                self.runaway = True
            return toks
        st = Stream([])
        st.push(toks)
        out: list[Tok] = []
        self.nesting += 1
        try:
            while True:
                t = self.next_expanded(st)
                if t is None:
                    return out
                out.append(t)
        finally:
            self.nesting -= 1

    def collect_args(self, st: Stream, name: Tok, m: Macro
                     ) -> tuple[dict[str, list[Tok]] | None, Tok, list[Tok]] | None:
        """Arguments by parameter (None if their number is wrong), ')' and newlines seen."""
        saved_stack, saved_i = list(st.stack), st.i
        newlines: list[Tok] = []
        t = st.next()
        while t is not None and t.kind in (NL, VNL):
            newlines.append(t)
            t = st.next()
        assert t is not None and t.text == "("
        args: list[list[Tok]] = [[]]
        depth = 0
        assert m.params is not None
        nparams = len(m.params)
        while True:
            t = st.next()
            if t is None:
                self.diags.error("E0110", f"unterminated argument list invoking macro "
                                 f"'{m.name}'", name.origin())
                st.stack, st.i = saved_stack, saved_i
                return None
            if t.kind in (NL, VNL):
                newlines.append(t)
                continue
            if t.text == "(":
                depth += 1
            elif t.text == ")":
                if depth == 0:
                    break
                depth -= 1
            elif t.text == "," and depth == 0 and not (m.variadic and len(args) >= nparams):
                args.append([])
                continue
            args[-1].append(t)
        rparen = t
        vnl = [Tok(VNL, "\n", "", 0, 0) for _ in newlines]
        if nparams == 0 and len(args) == 1 and not args[0]:
            args = []
        if m.variadic and len(args) == nparams - 1:
            args.append([])
        if len(args) != nparams:
            self.diags.error("E0109", f"macro '{m.name}' takes {nparams} argument"
                             f"{'s' if nparams != 1 else ''}, but {len(args)} given",
                             name.origin())
            return None, rparen, vnl
        return dict(zip(m.params, args)), rparen, vnl

    def subst(self, m: Macro, name: Tok, raw: dict[str, list[Tok]],
              expanded: dict[str, list[Tok]], hs: frozenset[str]) -> list[Tok]:
        """The replacement list of ``m`` with arguments substituted, # and ## applied."""
        inv = name.origin()
        mac = m.name
        body = m.body
        out: list[Tok] = []

        def from_arg(toks: list[Tok], ws: bool) -> list[Tok]:
            res = [Tok(a.kind, a.text, a.file, a.line, a.col, a.hs | hs, a.exp or inv,
                       a.macro if a.exp else mac, a.ws, a.made) for a in toks]
            if res:
                res[0].ws = ws
            return res

        i, n = 0, len(body)
        while i < n:
            t = body[i]
            nxt = body[i + 1] if i + 1 < n else None
            if t.text == "#" and m.params is not None and nxt is not None and nxt.text in raw:
                out.append(Tok(STR, _stringize(raw[nxt.text]), t.file, t.line, t.col, hs, inv,
                               mac, t.ws, True))
                i += 2
                continue
            if t.text == "##" and out and nxt is not None:
                if nxt.text == "__VA_ARGS__" and out[-1].text == "," and m.variadic:
                    # GNU/MSVC `, ## __VA_ARGS__`: the comma goes when the list is empty.
                    if not raw[nxt.text]:
                        out.pop()
                    else:
                        out.extend(from_arg(expanded[nxt.text], nxt.ws))
                elif nxt.text in raw:
                    arg = raw[nxt.text]
                    if arg:
                        toks = from_arg(arg, nxt.ws)
                        out[-1:] = self.paste(out[-1], toks[0])
                        out.extend(toks[1:])
                else:
                    out[-1:] = self.paste(out[-1], nxt.copy(hs=hs, exp=inv, macro=mac))
                i += 2
                continue
            if t.text in raw:
                if nxt is not None and nxt.text == "##":
                    arg = raw[t.text]
                    if not arg:  # placemarker: `x ## y` with x empty gives y
                        after = body[i + 2] if i + 2 < n else None
                        if after is not None and after.text in raw:
                            out.extend(from_arg(raw[after.text], t.ws))
                            i += 3
                        else:
                            i += 2
                        continue
                    out.extend(from_arg(arg, t.ws))
                else:
                    out.extend(from_arg(expanded[t.text], t.ws))
                i += 1
                continue
            out.append(Tok(t.kind, t.text, t.file, t.line, t.col, hs, inv, mac, t.ws, t.made))
            i += 1
        if out:
            out[0].ws = name.ws
        self.tokens += len(out)
        return out

    def paste(self, a: Tok, b: Tok) -> list[Tok]:
        """``a ## b`` as one token; on error both are kept, as gcc does."""
        text = a.text + b.text
        t = _lex_one(text)
        if t is None:
            self.diags.error("E0115", f"pasting '{a.text}' and '{b.text}' does not give a "
                             f"valid preprocessing token", a.origin())
            return [a, b]
        return [a.copy(kind=t.kind, text=text, made=True)]
