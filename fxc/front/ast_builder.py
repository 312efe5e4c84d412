"""The AST builder: one ``_ToAst`` method per grammar rule, called by the LALR driver on
each reduction, turning tokens and child values into ``fxc.front.ast`` nodes.

Input:  the rule's children (tokens and already-built values) and a meta with their offsets.
Output: ``fxc.front.ast`` nodes (and the private helper records below for partial results).
Invariants:
- Every node's span is a pair of offsets into the parsed text covering all of its tokens.
- Diagnostics (reserved names, W0201, ...) go to the ``Diagnostics`` the builder was made
  with; the entry point keeps only those of the final, clean parse.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any

from fxc.front import ast as A
from fxc.front.tokens import Token
from fxc.diagnostics import Diagnostics
from fxc.source import Span

# --------------------------------------------------------------------------------------------
# Reserved words that may not be declared as names (HLSL keywords; contextual lexing would
# otherwise accept `float if;`).

RESERVED = frozenset("""
if else for while do switch case default return break continue discard struct typedef
true false in out inout uniform static const extern shared volatile groupshared inline
technique technique10 technique11 pass compile sampler_state stateblock_state register
packoffset cbuffer tbuffer asm row_major column_major fxgroup precise
""".split())

# --------------------------------------------------------------------------------------------
# Tree -> AST


@dataclass(frozen=True, slots=True)
class _Qual:
    """A type qualifier word, while its declaration is being built."""
    word: str


@dataclass(frozen=True, slots=True)
class _Prefix:
    """A declaration's qualifiers and type (and a struct defined in it), shared by its
    declarators."""
    quals: tuple[str, ...]
    type: A.TypeRef
    span: Span
    struct: A.Struct | None = None      # `struct S {...} x;`: the struct defined here


@dataclass(frozen=True, slots=True)
class _Sem:
    """A ``: SEMANTIC``, ``: register(...)`` or ``: packoffset(...)`` suffix of a declarator."""
    kind: str        # 'semantic', 'register', 'packoffset'
    text: str
    span: Span | None = None     # a semantic's name (where a bad semantic is reported)


@dataclass(frozen=True, slots=True)
class _Dim:
    """One ``[size]`` of a declarator."""
    size: Any


@dataclass(frozen=True, slots=True)
class _Annos:
    """A declaration's ``< ... >`` annotation block."""
    items: tuple[A.Annotation, ...]


@dataclass(frozen=True, slots=True)
class _Declarator:
    """One declarator of a declaration: name, array sizes, semantic, register, annotations and
    initializer."""
    span: Span
    name: str
    name_span: Span
    dims: tuple[Any, ...]
    semantic: str | None
    register: str | None
    packoffset: str | None
    annotations: tuple[A.Annotation, ...]
    init: Any


@dataclass(frozen=True, slots=True)
class _Args:
    """A call's argument list."""
    items: tuple[Any, ...]


@dataclass(frozen=True, slots=True)
class _Wrap:
    """A part of a statement (a ``for``'s condition or step, an index, a label), tagged until
    its statement is built."""
    kind: str        # 'cond', 'step', 'index', 'label'
    value: Any


_TYPE_MODS = frozenset(("row_major", "column_major", "unorm", "snorm"))
_INTERP = frozenset(("linear", "centroid", "nointerpolation", "noperspective", "sample",
                     "precise"))
_ESCAPES = {"n": "\n", "t": "\t", "r": "\r", "\\": "\\", '"': '"', "'": "'", "0": "\0",
            "a": "\a", "b": "\b", "f": "\f", "v": "\v", "?": "?"}


def _tok_span(t: Token) -> Span:
    return Span(t.start_pos or 0, t.end_pos or 0)


def _unescape(body: str) -> str:
    if "\\" not in body:
        return body
    out, i = [], 0
    while i < len(body):
        c = body[i]
        if c == "\\" and i + 1 < len(body):
            out.append(_ESCAPES.get(body[i + 1], body[i + 1]))
            i += 2
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _int_value(text: str) -> tuple[int, str]:
    body = text.rstrip("uUlL")
    suffix = text[len(body):].lower()
    if body[:2] in ("0x", "0X"):
        return int(body, 16), suffix
    if len(body) > 1 and body[0] == "0" and all(c in "01234567" for c in body):
        return int(body, 8), suffix          # C octal, as in HLSL
    return int(body), suffix


def _with_mods(t: A.TypeRef, mods: list[str]) -> A.TypeRef:
    if not mods:
        return t
    return dataclasses.replace(t, modifiers=t.modifiers + tuple(mods))


def _split_quals(quals: tuple[str, ...]) -> tuple[tuple[str, ...], list[str]]:
    storage = tuple(q for q in quals if q not in _TYPE_MODS)
    mods = [q for q in quals if q in _TYPE_MODS]
    return storage, mods


# C operator precedence (higher binds tighter); every binary operator is left-associative.
_PRECEDENCE = {"||": 1, "&&": 2, "|": 3, "^": 4, "&": 5, "==": 6, "!=": 6, "<": 7, ">": 7,
               "<=": 7, ">=": 7, "<<": 8, ">>": 8, "+": 9, "-": 9, "*": 10, "/": 10, "%": 10}


def _fold_binary(chain: list, paren: dict[int, Span]) -> Any:
    """``[a, '+', b, '*', c]`` -> ``Binary(+, a, Binary(*, b, c))`` (operator precedence).
    ``paren`` gives the span with its parentheses of an operand written ``(...)``."""
    operands: list = [chain[0]]
    ops: list[str] = []

    def reduce() -> None:
        right = operands.pop()
        left = operands.pop()
        span = Span(paren.get(id(left), left.span).start, paren.get(id(right), right.span).end)
        operands.append(A.Binary(span, ops.pop(), left, right))

    for i in range(1, len(chain), 2):
        op = chain[i].value
        prec = _PRECEDENCE[op]
        while ops and _PRECEDENCE[ops[-1]] >= prec:
            reduce()
        ops.append(op)
        operands.append(chain[i + 1])
    while ops:
        reduce()
    return operands[0]


class _ToAst:
    """One method per grammar rule (or alias), called by the parser on each reduction with
    the rule's span and its kept children; each returns an fxc.front.ast node or a helper."""

    def __init__(self, text: str, diags: Diagnostics) -> None:
        self.text = text
        self.diags = diags
        self.paren: dict[int, Span] = {}     # id(expr) -> span with its parentheses
        self._nested: list[A.Struct] = []    # structs defined in fields, not yet placed

    # -- helpers -----------------------------------------------------------------------
    @staticmethod
    def _sp(meta: Any) -> Span:
        # ``meta`` is the reduction's value (fxc/front/reduce.py); an empty rule's is (0, 0).
        # Most builders write ``Span(meta.start_pos, meta.end_pos)`` out instead: one call
        # fewer a node (~5,000 a batch of the samples); this is for the long lines.
        return Span(meta.start_pos, meta.end_pos)

    def _check_name(self, tok: Token) -> None:
        if tok.value in RESERVED:
            self.diags.error("E0205", f"'{tok.value}' is a reserved word and cannot be used "
                             "as a name", _tok_span(tok))

    # -- module ------------------------------------------------------------------------
    def start(self, meta: Any, ch: list) -> list:
        items: list = []
        for c in ch:
            if isinstance(c, list):
                items.extend(c)
            elif c is not None:
                items.append(c)
        return items + self._hoisted([])

    # -- types -------------------------------------------------------------------------
    def type(self, meta: Any, ch: list) -> A.TypeRef:
        name_tok = ch[0]
        name = name_tok.value
        args: list = []
        for a in ch[1:]:
            if isinstance(a, Token):
                args.append(_int_value(a.value)[0])
            else:
                args.append(a)
        span = Span(meta.start_pos, meta.end_pos)
        if name in ("vector", "matrix") and args and len(args) != (2 if name == "vector" else 3):
            # Before SM 6 the template arguments are all given or none (bare vector is
            # float4, bare matrix float4x4): vector<float> and matrix<float, 4> are errors.
            want = "<type, N>" if name == "vector" else "<type, rows, columns>"
            self.diags.error("E0219", f"'{name}' needs all its template arguments, {name}{want}, "
                             "or none", span)
        if name == "vector":     # vector<float,4> -> float4; bare vector is float4
            base = args[0].name if args and isinstance(args[0], A.TypeRef) else "float"
            n = args[1] if len(args) > 1 and isinstance(args[1], int) else 4
            return A.TypeRef(span, f"{base}{n}")
        if name == "matrix":     # matrix<float,4,4> -> float4x4
            base = args[0].name if args and isinstance(args[0], A.TypeRef) else "float"
            r = args[1] if len(args) > 1 and isinstance(args[1], int) else 4
            c = args[2] if len(args) > 2 and isinstance(args[2], int) else 4
            return A.TypeRef(span, f"{base}{r}x{c}")
        return A.TypeRef(span, name, tuple(args))

    def qualifier(self, meta: Any, ch: list) -> _Qual:
        return _Qual(ch[0].value)

    field_qual = param_qual = qualifier

    def decl_prefix(self, meta: Any, ch: list) -> _Prefix:
        t = ch[-1]
        if isinstance(t, A.Struct):
            return _Prefix(tuple(q.word for q in ch[:-1]), A.TypeRef(t.span, t.name),
                           Span(meta.start_pos, meta.end_pos), t)
        return _Prefix(tuple(q.word for q in ch[:-1]), t, Span(meta.start_pos, meta.end_pos))

    # -- declarators -------------------------------------------------------------------
    def array_dim(self, meta: Any, ch: list) -> _Dim:
        return _Dim(ch[0] if ch else None)

    def semantic(self, meta: Any, ch: list) -> _Sem:
        return _Sem("semantic", ch[0].value, _tok_span(ch[0]))

    def _inside_parens(self, meta: Any) -> str:
        raw = self.text[meta.start_pos:meta.end_pos]
        return re.sub(r"\s+", "", raw[raw.index("(") + 1:raw.rindex(")")])

    def register(self, meta: Any, ch: list) -> _Sem:
        return _Sem("register", self._inside_parens(meta))       # 'c0', 'ps_3_0,s0', 'b1'

    def packoffset(self, meta: Any, ch: list) -> _Sem:
        return _Sem("packoffset", self._inside_parens(meta))     # 'c1.y'

    def reg_arg(self, meta: Any, ch: list) -> Any:
        return None          # register() and packoffset() read their text from the source

    def annotations(self, meta: Any, ch: list) -> _Annos:
        return _Annos(tuple(a for group in ch for a in group))

    def annotation(self, meta: Any, ch: list) -> list[A.Annotation]:
        """One annotation per declarator (`int width = 64, height = 64;` gives two)."""
        rest = [c for c in ch if not isinstance(c, _Qual)]
        type_ = rest[0]
        out: list[A.Annotation] = []
        i = 1
        while i < len(rest):
            name = rest[i]
            j = i + 1
            while j < len(rest) and isinstance(rest[j], _Dim):
                j += 1
            # `int a[2] = {1,2}` keeps its array type (the dims are not kept apart)
            value = rest[j]
            out.append(A.Annotation(Span(meta.start_pos, meta.end_pos), type_, name.value, value))
            i = j + 1
        return out

    def last_annotation(self, meta: Any, ch: list) -> list[A.Annotation]:
        out = self.annotation(meta, ch)
        a = out[-1]
        self.diags.warning("W0201", f"missing ';' after annotation '{a.name}'",
                           Span(a.span.end, a.span.end))
        return out

    def declarator(self, meta: Any, ch: list) -> _Declarator:
        name = ch[0]
        self._check_name(name)
        dims: list = []
        sem = reg = pack = None
        annos: tuple = ()
        init = None
        for c in ch[1:]:
            if isinstance(c, _Dim):
                dims.append(c.size)
            elif isinstance(c, _Sem):
                if c.kind == "semantic":
                    sem = c.text
                elif c.kind == "register":
                    reg = c.text
                else:
                    pack = c.text
            elif isinstance(c, _Annos):
                annos = c.items
            else:
                init = c
        return _Declarator(self._sp(meta), name.value, _tok_span(name), tuple(dims), sem, reg,
                           pack, annos, init)

    def _variables(self, prefix: _Prefix, decls: list[_Declarator]) -> list[A.Variable]:
        storage, mods = _split_quals(prefix.quals)
        type_ = _with_mods(prefix.type, mods)
        out = []
        for d in decls:
            span = Span(prefix.span.start, d.span.end)
            out.append(A.Variable(span, d.name, type_, d.dims, storage, d.semantic, d.register,
                                  d.packoffset, d.annotations, d.init, name_span=d.name_span))
        return out

    def _no_struct_here(self, prefix: _Prefix, where: str) -> None:
        if prefix.struct is not None:
            self.diags.error("E0204", f"a struct cannot be defined {where}", prefix.struct.span)

    def var_decl(self, meta: Any, ch: list) -> list:
        prefix: _Prefix = ch[0]
        if prefix.struct is not None:            # `struct S {...} x;`: the struct, then x
            return self._hoisted([prefix.struct, *self._variables(prefix, ch[1:])])
        return self._variables(prefix, ch[1:])

    def decl_core(self, meta: Any, ch: list) -> A.DeclStmt:
        prefix: _Prefix = ch[0]
        self._no_struct_here(prefix, "inside a function")
        return A.DeclStmt(self._sp(meta), tuple(self._variables(prefix, ch[1:])))

    def local_decl(self, meta: Any, ch: list) -> A.DeclStmt:
        return dataclasses.replace(ch[0], span=Span(meta.start_pos, meta.end_pos))

    def init_list(self, meta: Any, ch: list) -> A.InitList:
        return A.InitList(Span(meta.start_pos, meta.end_pos), tuple(ch))

    # -- structs, typedefs, buffers ----------------------------------------------------
    def struct_def(self, meta: Any, ch: list) -> A.Struct:
        name = ""
        base = None
        fields: list[A.Field] = []
        for c in ch:
            if isinstance(c, Token) and not name:
                name = c.value
                self._check_name(c)
            elif isinstance(c, Token):
                base = c.value
            else:
                fields.extend(c)
        if not name:
            name = f"__anon_struct_{meta.start_pos}"
        return A.Struct(Span(meta.start_pos, meta.end_pos), name, tuple(fields), base)

    def struct_decl(self, meta: Any, ch: list) -> list:
        return self._hoisted([ch[0]])

    def _hoisted(self, items: list) -> list:
        """``items`` of a top-level declaration, after the structs defined in its fields."""
        nested, self._nested = self._nested, []
        return [*nested, *items]

    def field(self, meta: Any, ch: list) -> list[A.Field]:
        quals = [q.word for q in ch if isinstance(q, _Qual)]
        rest = [c for c in ch if not isinstance(c, _Qual)]
        interp = tuple(q for q in quals if q in _INTERP)
        mods = [q for q in quals if q not in _INTERP]
        if isinstance(rest[0], A.Struct):
            # Reductions are bottom-up: this struct is complete before the one holding it, so
            # it is declared first (``_hoisted``) and the field names it.
            self._nested.append(rest[0])
            rest[0] = A.TypeRef(rest[0].span, rest[0].name)
        type_ = _with_mods(rest[0], mods)
        out = []
        for name, decl_span, dims, sem in rest[1:]:
            out.append(A.Field(Span(meta.start_pos, decl_span.end), name, type_, dims,
                               sem and sem.text, interp, sem and sem.span))
        return out

    def field_declarator(self, meta: Any, ch: list) -> tuple:
        name = ch[0]
        self._check_name(name)
        dims = tuple(c.size for c in ch[1:] if isinstance(c, _Dim))
        sem = next((c for c in ch[1:] if isinstance(c, _Sem)), None)
        return (name.value, Span(meta.start_pos, meta.end_pos), dims, sem)

    def typedef(self, meta: Any, ch: list) -> A.Typedef:
        quals = [q.word for q in ch if isinstance(q, _Qual)]
        rest = [c for c in ch if not isinstance(c, _Qual)]
        type_, name = rest[0], rest[1]
        self._check_name(name)
        dims = tuple(d.size for d in rest[2:] if isinstance(d, _Dim))
        return A.Typedef(self._sp(meta), name.value, _with_mods(type_, quals), dims)

    def typedef_struct(self, meta: Any, ch: list) -> list:
        st: A.Struct = ch[0]
        name = ch[1]
        self._check_name(name)
        if st.name.startswith("__anon_struct_"):
            return self._hoisted([dataclasses.replace(st, name=name.value, span=self._sp(meta))])
        return self._hoisted([st, A.Typedef(Span(meta.start_pos, meta.end_pos), name.value,
                                            A.TypeRef(st.span, st.name))])

    def cbuffer(self, meta: Any, ch: list) -> list:
        kind, name = ch[0].value, ch[1]
        self._check_name(name)
        reg = None
        annos: tuple = ()
        members: list[A.Variable] = []
        for c in ch[2:]:
            if isinstance(c, _Sem):
                reg = c.text
            elif isinstance(c, _Annos):
                annos = c.items
            else:
                members.extend(c)
        # A struct defined with a member (`struct S {...} m;`) is declared before the buffer.
        structs = [m for m in members if isinstance(m, A.Struct)]
        members = [m for m in members if not isinstance(m, A.Struct)]
        return [*structs, A.Buffer(self._sp(meta), kind, name.value, reg, tuple(members), annos)]

    # -- functions ---------------------------------------------------------------------
    def attribute(self, meta: Any, ch: list) -> A.Attribute:
        return A.Attribute(Span(meta.start_pos, meta.end_pos), ch[0].value, tuple(ch[1:]))

    def function(self, meta: Any, ch: list) -> A.Function:
        attrs = tuple(c for c in ch if isinstance(c, A.Attribute))
        rest = [c for c in ch if not isinstance(c, A.Attribute)]
        prefix: _Prefix = rest[0]
        self._no_struct_here(prefix, "as a return type")
        name: Token = rest[1]
        self._check_name(name)
        params: tuple = ()
        sem = sem_span = None
        body = None
        for c in rest[2:]:
            if isinstance(c, _Args):
                params = c.items
            elif isinstance(c, _Sem):
                sem, sem_span = c.text, c.span
            elif isinstance(c, A.Block):
                body = c
        storage, mods = _split_quals(prefix.quals)
        return A.Function(self._sp(meta), name.value, _with_mods(prefix.type, mods), params, body,
                          sem, attrs, storage, _tok_span(name), sem_span)

    def params(self, meta: Any, ch: list) -> _Args:
        if len(ch) == 1 and not ch[0].name and ch[0].type.name == "void":
            return _Args(())                     # `f(void)`
        return _Args(tuple(ch))

    def param(self, meta: Any, ch: list) -> A.Param:
        quals = [q.word for q in ch if isinstance(q, _Qual)]
        rest = [c for c in ch if not isinstance(c, _Qual)]
        type_ = rest[0]
        name = rest[1] if len(rest) > 1 and isinstance(rest[1], Token) else None
        if name is not None:
            self._check_name(name)
        dims: list = []
        sem = sem_span = None
        default = None
        for c in rest[2 if name is not None else 1:]:
            if isinstance(c, _Dim):
                dims.append(c.size)
            elif isinstance(c, _Sem):
                sem, sem_span = c.text, c.span
            else:
                default = c
        storage = tuple(q for q in quals if q not in _TYPE_MODS)
        mods = [q for q in quals if q in _TYPE_MODS]
        return A.Param(self._sp(meta), (name.value if name is not None else ""), _with_mods(type_, mods), storage,
                       tuple(dims), sem, default,
                       name_span=_tok_span(name) if name is not None else None,
                       semantic_span=sem_span)

    # -- statements --------------------------------------------------------------------
    def block(self, meta: Any, ch: list) -> A.Block:
        return A.Block(Span(meta.start_pos, meta.end_pos), tuple(ch))

    def expr_stmt(self, meta: Any, ch: list) -> A.ExprStmt:
        return A.ExprStmt(Span(meta.start_pos, meta.end_pos), ch[0])

    def empty_stmt(self, meta: Any, ch: list) -> A.Empty:
        return A.Empty(Span(meta.start_pos, meta.end_pos))

    @staticmethod
    def _attrs(ch: list) -> tuple[tuple[A.Attribute, ...], list]:
        attrs = tuple(c for c in ch if isinstance(c, A.Attribute))
        return attrs, [c for c in ch if not isinstance(c, A.Attribute)]

    def if_stmt(self, meta: Any, ch: list) -> A.If:
        attrs, rest = self._attrs(ch)
        return A.If(self._sp(meta), rest[0], rest[1], rest[2] if len(rest) > 2 else None, attrs)

    def for_stmt(self, meta: Any, ch: list) -> A.For:
        attrs, rest = self._attrs(ch)
        body = rest[-1]
        init = cond = step = None
        for c in rest[:-1]:
            if isinstance(c, _Wrap):
                if c.kind == "cond":
                    cond = c.value
                else:
                    step = c.value
            else:
                init = c
        return A.For(Span(meta.start_pos, meta.end_pos), init, cond, step, body, attrs)

    def for_init_decl(self, meta: Any, ch: list) -> A.DeclStmt:
        return ch[0]

    def for_init_expr(self, meta: Any, ch: list) -> A.ExprStmt:
        return A.ExprStmt(Span(meta.start_pos, meta.end_pos), ch[0])

    def for_cond(self, meta: Any, ch: list) -> _Wrap:
        return _Wrap("cond", ch[0])

    def for_step(self, meta: Any, ch: list) -> _Wrap:
        return _Wrap("step", ch[0])

    def while_stmt(self, meta: Any, ch: list) -> A.While:
        attrs, rest = self._attrs(ch)
        return A.While(Span(meta.start_pos, meta.end_pos), rest[0], rest[1], attrs)

    def do_stmt(self, meta: Any, ch: list) -> A.DoWhile:
        attrs, rest = self._attrs(ch)
        return A.DoWhile(Span(meta.start_pos, meta.end_pos), rest[0], rest[1], attrs)

    def switch_stmt(self, meta: Any, ch: list) -> A.Switch:
        attrs, rest = self._attrs(ch)
        return A.Switch(Span(meta.start_pos, meta.end_pos), rest[0], tuple(rest[1:]), attrs)

    def case_clause(self, meta: Any, ch: list) -> A.Case:
        labels = tuple(c.value for c in ch if isinstance(c, _Wrap))
        body = tuple(c for c in ch if not isinstance(c, _Wrap))
        return A.Case(Span(meta.start_pos, meta.end_pos), labels, body)

    def case_label(self, meta: Any, ch: list) -> _Wrap:
        return _Wrap("label", ch[0])

    def default_label(self, meta: Any, ch: list) -> _Wrap:
        return _Wrap("label", None)

    def return_stmt(self, meta: Any, ch: list) -> A.Return:
        return A.Return(Span(meta.start_pos, meta.end_pos), ch[0] if ch else None)

    def break_stmt(self, meta: Any, ch: list) -> A.Break:
        return A.Break(Span(meta.start_pos, meta.end_pos))

    def continue_stmt(self, meta: Any, ch: list) -> A.Continue:
        return A.Continue(Span(meta.start_pos, meta.end_pos))

    def discard_stmt(self, meta: Any, ch: list) -> A.Discard:
        return A.Discard(Span(meta.start_pos, meta.end_pos))

    # -- expressions -------------------------------------------------------------------
    def comma(self, meta: Any, ch: list) -> A.Comma:
        return A.Comma(Span(meta.start_pos, meta.end_pos), tuple(ch))

    def assign_op(self, meta: Any, ch: list) -> str:
        return ch[0].value

    def assign(self, meta: Any, ch: list) -> A.Assign:
        return A.Assign(Span(meta.start_pos, meta.end_pos), ch[1], ch[0], ch[2])

    def conditional(self, meta: Any, ch: list) -> A.Conditional:
        return A.Conditional(self._sp(meta), _fold_binary(ch[:-2], self.paren), ch[-2], ch[-1])

    def binary_chain(self, meta: Any, ch: list) -> A.Binary:
        return _fold_binary(ch, self.paren)

    def paren_expr(self, meta: Any, ch: list) -> Any:
        # `(e)` is `e` in the AST; remember the parentheses for the span of `(a + b) * c`.
        self.paren[id(ch[0])] = Span(meta.start_pos, meta.end_pos)
        return ch[0]

    def cast(self, meta: Any, ch: list) -> A.Cast:
        dims = tuple(d.size for d in ch[1:-1] if isinstance(d, _Dim))
        return A.Cast(Span(meta.start_pos, meta.end_pos), ch[0], dims, ch[-1])

    def _unary(op: str):  # type: ignore[misc]
        def method(self: "_ToAst", meta: Any, ch: list) -> A.Unary:
            return A.Unary(Span(meta.start_pos, meta.end_pos), op, ch[0])
        return method

    pre_inc = _unary("++")
    pre_dec = _unary("--")
    neg = _unary("-")
    pos = _unary("+")
    not_ = _unary("!")
    bitnot = _unary("~")

    def post_inc(self, meta: Any, ch: list) -> A.Postfix:
        return A.Postfix(Span(meta.start_pos, meta.end_pos), "++", ch[0])

    def post_dec(self, meta: Any, ch: list) -> A.Postfix:
        return A.Postfix(Span(meta.start_pos, meta.end_pos), "--", ch[0])

    def index(self, meta: Any, ch: list) -> A.Index:
        return A.Index(Span(meta.start_pos, meta.end_pos), ch[0], ch[1])

    def member(self, meta: Any, ch: list) -> A.Member:
        return A.Member(Span(meta.start_pos, meta.end_pos), ch[0], ch[1].value)

    def method_call(self, meta: Any, ch: list) -> A.MethodCall:
        args: tuple = ch[2].items if len(ch) > 2 else ()
        return A.MethodCall(Span(meta.start_pos, meta.end_pos), ch[0], ch[1].value, args)

    def args(self, meta: Any, ch: list) -> _Args:
        return _Args(tuple(ch))

    def int_lit(self, meta: Any, ch: list) -> A.IntLit:
        value, suffix = _int_value(ch[0].value)
        return A.IntLit(Span(meta.start_pos, meta.end_pos), value, suffix)

    def float_lit(self, meta: Any, ch: list) -> A.FloatLit:
        text = ch[0].value
        body = text.rstrip("fFhHlL")
        suffix = text[len(body):].lower()
        return A.FloatLit(Span(meta.start_pos, meta.end_pos), float(body), text, suffix)

    def true_lit(self, meta: Any, ch: list) -> A.BoolLit:
        return A.BoolLit(Span(meta.start_pos, meta.end_pos), True)

    def false_lit(self, meta: Any, ch: list) -> A.BoolLit:
        return A.BoolLit(Span(meta.start_pos, meta.end_pos), False)

    def string_lit(self, meta: Any, ch: list) -> A.StringLit:
        return A.StringLit(self._sp(meta), "".join(_unescape(t.value[1:-1]) for t in ch))

    def var(self, meta: Any, ch: list) -> A.Ident:
        return A.Ident(Span(meta.start_pos, meta.end_pos), ch[0].value)

    def call(self, meta: Any, ch: list) -> A.Call | A.CompileExpr:
        name = ch[0].value
        args: tuple = ch[1].items if len(ch) > 1 else ()
        span = Span(meta.start_pos, meta.end_pos)
        # D3D10 `CompileShader(vs_4_0, VS(args))` is the same thing as `compile vs_4_0 VS(args)`.
        if (name == "CompileShader" and len(args) == 2 and isinstance(args[0], A.Ident)
                and isinstance(args[1], A.Call)):
            return A.CompileExpr(span, args[0].name, args[1].name, args[1].args)
        return A.Call(span, name, args)

    def constructor(self, meta: Any, ch: list) -> A.Constructor:
        args: tuple = ch[1].items if len(ch) > 1 else ()
        return A.Constructor(Span(meta.start_pos, meta.end_pos), ch[0], args)

    def compile_expr(self, meta: Any, ch: list) -> A.CompileExpr:
        args: tuple = ch[2].items if len(ch) > 2 else ()
        return A.CompileExpr(Span(meta.start_pos, meta.end_pos), ch[0].value, ch[1].value, args)

    def sampler_state(self, meta: Any, ch: list) -> A.StateBlock:
        return A.StateBlock(Span(meta.start_pos, meta.end_pos), tuple(ch), "sampler_state")

    def stateblock_state(self, meta: Any, ch: list) -> A.StateBlock:
        return A.StateBlock(Span(meta.start_pos, meta.end_pos), tuple(ch), "stateblock_state")

    def state_body(self, meta: Any, ch: list) -> A.StateBlock:
        return A.StateBlock(Span(meta.start_pos, meta.end_pos), tuple(ch), "")

    # -- techniques --------------------------------------------------------------------
    def technique(self, meta: Any, ch: list) -> A.Technique:
        kind = ch[0].value
        name = None
        annos: tuple = ()
        passes: list[A.Pass] = []
        for c in ch[1:]:
            if isinstance(c, Token):
                name = c.value
            elif isinstance(c, _Annos):
                annos = c.items
            else:
                passes.append(c)
        return A.Technique(Span(meta.start_pos, meta.end_pos), name, kind, annos, tuple(passes))

    def fxgroup(self, meta: Any, ch: list) -> A.FxGroup:
        annos: tuple = ()
        techs: list = []
        for c in ch[1:]:
            if isinstance(c, _Annos):
                annos = c.items
            else:
                techs.append(c)
        return A.FxGroup(Span(meta.start_pos, meta.end_pos), ch[0].value, annos, tuple(techs))

    def pass_(self, meta: Any, ch: list) -> A.Pass:
        name = None
        annos: tuple = ()
        states: list = []
        for c in ch:
            if isinstance(c, Token):
                name = c.value
            elif isinstance(c, _Annos):
                annos = c.items
            else:
                states.append(c)
        return A.Pass(Span(meta.start_pos, meta.end_pos), name, annos, tuple(states))

    def state_index(self, meta: Any, ch: list) -> _Wrap:
        return _Wrap("index", _int_value(ch[0].value)[0])

    def state_assign(self, meta: Any, ch: list) -> A.StateAssign:
        index = None
        if len(ch) == 3:
            index = ch[1].value
        return A.StateAssign(Span(meta.start_pos, meta.end_pos), ch[0].value, index, ch[-1])

    def angle_ident(self, meta: Any, ch: list) -> A.Ident:
        return A.Ident(Span(meta.start_pos, meta.end_pos), ch[0].value, angle=True)

    def asm_block(self, meta: Any, ch: list) -> A.AsmBlock:
        text = ch[0].value
        return A.AsmBlock(Span(meta.start_pos, meta.end_pos), text[text.index("{") + 1:-1])

    def state_call(self, meta: Any, ch: list) -> A.StateAssign:
        name = ch[0]
        args: tuple = ch[1].items if len(ch) > 1 else ()
        span = Span(meta.start_pos, meta.end_pos)
        if not args:
            self.diags.error("E0207", f"'{name}' needs an argument (use NULL to unbind)",
                             _tok_span(name))
            return A.StateAssign(span, name.value, None, A.Ident(_tok_span(name), "NULL"),
                                 call_form=True)
        return A.StateAssign(span, name.value, None, args[0], tuple(args[1:]), call_form=True)






