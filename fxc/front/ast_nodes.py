"""The AST's node classes. GENERATED from ast.cfg by ``python -m fxc.front.ast_gen``: do not
edit; edit ast.cfg and run the generator (tests/front/test_ast_gen.py checks they agree).

Import the nodes from ``fxc.front.ast``, which re-exports them with the tree helpers and
documents the tree's invariants. Each class behaves as ``@dataclass(frozen=True, slots=True)``
(see fxc/front/ast_gen.py for what that covers), written out so import costs no ``exec``.
"""
from __future__ import annotations

import dataclasses as _dc
from operator import attrgetter as _key
from typing import TYPE_CHECKING, Any, ClassVar, Union

if TYPE_CHECKING:
    from fxc.source import SourceMap, Span

_set = object.__setattr__
# dataclasses.fields() keeps the records whose kind is the module's (private) _FIELD marker;
# fetched once here, and tests/front/test_ast_gen.py checks that fields()/replace() still work.
_KIND = getattr(_dc, "_FIELD")


class Node:
    """What every node shares: immutability, equality and hashing by the compared fields
    (``_cmp``), the repr of the shown ones, and the dataclass field records (made once per
    class from its annotations and ``__init__`` defaults)."""
    __slots__ = ()
    __match_args__: ClassVar[tuple[str, ...]] = ()
    __dataclass_fields__: ClassVar[dict[str, _dc.Field[Any]]]
    _cmp: ClassVar[Any]                          # operator.attrgetter of the compared fields
    _hidden: ClassVar[tuple[str, ...]] = ()      # fields left out of repr
    _uncompared: ClassVar[tuple[str, ...]] = ()  # fields left out of ==, hash

    def __init_subclass__(cls) -> None:
        names = cls.__match_args__
        defaults = cls.__init__.__defaults__ or ()
        first = len(names) - len(defaults)
        out: dict[str, _dc.Field[Any]] = {}
        for i, name in enumerate(names):
            f: _dc.Field[Any] = _dc.field(
                default=defaults[i - first] if i >= first else _dc.MISSING,
                compare=name not in cls._uncompared, repr=name not in cls._hidden)
            f.name, f.type, f.kw_only = name, cls.__annotations__[name], False
            setattr(f, "_field_type", _KIND)
            out[name] = f
        cls.__dataclass_fields__ = out

    def __setattr__(self, name: str, value: object) -> None:
        raise _dc.FrozenInstanceError(f"cannot assign to field {name!r}")

    def __delattr__(self, name: str) -> None:
        raise _dc.FrozenInstanceError(f"cannot delete field {name!r}")

    def __eq__(self, other: object) -> bool:
        if type(other) is not type(self):
            return NotImplemented
        return bool(self._cmp(self) == self._cmp(other))

    def __hash__(self) -> int:
        return hash(self._cmp(self))

    def __repr__(self) -> str:
        shown = ", ".join(f"{n}={getattr(self, n)!r}" for n in self.__match_args__
                          if n not in self._hidden)
        return f"{type(self).__name__}({shown})"

    def __reduce__(self) -> tuple[Any, ...]:
        return (type(self), tuple(getattr(self, n) for n in self.__match_args__))


# --------------------------------------------------------------------------------------------
# Types (as written)


class TypeRef(Node):
    __slots__ = ('span', 'name', 'args', 'modifiers')
    __match_args__ = ('span', 'name', 'args', 'modifiers')
    _cmp = _key('span', 'name', 'args', 'modifiers')
    span: Span
    name: str                               # 'float4', 'float4x4', 'sampler2D', 'MyStruct'
    args: tuple[TypeRef | int, ...]         # template arguments: Texture2D<float4>, Buffer<..>
    modifiers: tuple[str, ...]              # 'row_major', 'column_major', 'unorm', 'snorm', 'const'

    def __init__(
            self,
            span: Span,
            name: str,
            args: tuple[TypeRef | int, ...] = (),
            modifiers: tuple[str, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'args', args)
        _set(self, 'modifiers', modifiers)


# --------------------------------------------------------------------------------------------
# Expressions


class IntLit(Node):
    __slots__ = ('span', 'value', 'suffix')
    __match_args__ = ('span', 'value', 'suffix')
    _cmp = _key('span', 'value', 'suffix')
    span: Span
    value: int
    suffix: str                             # '', 'u', 'l'

    def __init__(self, span: Span, value: int, suffix: str = "") -> None:
        _set(self, 'span', span)
        _set(self, 'value', value)
        _set(self, 'suffix', suffix)


class FloatLit(Node):
    __slots__ = ('span', 'value', 'text', 'suffix')
    __match_args__ = ('span', 'value', 'text', 'suffix')
    _cmp = _key('span', 'value', 'text', 'suffix')
    span: Span
    value: float
    text: str                               # as written, e.g. '1.0f' (for messages and exact folding)
    suffix: str                             # '', 'f', 'h', 'l'

    def __init__(self, span: Span, value: float, text: str, suffix: str = "") -> None:
        _set(self, 'span', span)
        _set(self, 'value', value)
        _set(self, 'text', text)
        _set(self, 'suffix', suffix)


class BoolLit(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: bool

    def __init__(self, span: Span, value: bool) -> None:
        _set(self, 'span', span)
        _set(self, 'value', value)


class StringLit(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: str                              # without quotes, escapes resolved, adjacent literals joined

    def __init__(self, span: Span, value: str) -> None:
        _set(self, 'span', span)
        _set(self, 'value', value)


class Ident(Node):
    __slots__ = ('span', 'name', 'angle')
    __match_args__ = ('span', 'name', 'angle')
    _cmp = _key('span', 'name', 'angle')
    span: Span
    name: str
    angle: bool                             # written as <name> in a state assignment

    def __init__(self, span: Span, name: str, angle: bool = False) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'angle', angle)


class Unary(Node):
    __slots__ = ('span', 'op', 'operand')
    __match_args__ = ('span', 'op', 'operand')
    _cmp = _key('span', 'op', 'operand')
    span: Span
    op: str                                 # '-', '+', '!', '~', '++' (prefix), '--' (prefix)
    operand: Expr

    def __init__(self, span: Span, op: str, operand: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'op', op)
        _set(self, 'operand', operand)


class Postfix(Node):
    __slots__ = ('span', 'op', 'operand')
    __match_args__ = ('span', 'op', 'operand')
    _cmp = _key('span', 'op', 'operand')
    span: Span
    op: str                                 # '++', '--'
    operand: Expr

    def __init__(self, span: Span, op: str, operand: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'op', op)
        _set(self, 'operand', operand)


class Binary(Node):
    __slots__ = ('span', 'op', 'left', 'right')
    __match_args__ = ('span', 'op', 'left', 'right')
    _cmp = _key('span', 'op', 'left', 'right')
    span: Span
    op: str                                 # '+ - * / % << >> < > <= >= == != & | ^ && ||'
    left: Expr
    right: Expr

    def __init__(self, span: Span, op: str, left: Expr, right: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'op', op)
        _set(self, 'left', left)
        _set(self, 'right', right)


class Assign(Node):
    __slots__ = ('span', 'op', 'target', 'value')
    __match_args__ = ('span', 'op', 'target', 'value')
    _cmp = _key('span', 'op', 'target', 'value')
    span: Span
    op: str                                 # '=', '+=', '-=', '*=', '/=', '%=', '<<=', '>>=', '&=', '|=', '^='
    target: Expr
    value: Expr

    def __init__(self, span: Span, op: str, target: Expr, value: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'op', op)
        _set(self, 'target', target)
        _set(self, 'value', value)


class Conditional(Node):
    __slots__ = ('span', 'cond', 'then', 'else_')
    __match_args__ = ('span', 'cond', 'then', 'else_')
    _cmp = _key('span', 'cond', 'then', 'else_')
    span: Span
    cond: Expr
    then: Expr
    else_: Expr

    def __init__(self, span: Span, cond: Expr, then: Expr, else_: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'cond', cond)
        _set(self, 'then', then)
        _set(self, 'else_', else_)


class Comma(Node):
    __slots__ = ('span', 'exprs')
    __match_args__ = ('span', 'exprs')
    _cmp = _key('span', 'exprs')
    span: Span
    exprs: tuple[Expr, ...]

    def __init__(self, span: Span, exprs: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'exprs', exprs)


class Call(Node):
    """A call of a user function or an intrinsic by name: ``mul(a, b)``, ``VS(x)``."""
    __slots__ = ('span', 'name', 'args')
    __match_args__ = ('span', 'name', 'args')
    _cmp = _key('span', 'name', 'args')
    span: Span
    name: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, name: str, args: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'args', args)


class MethodCall(Node):
    """``tex.Sample(s, uv)``, ``tex.GetDimensions(w, h)``."""
    __slots__ = ('span', 'object', 'method', 'args')
    __match_args__ = ('span', 'object', 'method', 'args')
    _cmp = _key('span', 'object', 'method', 'args')
    span: Span
    object: Expr
    method: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, object: Expr, method: str, args: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'object', object)
        _set(self, 'method', method)
        _set(self, 'args', args)


class Constructor(Node):
    """``float4(a, b)``, ``float3x3(r0, r1, r2)`` (a built-in type used as a function)."""
    __slots__ = ('span', 'type', 'args')
    __match_args__ = ('span', 'type', 'args')
    _cmp = _key('span', 'type', 'args')
    span: Span
    type: TypeRef
    args: tuple[Expr, ...]

    def __init__(self, span: Span, type: TypeRef, args: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'type', type)
        _set(self, 'args', args)


class Cast(Node):
    """C-style ``(float3)x`` or ``(MyStruct)0``."""
    __slots__ = ('span', 'type', 'array_dims', 'operand')
    __match_args__ = ('span', 'type', 'array_dims', 'operand')
    _cmp = _key('span', 'type', 'array_dims', 'operand')
    span: Span
    type: TypeRef
    array_dims: tuple[Expr | None, ...]
    operand: Expr

    def __init__(
            self,
            span: Span,
            type: TypeRef,
            array_dims: tuple[Expr | None, ...],
            operand: Expr,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'type', type)
        _set(self, 'array_dims', array_dims)
        _set(self, 'operand', operand)


class Member(Node):
    """``a.b``: struct field, vector swizzle (``v.xyz``, ``1.0.xxx``) or matrix swizzle (``m._m00_11``)."""
    __slots__ = ('span', 'object', 'name')
    __match_args__ = ('span', 'object', 'name')
    _cmp = _key('span', 'object', 'name')
    span: Span
    object: Expr
    name: str

    def __init__(self, span: Span, object: Expr, name: str) -> None:
        _set(self, 'span', span)
        _set(self, 'object', object)
        _set(self, 'name', name)


class Index(Node):
    __slots__ = ('span', 'object', 'index')
    __match_args__ = ('span', 'object', 'index')
    _cmp = _key('span', 'object', 'index')
    span: Span
    object: Expr
    index: Expr

    def __init__(self, span: Span, object: Expr, index: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'object', object)
        _set(self, 'index', index)


class InitList(Node):
    """``{ a, b, {c, d} }`` initialiser (globals, locals, annotations)."""
    __slots__ = ('span', 'items')
    __match_args__ = ('span', 'items')
    _cmp = _key('span', 'items')
    span: Span
    items: tuple[Expr, ...]

    def __init__(self, span: Span, items: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'items', items)


class CompileExpr(Node):
    """``compile vs_2_0 VS(1, true)`` and ``CompileShader(vs_4_0, VS())``."""
    __slots__ = ('span', 'profile', 'entry', 'args')
    __match_args__ = ('span', 'profile', 'entry', 'args')
    _cmp = _key('span', 'profile', 'entry', 'args')
    span: Span
    profile: str
    entry: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, profile: str, entry: str, args: tuple[Expr, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'profile', profile)
        _set(self, 'entry', entry)
        _set(self, 'args', args)


class AsmBlock(Node):
    """``asm { ... }`` shader (recognised, reported unsupported)."""
    __slots__ = ('span', 'text')
    __match_args__ = ('span', 'text')
    _cmp = _key('span', 'text')
    span: Span
    text: str

    def __init__(self, span: Span, text: str) -> None:
        _set(self, 'span', span)
        _set(self, 'text', text)


class StateBlock(Node):
    """``sampler_state { Texture = <t>; MinFilter = Linear; }`` or the body of a state object
    declaration ``BlendState b { BlendEnable[0] = TRUE; }``.
    """
    __slots__ = ('span', 'states', 'keyword')
    __match_args__ = ('span', 'states', 'keyword')
    _cmp = _key('span', 'states', 'keyword')
    span: Span
    states: tuple[StateAssign, ...]
    keyword: str                            # 'sampler_state', 'stateblock_state', or '' for object bodies

    def __init__(
            self,
            span: Span,
            states: tuple[StateAssign, ...],
            keyword: str = "sampler_state",
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'states', states)
        _set(self, 'keyword', keyword)


Expr = Union[IntLit, FloatLit, BoolLit, StringLit, Ident, Unary, Postfix, Binary, Assign,
             Conditional, Comma, Call, MethodCall, Constructor, Cast, Member, Index, InitList,
             CompileExpr, AsmBlock, StateBlock]


# --------------------------------------------------------------------------------------------
# Annotations, states, attributes


class Annotation(Node):
    """``< string UIName = "Diffuse"; float UIMin = 0; >`` — one entry."""
    __slots__ = ('span', 'type', 'name', 'value')
    __match_args__ = ('span', 'type', 'name', 'value')
    _cmp = _key('span', 'type', 'name', 'value')
    span: Span
    type: TypeRef
    name: str
    value: Expr                             # literal, InitList for arrays, Ident for enum-like values

    def __init__(self, span: Span, type: TypeRef, name: str, value: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'type', type)
        _set(self, 'name', name)
        _set(self, 'value', value)


class StateAssign(Node):
    """``ZEnable = true;``, ``BlendEnable[0] = TRUE;``, ``VertexShader = compile vs_2_0 VS();``
    and the D3D10 call form ``SetVertexShader(CompileShader(vs_4_0, VS()));`` (name 'SetVertexShader',
    value the single argument; extra arguments of SetBlendState(b, factor, mask) in ``extra``).
    """
    __slots__ = ('span', 'name', 'index', 'value', 'extra', 'call_form')
    __match_args__ = ('span', 'name', 'index', 'value', 'extra', 'call_form')
    _cmp = _key('span', 'name', 'index', 'value', 'extra', 'call_form')
    span: Span
    name: str
    index: int | None
    value: Expr
    extra: tuple[Expr, ...]
    call_form: bool

    def __init__(
            self,
            span: Span,
            name: str,
            index: int | None,
            value: Expr,
            extra: tuple[Expr, ...] = (),
            call_form: bool = False,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'index', index)
        _set(self, 'value', value)
        _set(self, 'extra', extra)
        _set(self, 'call_form', call_form)


class Attribute(Node):
    """``[unroll(4)]``, ``[loop]``, ``[branch]``, ``[numthreads(8,8,1)]``."""
    __slots__ = ('span', 'name', 'args')
    __match_args__ = ('span', 'name', 'args')
    _cmp = _key('span', 'name', 'args')
    span: Span
    name: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, name: str, args: tuple[Expr, ...] = ()) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'args', args)


# --------------------------------------------------------------------------------------------
# Statements


class Block(Node):
    __slots__ = ('span', 'stmts')
    __match_args__ = ('span', 'stmts')
    _cmp = _key('span', 'stmts')
    span: Span
    stmts: tuple[Stmt, ...]

    def __init__(self, span: Span, stmts: tuple[Stmt, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'stmts', stmts)


class DeclStmt(Node):
    __slots__ = ('span', 'vars')
    __match_args__ = ('span', 'vars')
    _cmp = _key('span', 'vars')
    span: Span
    vars: tuple[Variable, ...]

    def __init__(self, span: Span, vars: tuple[Variable, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'vars', vars)


class ExprStmt(Node):
    __slots__ = ('span', 'expr')
    __match_args__ = ('span', 'expr')
    _cmp = _key('span', 'expr')
    span: Span
    expr: Expr

    def __init__(self, span: Span, expr: Expr) -> None:
        _set(self, 'span', span)
        _set(self, 'expr', expr)


class If(Node):
    __slots__ = ('span', 'cond', 'then', 'else_', 'attributes')
    __match_args__ = ('span', 'cond', 'then', 'else_', 'attributes')
    _cmp = _key('span', 'cond', 'then', 'else_', 'attributes')
    span: Span
    cond: Expr
    then: Stmt
    else_: Stmt | None
    attributes: tuple[Attribute, ...]

    def __init__(
            self,
            span: Span,
            cond: Expr,
            then: Stmt,
            else_: Stmt | None,
            attributes: tuple[Attribute, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'cond', cond)
        _set(self, 'then', then)
        _set(self, 'else_', else_)
        _set(self, 'attributes', attributes)


class For(Node):
    __slots__ = ('span', 'init', 'cond', 'step', 'body', 'attributes')
    __match_args__ = ('span', 'init', 'cond', 'step', 'body', 'attributes')
    _cmp = _key('span', 'init', 'cond', 'step', 'body', 'attributes')
    span: Span
    init: Stmt | None                       # DeclStmt or ExprStmt
    cond: Expr | None
    step: Expr | None
    body: Stmt
    attributes: tuple[Attribute, ...]

    def __init__(
            self,
            span: Span,
            init: Stmt | None,
            cond: Expr | None,
            step: Expr | None,
            body: Stmt,
            attributes: tuple[Attribute, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'init', init)
        _set(self, 'cond', cond)
        _set(self, 'step', step)
        _set(self, 'body', body)
        _set(self, 'attributes', attributes)


class While(Node):
    __slots__ = ('span', 'cond', 'body', 'attributes')
    __match_args__ = ('span', 'cond', 'body', 'attributes')
    _cmp = _key('span', 'cond', 'body', 'attributes')
    span: Span
    cond: Expr
    body: Stmt
    attributes: tuple[Attribute, ...]

    def __init__(
            self,
            span: Span,
            cond: Expr,
            body: Stmt,
            attributes: tuple[Attribute, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'cond', cond)
        _set(self, 'body', body)
        _set(self, 'attributes', attributes)


class DoWhile(Node):
    __slots__ = ('span', 'body', 'cond', 'attributes')
    __match_args__ = ('span', 'body', 'cond', 'attributes')
    _cmp = _key('span', 'body', 'cond', 'attributes')
    span: Span
    body: Stmt
    cond: Expr
    attributes: tuple[Attribute, ...]

    def __init__(
            self,
            span: Span,
            body: Stmt,
            cond: Expr,
            attributes: tuple[Attribute, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'body', body)
        _set(self, 'cond', cond)
        _set(self, 'attributes', attributes)


class Case(Node):
    __slots__ = ('span', 'values', 'body')
    __match_args__ = ('span', 'values', 'body')
    _cmp = _key('span', 'values', 'body')
    span: Span
    values: tuple[Expr | None, ...]         # None is 'default'
    body: tuple[Stmt, ...]

    def __init__(self, span: Span, values: tuple[Expr | None, ...], body: tuple[Stmt, ...]) -> None:
        _set(self, 'span', span)
        _set(self, 'values', values)
        _set(self, 'body', body)


class Switch(Node):
    __slots__ = ('span', 'expr', 'cases', 'attributes')
    __match_args__ = ('span', 'expr', 'cases', 'attributes')
    _cmp = _key('span', 'expr', 'cases', 'attributes')
    span: Span
    expr: Expr
    cases: tuple[Case, ...]
    attributes: tuple[Attribute, ...]

    def __init__(
            self,
            span: Span,
            expr: Expr,
            cases: tuple[Case, ...],
            attributes: tuple[Attribute, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'expr', expr)
        _set(self, 'cases', cases)
        _set(self, 'attributes', attributes)


class Return(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: Expr | None

    def __init__(self, span: Span, value: Expr | None) -> None:
        _set(self, 'span', span)
        _set(self, 'value', value)


class Break(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _set(self, 'span', span)


class Continue(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _set(self, 'span', span)


class Discard(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _set(self, 'span', span)


class Empty(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _set(self, 'span', span)


Stmt = Union[Block, DeclStmt, ExprStmt, If, For, While, DoWhile, Switch, Return, Break, Continue,
             Discard, Empty]


# --------------------------------------------------------------------------------------------
# Declarations


class Variable(Node):
    """A global, local, cbuffer member or state object.

    ``storage`` holds the storage classes written (``uniform static const extern shared
    volatile groupshared``); ``init`` is an Expr, an InitList, a StateBlock (``= sampler_state
    {...}`` or a state object body) or a CompileExpr (``VertexShader vs = compile ...``).
    """
    __slots__ = ('span', 'name', 'type', 'array_dims', 'storage', 'semantic', 'register',
                 'packoffset', 'annotations', 'init', 'interpolation', 'name_span')
    __match_args__ = ('span', 'name', 'type', 'array_dims', 'storage', 'semantic', 'register',
                      'packoffset', 'annotations', 'init', 'interpolation', 'name_span')
    _cmp = _key('span', 'name', 'type', 'array_dims', 'storage', 'semantic', 'register',
                'packoffset', 'annotations', 'init', 'interpolation')
    _uncompared = ('name_span',)
    span: Span
    name: str
    type: TypeRef
    array_dims: tuple[Expr | None, ...]     # float a[4][2]; None for 'a[]'
    storage: tuple[str, ...]
    semantic: str | None
    register: str | None                    # 'c0', 's1', 't0' (from ': register(c0)')
    packoffset: str | None                  # 'c1.y'
    annotations: tuple[Annotation, ...]
    init: Expr | None
    interpolation: tuple[str, ...]          # for struct fields / varyings
    name_span: Span | None                  # the declared name only

    def __init__(
            self,
            span: Span,
            name: str,
            type: TypeRef,
            array_dims: tuple[Expr | None, ...] = (),
            storage: tuple[str, ...] = (),
            semantic: str | None = None,
            register: str | None = None,
            packoffset: str | None = None,
            annotations: tuple[Annotation, ...] = (),
            init: Expr | None = None,
            interpolation: tuple[str, ...] = (),
            name_span: Span | None = None,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'type', type)
        _set(self, 'array_dims', array_dims)
        _set(self, 'storage', storage)
        _set(self, 'semantic', semantic)
        _set(self, 'register', register)
        _set(self, 'packoffset', packoffset)
        _set(self, 'annotations', annotations)
        _set(self, 'init', init)
        _set(self, 'interpolation', interpolation)
        _set(self, 'name_span', name_span)


class Field(Node):
    __slots__ = ('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation')
    __match_args__ = ('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation')
    _cmp = _key('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation')
    span: Span
    name: str
    type: TypeRef
    array_dims: tuple[Expr | None, ...]
    semantic: str | None
    interpolation: tuple[str, ...]          # 'linear', 'centroid', 'nointerpolation', ...

    def __init__(
            self,
            span: Span,
            name: str,
            type: TypeRef,
            array_dims: tuple[Expr | None, ...] = (),
            semantic: str | None = None,
            interpolation: tuple[str, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'type', type)
        _set(self, 'array_dims', array_dims)
        _set(self, 'semantic', semantic)
        _set(self, 'interpolation', interpolation)


class Struct(Node):
    __slots__ = ('span', 'name', 'fields', 'base')
    __match_args__ = ('span', 'name', 'fields', 'base')
    _cmp = _key('span', 'name', 'fields', 'base')
    span: Span
    name: str
    fields: tuple[Field, ...]
    base: str | None                        # `struct B : A { ... }`: A's fields come first

    def __init__(
            self,
            span: Span,
            name: str,
            fields: tuple[Field, ...],
            base: str | None = None,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'fields', fields)
        _set(self, 'base', base)


class Typedef(Node):
    __slots__ = ('span', 'name', 'type', 'array_dims')
    __match_args__ = ('span', 'name', 'type', 'array_dims')
    _cmp = _key('span', 'name', 'type', 'array_dims')
    span: Span
    name: str
    type: TypeRef                           # may be an inline struct's name
    array_dims: tuple[Expr | None, ...]

    def __init__(
            self,
            span: Span,
            name: str,
            type: TypeRef,
            array_dims: tuple[Expr | None, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'type', type)
        _set(self, 'array_dims', array_dims)


class Param(Node):
    __slots__ = ('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default',
                 'name_span')
    __match_args__ = ('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default',
                      'name_span')
    _cmp = _key('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default')
    _uncompared = ('name_span',)
    span: Span
    name: str
    type: TypeRef
    qualifiers: tuple[str, ...]             # 'in', 'out', 'inout', 'uniform', 'const', interp
    array_dims: tuple[Expr | None, ...]
    semantic: str | None
    default: Expr | None
    name_span: Span | None                  # the declared name only

    def __init__(
            self,
            span: Span,
            name: str,
            type: TypeRef,
            qualifiers: tuple[str, ...] = (),
            array_dims: tuple[Expr | None, ...] = (),
            semantic: str | None = None,
            default: Expr | None = None,
            name_span: Span | None = None,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'type', type)
        _set(self, 'qualifiers', qualifiers)
        _set(self, 'array_dims', array_dims)
        _set(self, 'semantic', semantic)
        _set(self, 'default', default)
        _set(self, 'name_span', name_span)


class Function(Node):
    __slots__ = ('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                 'storage', 'name_span')
    __match_args__ = ('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                      'storage', 'name_span')
    _cmp = _key('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                'storage', 'name_span')
    span: Span
    name: str
    return_type: TypeRef
    params: tuple[Param, ...]
    body: Block | None                      # None for a prototype
    semantic: str | None                    # float4 PS() : COLOR
    attributes: tuple[Attribute, ...]
    storage: tuple[str, ...]                # 'inline', 'static', 'precise'
    name_span: Span | None

    def __init__(
            self,
            span: Span,
            name: str,
            return_type: TypeRef,
            params: tuple[Param, ...],
            body: Block | None,
            semantic: str | None = None,
            attributes: tuple[Attribute, ...] = (),
            storage: tuple[str, ...] = (),
            name_span: Span | None = None,
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'return_type', return_type)
        _set(self, 'params', params)
        _set(self, 'body', body)
        _set(self, 'semantic', semantic)
        _set(self, 'attributes', attributes)
        _set(self, 'storage', storage)
        _set(self, 'name_span', name_span)


class Pass(Node):
    __slots__ = ('span', 'name', 'annotations', 'states')
    __match_args__ = ('span', 'name', 'annotations', 'states')
    _cmp = _key('span', 'name', 'annotations', 'states')
    span: Span
    name: str | None
    annotations: tuple[Annotation, ...]
    states: tuple[StateAssign, ...]

    def __init__(
            self,
            span: Span,
            name: str | None,
            annotations: tuple[Annotation, ...],
            states: tuple[StateAssign, ...],
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'annotations', annotations)
        _set(self, 'states', states)


class Technique(Node):
    __slots__ = ('span', 'name', 'kind', 'annotations', 'passes')
    __match_args__ = ('span', 'name', 'kind', 'annotations', 'passes')
    _cmp = _key('span', 'name', 'kind', 'annotations', 'passes')
    span: Span
    name: str | None
    kind: str                               # 'technique', 'technique10', 'technique11'
    annotations: tuple[Annotation, ...]
    passes: tuple[Pass, ...]

    def __init__(
            self,
            span: Span,
            name: str | None,
            kind: str,
            annotations: tuple[Annotation, ...],
            passes: tuple[Pass, ...],
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'kind', kind)
        _set(self, 'annotations', annotations)
        _set(self, 'passes', passes)


class FxGroup(Node):
    __slots__ = ('span', 'name', 'annotations', 'techniques')
    __match_args__ = ('span', 'name', 'annotations', 'techniques')
    _cmp = _key('span', 'name', 'annotations', 'techniques')
    span: Span
    name: str
    annotations: tuple[Annotation, ...]
    techniques: tuple[Technique, ...]

    def __init__(
            self,
            span: Span,
            name: str,
            annotations: tuple[Annotation, ...],
            techniques: tuple[Technique, ...],
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'name', name)
        _set(self, 'annotations', annotations)
        _set(self, 'techniques', techniques)


class Buffer(Node):
    """``cbuffer Name : register(b0) { float4 a; }`` (kind 'cbuffer' or 'tbuffer')."""
    __slots__ = ('span', 'kind', 'name', 'register', 'members', 'annotations')
    __match_args__ = ('span', 'kind', 'name', 'register', 'members', 'annotations')
    _cmp = _key('span', 'kind', 'name', 'register', 'members', 'annotations')
    span: Span
    kind: str
    name: str
    register: str | None
    members: tuple[Variable, ...]
    annotations: tuple[Annotation, ...]

    def __init__(
            self,
            span: Span,
            kind: str,
            name: str,
            register: str | None,
            members: tuple[Variable, ...],
            annotations: tuple[Annotation, ...] = (),
    ) -> None:
        _set(self, 'span', span)
        _set(self, 'kind', kind)
        _set(self, 'name', name)
        _set(self, 'register', register)
        _set(self, 'members', members)
        _set(self, 'annotations', annotations)


Decl = Union[Variable, Struct, Typedef, Function, Technique, FxGroup, Buffer]


class Module(Node):
    """A whole parsed effect. ``pragmas`` keeps ``#pragma`` lines the compiler acts on
    (e.g. ('pack_matrix', 'row_major', span)) in source order.
    """
    __slots__ = ('items', 'source_map', 'pragmas', 'path')
    __match_args__ = ('items', 'source_map', 'pragmas', 'path')
    _cmp = _key('items', 'pragmas', 'path')
    _uncompared = ('source_map',)
    _hidden = ('source_map',)
    items: tuple[Decl, ...]
    source_map: SourceMap
    pragmas: tuple[tuple[str, str, Span], ...]
    path: str

    def __init__(
            self,
            items: tuple[Decl, ...],
            source_map: SourceMap,
            pragmas: tuple[tuple[str, str, Span], ...] = (),
            path: str = "<input>",
    ) -> None:
        _set(self, 'items', items)
        _set(self, 'source_map', source_map)
        _set(self, 'pragmas', pragmas)
        _set(self, 'path', path)


__all__ = ['Node', 'TypeRef', 'IntLit', 'FloatLit', 'BoolLit', 'StringLit', 'Ident', 'Unary',
           'Postfix', 'Binary', 'Assign', 'Conditional', 'Comma', 'Call', 'MethodCall',
           'Constructor', 'Cast', 'Member', 'Index', 'InitList', 'CompileExpr', 'AsmBlock',
           'StateBlock', 'Expr', 'Annotation', 'StateAssign', 'Attribute', 'Block', 'DeclStmt',
           'ExprStmt', 'If', 'For', 'While', 'DoWhile', 'Case', 'Switch', 'Return', 'Break',
           'Continue', 'Discard', 'Empty', 'Stmt', 'Variable', 'Field', 'Struct', 'Typedef',
           'Param', 'Function', 'Pass', 'Technique', 'FxGroup', 'Buffer', 'Decl', 'Module']
