"""The LALR(1) driver: lark's parse table, built once (then loaded from a marshalled cache
file) and run by our own loop that calls one reduction (fxc/front/reduce.py) per rule
reduced.

Input:  the grammar (fx.lark, shipped in the package) and the preprocessed text (``_run``).
Output: the list of top-level AST items; a syntax error raises ``tokens.UnexpectedInput``
        (``UnexpectedToken`` carries a ``_State`` so the report can say what was expected).
Invariants:
- One process-wide table and Lark object (``get_table``/``get_parser``, built under
  ``_build_lock``). lark is imported only to build the table: a process that finds the
  cached table parses, and reports syntax errors, without importing lark at all.
- The cache file is named by a hash of the grammar text, the lark version, the table format
  and the Python version, holds that key, and is sealed and written atomically as
  fxc/sealed.py does (the code cache's layout); a stale, torn or corrupt file is rebuilt,
  never used.
- No lark ``Tree`` is built: every stack value is a ``Token`` or a ``_V`` (value + offsets,
  fxc/front/reduce.py), so each node's span covers all of its tokens, filtered punctuation
  included.
- ``_builder.ast`` is the ``_ToAst`` of the parse in progress (set by ``fxc.front.parse``).
"""
from __future__ import annotations

import functools
import os
import threading
from typing import TYPE_CHECKING, Any

from fxc.front.ast_builder import _ToAst
from fxc.front.lexer import Tokens, _lex
from fxc.front.reduce import Spec, _first_child, reduction
from fxc.front.reductions import GRAMMAR, WRITTEN
from fxc.front.tokens import Token, UnexpectedToken
from fxc.sealed import digest, seal, unseal, write_atomic

if TYPE_CHECKING:
    from lark import Lark

# The grammar ships inside the package, next to this parser.
GRAMMAR_FILE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "fx.lark")


@functools.lru_cache(maxsize=1)
def grammar_text() -> str:
    """fx.lark's text: read beside this module, or through importlib.resources where the
    package is not plain files (a zip); importlib.resources costs ~5 ms of imports. Read
    once a process: the table's key, the table built and the reductions' grammar check
    (``_reductions``) all ask for it, and the table is the process's for good anyway."""
    try:
        with open(GRAMMAR_FILE, encoding="utf-8") as f:
            return f.read()
    except OSError:
        import importlib.resources
        return importlib.resources.files("fxc.front").joinpath("fx.lark").read_text(
            encoding="utf-8")


_build_lock = threading.Lock()
_parser: "Lark | None" = None
_table: "_Table | None" = None


def get_parser() -> "Lark":
    """The process-wide lark LALR parser: lark compiles the grammar on first use (~1 s, then
    its tables come from lark's on-disk cache, ~0.1 s). Parsing needs only ``get_table()``,
    which builds this once when no cached table fits; lark never parses (nor reduces)."""
    global _parser, _table
    with _build_lock:
        if _parser is None:
            from lark import Lark

            from fxc.front.lexer_lark import _FxLexer
            grammar = grammar_text()
            parser = Lark(grammar, parser="lalr", lexer=_FxLexer,
                          maybe_placeholders=False, cache=True)
            if _table is None:
                _table = _Table(parser)
                _save_table(_table, _grammar_key(grammar))
            _parser = parser
    return _parser


# The driver's table, marshalled in the user cache folder: loading it takes a few ms, where
# importing lark and building the Lark object (even from lark's own cache) takes ~0.15 s of
# every process.
TABLE_FORMAT = 5            # 5: CRC-32 check; 4: rules as specs in lark's order; 3: BLAKE2b
_MAGIC = b"fxc-lalr\n"


def lark_version() -> str:
    """The installed lark's version, read from its package source without importing it
    (importing lark costs ~50 ms: it imports all of its parsers and their dependencies).
    Found by the path finder (``importlib.machinery``: no ``importlib.util`` with
    contextlib, collections, functools) and read line by line (no ``re``, ~5 ms to compile
    the pattern in every process)."""
    import importlib.machinery
    spec = importlib.machinery.PathFinder.find_spec("lark")
    if spec is None:
        import importlib.util
        spec = importlib.util.find_spec("lark")
    if spec is not None and spec.origin:
        try:
            with open(spec.origin, encoding="utf-8") as f:
                for line in f:
                    version = _version_line(line)
                    if version is not None:
                        return version
        except OSError:
            pass
    import lark
    return str(lark.__version__)


def _version_line(line: str) -> str | None:
    """The string of ``__version__ = "1.2.3"`` (or ``__version__: str = '1.2.3'``), else None."""
    if not line.startswith("__version__"):
        return None
    rest = line[len("__version__"):].lstrip()
    if rest.startswith(":"):                       # an annotation: `: str`
        rest = rest[1:].lstrip()
        if not rest.startswith("str"):
            return None
        rest = rest[3:].lstrip()
    if not rest.startswith("="):
        return None
    rest = rest[1:].strip()
    if len(rest) < 3 or rest[0] not in "\"'":
        return None
    end = rest.find(rest[0], 1)
    return rest[1:end] if end > 1 else None


def _grammar_key(grammar: str) -> str:
    import sys
    text = f"{TABLE_FORMAT}/{lark_version()}/{sys.version}/{grammar}"
    return digest(text.encode("utf-8")).hex()[:32]


def _table_path(key: str) -> str:
    from fxc.source import user_cache_dir
    return os.path.join(user_cache_dir(), f"parser-{key}.marshal")


def _save_table(table: "_Table", key: str) -> None:
    """Write the table (best effort: a read-only cache folder only costs the next process)."""
    import marshal
    payload = marshal.dumps({"key": key, "start": table.start, "end": table.end,
                             "rows": table.rows, "rules": table.specs, "words": table.words,
                             "punct": table.punct, "terms": table.terms})
    try:
        write_atomic(_table_path(key), seal(_MAGIC, payload))
    except OSError:
        pass


def rule_specs(parser: "Lark") -> list[Spec]:
    """The grammar's rules, in lark's order, as plain tuples (fxc/front/reduce.py's ``Spec``).
    str(): a grammar lark has just compiled (no lark cache yet) names rules and symbols with
    lark Tokens, which marshal refuses; plain strings load the same."""
    inner = parser.parser.parser.parser          # ParsingFrontend -> LALR_Parser -> _Parser
    return [(str(rule.origin.name), None if rule.alias is None else str(rule.alias),
             bool(rule.options.keep_all_tokens), bool(rule.options.expand1),
             tuple((str(s.name), bool(s.is_term), bool(getattr(s, "filter_out", False)))
                   for s in rule.expansion))
            for rule in inner.callbacks]


def grammar_digest(grammar: str) -> str:
    """The grammar's own digest, which fxc/front/reductions.py records as ``GRAMMAR``."""
    return digest(grammar.encode("utf-8")).hex()[:32]


def _reductions(specs: list[Spec]) -> list[tuple[Any, int, str]]:
    """Per rule index: (its reduction, how many children it takes, the rule's name)."""
    # A written-out reduction also depends on how the rules below it are shaped (inlined or
    # not), which its rule's key does not say: for any grammar but the one reductions.py was
    # generated from (fx.lark edited, not regenerated) every rule gets the generic one.
    written = WRITTEN if GRAMMAR == grammar_digest(grammar_text()) else {}
    out = []
    for spec in specs:
        fn = reduction(spec, written)
        out.append((_unwrap_start(fn) if spec[0] == "start" else fn, len(spec[4]), spec[0]))
    return out


def _load_table(key: str) -> "_Table | None":
    import marshal
    try:
        with open(_table_path(key), "rb") as f:
            blob = f.read()
        payload = unseal(_MAGIC, blob)
        if payload is None:
            return None      # torn, corrupt or not ours: rebuilt by get_parser()
        data = marshal.loads(payload)
        if data["key"] != key:
            return None      # another grammar's table under this name: stale
        # the rules as saved: marshal gives tuples back as tuples, and the key says this
        # format wrote them (no copy of ~640 nested tuples)
        specs = data["rules"]
        table = _Table.__new__(_Table)
        table.start, table.end = data["start"], data["end"]
        # The rows as marshalled (a reduce names its rule by index into ``reduces``): no
        # pass over the ~13,000 actions to put the callbacks in.
        table.rows, table.specs, table.reduces = data["rows"], specs, _reductions(specs)
        table.chains = {}
        table.words, table.punct, table.terms = data["words"], data["punct"], data["terms"]
        return table
    except (OSError, EOFError, ValueError, TypeError, KeyError, IndexError):
        return None      # absent, or from another format: rebuilt by get_parser()


def get_table() -> "_Table":
    """The driver's table: from the marshalled copy when it matches the grammar, else built
    (and saved) with the Lark parser."""
    global _table
    if _table is None:
        with _build_lock:
            if _table is None:
                _table = _load_table(_grammar_key(grammar_text()))
        if _table is None:
            get_parser()
    assert _table is not None
    return _table

# --------------------------------------------------------------------------------------------
# Tree-less parsing: the LALR loop calls a reduction (fxc/front/reduce.py) per rule reduced.
#
# lark would build a Tree per reduction (filtering punctuation, inlining `_rules` and
# `?rules`, propagating positions) and a Transformer would walk it again; doing the same
# work in one function per rule is ~2x faster. Every value on the parser's stack is a Token
# or a `_V` (a value with the offsets it covers), so spans include the filtered tokens.


class _Builder:
    ast: "_ToAst | None" = None


_builder = _Builder()


class _Table:
    """The LALR table in the shape the driver wants: per state, terminal/rule name ->
    (True, next state) for a shift or (False, rule index) for a reduce, ``reduces[index]``
    being (reduction, size, rule name) and ``specs[index]`` the rule (the marshalled rows
    are used as they load); the keyword and punctuation terminals by text, for the lexer;
    and each terminal's pattern (kind 'str' or 're', text), for the syntax-error messages.
    ``chains`` remembers where a run of pass-through reductions ends (``_chain``)."""

    rows: dict
    specs: list[Spec]
    reduces: list[tuple[Any, int, str]]
    chains: dict[tuple[int, int, str], int]
    start: int
    end: int
    words: dict[str, str]
    punct: dict[str, str]
    terms: dict[str, tuple[str, str]]

    def __init__(self, parser: "Lark") -> None:
        from lark.parsers.lalr_analysis import Shift
        inner = parser.parser.parser.parser          # ParsingFrontend -> LALR_Parser -> _Parser
        pt = inner.parse_table
        self.start = pt.start_states["start"]
        self.end = pt.end_states["start"]
        index = {rule: i for i, rule in enumerate(inner.callbacks)}
        self.specs = rule_specs(parser)
        self.reduces = _reductions(self.specs)
        self.chains = {}
        # One tuple per distinct action (~1,200 of ~13,000 entries), which marshal then writes
        # once and refers to: the saved table loads without making the other ~12,000.
        shared: dict[tuple[bool, int], tuple[bool, int]] = {}

        def act(action: Any, arg: Any) -> tuple[bool, int]:
            a = (True, arg) if action is Shift else (False, index[arg])
            return shared.setdefault(a, a)

        self.rows = {state: {str(sym): act(action, arg) for sym, (action, arg) in acts.items()}
                     for state, acts in pt.states.items()}
        lexer = parser.parser.lexer
        self.words = lexer.lexer.words if hasattr(lexer, "lexer") else lexer.words
        self.punct = lexer.lexer.punct if hasattr(lexer, "lexer") else lexer.punct
        self.terms = {str(t.name): (str(t.pattern.type), str(t.pattern.value))
                      for t in parser.terminals}


class _State:
    """What error reporting needs of a failed parse (the shape of lark's ParserState)."""

    def __init__(self, rows: dict, position: Any) -> None:
        self.parse_conf = self
        self.states = rows
        self.position = position


def _run(table: _Table, text: str, tokens: "Tokens | None" = None) -> list:
    """The LALR(1) loop (lark's, without its per-token method calls): shift, or reduce
    through the rules' reductions, until '$END' reduces to the start symbol. ``tokens``:
    the preprocessor's tokens of ``text``, which the lexer takes (fxc/front/lexer.py)."""
    rows = table.rows
    reduces = table.reduces
    ast = _builder.ast
    first_child = _first_child
    chains = table.chains
    # ``state`` is always ``stack_s[-1]`` (the lexer reads the stack's top, the loop a local)
    state = table.start
    stack_s: list = [state]
    stack_v: list = []
    push_s = stack_s.append
    push_v = stack_v.append
    tok = None
    for tok in _lex(text, table.words, table.punct, rows, stack_s, tokens):
        kind = tok.type
        while True:
            act = rows[state].get(kind)
            if act is None:
                raise _unexpected(rows, stack_s, tok)
            if act[0]:
                state = act[1]
                push_s(state)
                push_v(tok)
                break
            cb, size, origin = reduces[act[1]]
            if cb is first_child:
                # `?unary: postfix` and the like (most reductions: each primary expression
                # climbs a dozen of them, postfix, unary, the binary levels, cond, assign,
                # expr): the value and its span stay, only the top state changes, so the
                # whole run depends on the state under it, the top state and the token alone
                key = (stack_s[-2], state, kind)
                top = chains.get(key)
                if top is None:
                    top = chains[key] = _chain(rows, reduces, key)
                state = stack_s[-1] = top
                continue
            if size == 1:
                # half the reductions: the value and the state replace the top ones in
                # place (two slice deletions and two appends cost ~3 % of the parse)
                stack_v[-1] = cb([stack_v[-1]], ast)
                state = stack_s[-1] = rows[stack_s[-2]][origin][1]
                continue
            if size == 2:
                # a quarter of them: as above, one pop each instead of a slice deletion
                c1 = stack_v.pop()
                stack_v[-1] = cb([stack_v[-1], c1], ast)
                stack_s.pop()
                state = stack_s[-1] = rows[stack_s[-2]][origin][1]
                continue
            if size == 3:
                # a sixth of them, the same way
                c2 = stack_v.pop()
                c1 = stack_v.pop()
                stack_v[-1] = cb([stack_v[-1], c1, c2], ast)
                stack_s.pop()
                stack_s.pop()
                state = stack_s[-1] = rows[stack_s[-2]][origin][1]
                continue
            if size:
                value = cb(stack_v[-size:], ast)
                del stack_s[-size:]
                del stack_v[-size:]
            else:
                value = cb([], ast)
            state = rows[stack_s[-1]][origin][1]
            push_s(state)
            push_v(value)
    end_tok = Token("$END", "", len(text), len(text))
    end = table.end
    while True:
        act = rows[stack_s[-1]].get("$END")
        if act is None or act[0]:
            raise _unexpected(rows, stack_s, end_tok)
        cb, size, origin = reduces[act[1]]
        if size:
            value = cb(stack_v[-size:], ast)
            del stack_s[-size:]
            del stack_v[-size:]
        else:
            value = cb([], ast)
        stack_s.append(rows[stack_s[-1]][origin][1])
        stack_v.append(value)
        if stack_s[-1] == end:
            return stack_v[-1]


def _chain(rows: dict, reduces: list[tuple[Any, int, str]], key: tuple[int, int, str]) -> int:
    """The top state after every pass-through reduction (``_first_child``) that ``kind``
    makes in ``top`` over ``below`` (``key``), one after another: the state where it shifts,
    reduces another rule, or has no action (the syntax error is then reported there).
    One entry per (state, state, terminal) the grammar reaches: bounded by the table."""
    below, top, kind = key
    below_row = rows[below]
    while True:
        act = rows[top].get(kind)
        if act is None or act[0]:
            return top
        cb, _size, origin = reduces[act[1]]
        if cb is not _first_child:
            return top
        top = below_row[origin][1]


def _unexpected(rows: dict, stack_s: list, tok: Token) -> UnexpectedToken:
    state = stack_s[-1]
    expected = {s for s in rows[state] if s.isupper() or s == "$END"}
    return UnexpectedToken(tok, expected, state=_State(rows, state))


def _unwrap_start(cb: Any) -> Any:
    """The start rule's reduction gives the module's items themselves, not a ``_V``."""
    def start(children: list, ast: _ToAst) -> list:
        return cb(children, ast).value
    return start
