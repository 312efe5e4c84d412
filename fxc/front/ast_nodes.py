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

# Each generated ``__init__`` stores its fields through their slots' setters
# (``slot_setters``: Span's and Origin's way; assignment itself is refused by
# ``Node.__setattr__``), bound after each class once its field records are made.
from fxc.source import slot_setters

if TYPE_CHECKING:
    from fxc.source import SourceMap, Span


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
        _TypeRef_span(self, span)
        _TypeRef_name(self, name)
        _TypeRef_args(self, args)
        _TypeRef_modifiers(self, modifiers)


_TypeRef_span, _TypeRef_name, _TypeRef_args, _TypeRef_modifiers = slot_setters(TypeRef)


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
        _IntLit_span(self, span)
        _IntLit_value(self, value)
        _IntLit_suffix(self, suffix)


_IntLit_span, _IntLit_value, _IntLit_suffix = slot_setters(IntLit)


class FloatLit(Node):
    __slots__ = ('span', 'value', 'text', 'suffix')
    __match_args__ = ('span', 'value', 'text', 'suffix')
    _cmp = _key('span', 'value', 'text', 'suffix')
    span: Span
    value: float
    text: str                               # as written, e.g. '1.0f' (for messages and exact folding)
    suffix: str                             # '', 'f', 'h', 'l'

    def __init__(self, span: Span, value: float, text: str, suffix: str = "") -> None:
        _FloatLit_span(self, span)
        _FloatLit_value(self, value)
        _FloatLit_text(self, text)
        _FloatLit_suffix(self, suffix)


_FloatLit_span, _FloatLit_value, _FloatLit_text, _FloatLit_suffix = slot_setters(FloatLit)


class BoolLit(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: bool

    def __init__(self, span: Span, value: bool) -> None:
        _BoolLit_span(self, span)
        _BoolLit_value(self, value)


_BoolLit_span, _BoolLit_value = slot_setters(BoolLit)


class StringLit(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: str                              # without quotes, escapes resolved, adjacent literals joined

    def __init__(self, span: Span, value: str) -> None:
        _StringLit_span(self, span)
        _StringLit_value(self, value)


_StringLit_span, _StringLit_value = slot_setters(StringLit)


class Ident(Node):
    __slots__ = ('span', 'name', 'angle')
    __match_args__ = ('span', 'name', 'angle')
    _cmp = _key('span', 'name', 'angle')
    span: Span
    name: str
    angle: bool                             # written as <name> in a state assignment

    def __init__(self, span: Span, name: str, angle: bool = False) -> None:
        _Ident_span(self, span)
        _Ident_name(self, name)
        _Ident_angle(self, angle)


_Ident_span, _Ident_name, _Ident_angle = slot_setters(Ident)


class Unary(Node):
    __slots__ = ('span', 'op', 'operand')
    __match_args__ = ('span', 'op', 'operand')
    _cmp = _key('span', 'op', 'operand')
    span: Span
    op: str                                 # '-', '+', '!', '~', '++' (prefix), '--' (prefix)
    operand: Expr

    def __init__(self, span: Span, op: str, operand: Expr) -> None:
        _Unary_span(self, span)
        _Unary_op(self, op)
        _Unary_operand(self, operand)


_Unary_span, _Unary_op, _Unary_operand = slot_setters(Unary)


class Postfix(Node):
    __slots__ = ('span', 'op', 'operand')
    __match_args__ = ('span', 'op', 'operand')
    _cmp = _key('span', 'op', 'operand')
    span: Span
    op: str                                 # '++', '--'
    operand: Expr

    def __init__(self, span: Span, op: str, operand: Expr) -> None:
        _Postfix_span(self, span)
        _Postfix_op(self, op)
        _Postfix_operand(self, operand)


_Postfix_span, _Postfix_op, _Postfix_operand = slot_setters(Postfix)


class Binary(Node):
    __slots__ = ('span', 'op', 'left', 'right')
    __match_args__ = ('span', 'op', 'left', 'right')
    _cmp = _key('span', 'op', 'left', 'right')
    span: Span
    op: str                                 # '+ - * / % << >> < > <= >= == != & | ^ && ||'
    left: Expr
    right: Expr

    def __init__(self, span: Span, op: str, left: Expr, right: Expr) -> None:
        _Binary_span(self, span)
        _Binary_op(self, op)
        _Binary_left(self, left)
        _Binary_right(self, right)


_Binary_span, _Binary_op, _Binary_left, _Binary_right = slot_setters(Binary)


class Assign(Node):
    __slots__ = ('span', 'op', 'target', 'value')
    __match_args__ = ('span', 'op', 'target', 'value')
    _cmp = _key('span', 'op', 'target', 'value')
    span: Span
    op: str                                 # '=', '+=', '-=', '*=', '/=', '%=', '<<=', '>>=', '&=', '|=', '^='
    target: Expr
    value: Expr

    def __init__(self, span: Span, op: str, target: Expr, value: Expr) -> None:
        _Assign_span(self, span)
        _Assign_op(self, op)
        _Assign_target(self, target)
        _Assign_value(self, value)


_Assign_span, _Assign_op, _Assign_target, _Assign_value = slot_setters(Assign)


class Conditional(Node):
    __slots__ = ('span', 'cond', 'then', 'else_')
    __match_args__ = ('span', 'cond', 'then', 'else_')
    _cmp = _key('span', 'cond', 'then', 'else_')
    span: Span
    cond: Expr
    then: Expr
    else_: Expr

    def __init__(self, span: Span, cond: Expr, then: Expr, else_: Expr) -> None:
        _Conditional_span(self, span)
        _Conditional_cond(self, cond)
        _Conditional_then(self, then)
        _Conditional_else_(self, else_)


(_Conditional_span, _Conditional_cond, _Conditional_then,
 _Conditional_else_) = slot_setters(Conditional)


class Comma(Node):
    __slots__ = ('span', 'exprs')
    __match_args__ = ('span', 'exprs')
    _cmp = _key('span', 'exprs')
    span: Span
    exprs: tuple[Expr, ...]

    def __init__(self, span: Span, exprs: tuple[Expr, ...]) -> None:
        _Comma_span(self, span)
        _Comma_exprs(self, exprs)


_Comma_span, _Comma_exprs = slot_setters(Comma)


class Call(Node):
    """A call of a user function or an intrinsic by name: ``mul(a, b)``, ``VS(x)``."""
    __slots__ = ('span', 'name', 'args')
    __match_args__ = ('span', 'name', 'args')
    _cmp = _key('span', 'name', 'args')
    span: Span
    name: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, name: str, args: tuple[Expr, ...]) -> None:
        _Call_span(self, span)
        _Call_name(self, name)
        _Call_args(self, args)


_Call_span, _Call_name, _Call_args = slot_setters(Call)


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
        _MethodCall_span(self, span)
        _MethodCall_object(self, object)
        _MethodCall_method(self, method)
        _MethodCall_args(self, args)


(_MethodCall_span, _MethodCall_object, _MethodCall_method,
 _MethodCall_args) = slot_setters(MethodCall)


class Constructor(Node):
    """``float4(a, b)``, ``float3x3(r0, r1, r2)`` (a built-in type used as a function)."""
    __slots__ = ('span', 'type', 'args')
    __match_args__ = ('span', 'type', 'args')
    _cmp = _key('span', 'type', 'args')
    span: Span
    type: TypeRef
    args: tuple[Expr, ...]

    def __init__(self, span: Span, type: TypeRef, args: tuple[Expr, ...]) -> None:
        _Constructor_span(self, span)
        _Constructor_type(self, type)
        _Constructor_args(self, args)


_Constructor_span, _Constructor_type, _Constructor_args = slot_setters(Constructor)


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
        _Cast_span(self, span)
        _Cast_type(self, type)
        _Cast_array_dims(self, array_dims)
        _Cast_operand(self, operand)


_Cast_span, _Cast_type, _Cast_array_dims, _Cast_operand = slot_setters(Cast)


class Member(Node):
    """``a.b``: struct field, vector swizzle (``v.xyz``, ``1.0.xxx``) or matrix swizzle (``m._m00_11``)."""
    __slots__ = ('span', 'object', 'name')
    __match_args__ = ('span', 'object', 'name')
    _cmp = _key('span', 'object', 'name')
    span: Span
    object: Expr
    name: str

    def __init__(self, span: Span, object: Expr, name: str) -> None:
        _Member_span(self, span)
        _Member_object(self, object)
        _Member_name(self, name)


_Member_span, _Member_object, _Member_name = slot_setters(Member)


class Index(Node):
    __slots__ = ('span', 'object', 'index')
    __match_args__ = ('span', 'object', 'index')
    _cmp = _key('span', 'object', 'index')
    span: Span
    object: Expr
    index: Expr

    def __init__(self, span: Span, object: Expr, index: Expr) -> None:
        _Index_span(self, span)
        _Index_object(self, object)
        _Index_index(self, index)


_Index_span, _Index_object, _Index_index = slot_setters(Index)


class InitList(Node):
    """``{ a, b, {c, d} }`` initialiser (globals, locals, annotations)."""
    __slots__ = ('span', 'items')
    __match_args__ = ('span', 'items')
    _cmp = _key('span', 'items')
    span: Span
    items: tuple[Expr, ...]

    def __init__(self, span: Span, items: tuple[Expr, ...]) -> None:
        _InitList_span(self, span)
        _InitList_items(self, items)


_InitList_span, _InitList_items = slot_setters(InitList)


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
        _CompileExpr_span(self, span)
        _CompileExpr_profile(self, profile)
        _CompileExpr_entry(self, entry)
        _CompileExpr_args(self, args)


(_CompileExpr_span, _CompileExpr_profile, _CompileExpr_entry,
 _CompileExpr_args) = slot_setters(CompileExpr)


class AsmBlock(Node):
    """``asm { ... }`` shader (recognised, reported unsupported)."""
    __slots__ = ('span', 'text')
    __match_args__ = ('span', 'text')
    _cmp = _key('span', 'text')
    span: Span
    text: str

    def __init__(self, span: Span, text: str) -> None:
        _AsmBlock_span(self, span)
        _AsmBlock_text(self, text)


_AsmBlock_span, _AsmBlock_text = slot_setters(AsmBlock)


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
        _StateBlock_span(self, span)
        _StateBlock_states(self, states)
        _StateBlock_keyword(self, keyword)


_StateBlock_span, _StateBlock_states, _StateBlock_keyword = slot_setters(StateBlock)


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
        _Annotation_span(self, span)
        _Annotation_type(self, type)
        _Annotation_name(self, name)
        _Annotation_value(self, value)


_Annotation_span, _Annotation_type, _Annotation_name, _Annotation_value = slot_setters(Annotation)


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
        _StateAssign_span(self, span)
        _StateAssign_name(self, name)
        _StateAssign_index(self, index)
        _StateAssign_value(self, value)
        _StateAssign_extra(self, extra)
        _StateAssign_call_form(self, call_form)


(_StateAssign_span, _StateAssign_name, _StateAssign_index, _StateAssign_value, _StateAssign_extra,
 _StateAssign_call_form) = slot_setters(StateAssign)


class Attribute(Node):
    """``[unroll(4)]``, ``[loop]``, ``[branch]``, ``[numthreads(8,8,1)]``."""
    __slots__ = ('span', 'name', 'args')
    __match_args__ = ('span', 'name', 'args')
    _cmp = _key('span', 'name', 'args')
    span: Span
    name: str
    args: tuple[Expr, ...]

    def __init__(self, span: Span, name: str, args: tuple[Expr, ...] = ()) -> None:
        _Attribute_span(self, span)
        _Attribute_name(self, name)
        _Attribute_args(self, args)


_Attribute_span, _Attribute_name, _Attribute_args = slot_setters(Attribute)


# --------------------------------------------------------------------------------------------
# Statements


class Block(Node):
    __slots__ = ('span', 'stmts')
    __match_args__ = ('span', 'stmts')
    _cmp = _key('span', 'stmts')
    span: Span
    stmts: tuple[Stmt, ...]

    def __init__(self, span: Span, stmts: tuple[Stmt, ...]) -> None:
        _Block_span(self, span)
        _Block_stmts(self, stmts)


_Block_span, _Block_stmts = slot_setters(Block)


class DeclStmt(Node):
    __slots__ = ('span', 'vars')
    __match_args__ = ('span', 'vars')
    _cmp = _key('span', 'vars')
    span: Span
    vars: tuple[Variable, ...]

    def __init__(self, span: Span, vars: tuple[Variable, ...]) -> None:
        _DeclStmt_span(self, span)
        _DeclStmt_vars(self, vars)


_DeclStmt_span, _DeclStmt_vars = slot_setters(DeclStmt)


class ExprStmt(Node):
    __slots__ = ('span', 'expr')
    __match_args__ = ('span', 'expr')
    _cmp = _key('span', 'expr')
    span: Span
    expr: Expr

    def __init__(self, span: Span, expr: Expr) -> None:
        _ExprStmt_span(self, span)
        _ExprStmt_expr(self, expr)


_ExprStmt_span, _ExprStmt_expr = slot_setters(ExprStmt)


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
        _If_span(self, span)
        _If_cond(self, cond)
        _If_then(self, then)
        _If_else_(self, else_)
        _If_attributes(self, attributes)


_If_span, _If_cond, _If_then, _If_else_, _If_attributes = slot_setters(If)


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
        _For_span(self, span)
        _For_init(self, init)
        _For_cond(self, cond)
        _For_step(self, step)
        _For_body(self, body)
        _For_attributes(self, attributes)


_For_span, _For_init, _For_cond, _For_step, _For_body, _For_attributes = slot_setters(For)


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
        _While_span(self, span)
        _While_cond(self, cond)
        _While_body(self, body)
        _While_attributes(self, attributes)


_While_span, _While_cond, _While_body, _While_attributes = slot_setters(While)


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
        _DoWhile_span(self, span)
        _DoWhile_body(self, body)
        _DoWhile_cond(self, cond)
        _DoWhile_attributes(self, attributes)


_DoWhile_span, _DoWhile_body, _DoWhile_cond, _DoWhile_attributes = slot_setters(DoWhile)


class Case(Node):
    __slots__ = ('span', 'values', 'body')
    __match_args__ = ('span', 'values', 'body')
    _cmp = _key('span', 'values', 'body')
    span: Span
    values: tuple[Expr | None, ...]         # None is 'default'
    body: tuple[Stmt, ...]

    def __init__(self, span: Span, values: tuple[Expr | None, ...], body: tuple[Stmt, ...]) -> None:
        _Case_span(self, span)
        _Case_values(self, values)
        _Case_body(self, body)


_Case_span, _Case_values, _Case_body = slot_setters(Case)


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
        _Switch_span(self, span)
        _Switch_expr(self, expr)
        _Switch_cases(self, cases)
        _Switch_attributes(self, attributes)


_Switch_span, _Switch_expr, _Switch_cases, _Switch_attributes = slot_setters(Switch)


class Return(Node):
    __slots__ = ('span', 'value')
    __match_args__ = ('span', 'value')
    _cmp = _key('span', 'value')
    span: Span
    value: Expr | None

    def __init__(self, span: Span, value: Expr | None) -> None:
        _Return_span(self, span)
        _Return_value(self, value)


_Return_span, _Return_value = slot_setters(Return)


class Break(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _Break_span(self, span)


_Break_span, = slot_setters(Break)


class Continue(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _Continue_span(self, span)


_Continue_span, = slot_setters(Continue)


class Discard(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _Discard_span(self, span)


_Discard_span, = slot_setters(Discard)


class Empty(Node):
    __slots__ = ('span',)
    __match_args__ = ('span',)
    _cmp = _key('span')
    span: Span

    def __init__(self, span: Span) -> None:
        _Empty_span(self, span)


_Empty_span, = slot_setters(Empty)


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
        _Variable_span(self, span)
        _Variable_name(self, name)
        _Variable_type(self, type)
        _Variable_array_dims(self, array_dims)
        _Variable_storage(self, storage)
        _Variable_semantic(self, semantic)
        _Variable_register(self, register)
        _Variable_packoffset(self, packoffset)
        _Variable_annotations(self, annotations)
        _Variable_init(self, init)
        _Variable_interpolation(self, interpolation)
        _Variable_name_span(self, name_span)


(_Variable_span, _Variable_name, _Variable_type, _Variable_array_dims, _Variable_storage,
 _Variable_semantic, _Variable_register, _Variable_packoffset, _Variable_annotations,
 _Variable_init, _Variable_interpolation, _Variable_name_span) = slot_setters(Variable)


class Field(Node):
    __slots__ = ('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation', 'semantic_span')
    __match_args__ = ('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation',
                      'semantic_span')
    _cmp = _key('span', 'name', 'type', 'array_dims', 'semantic', 'interpolation')
    _uncompared = ('semantic_span',)
    span: Span
    name: str
    type: TypeRef
    array_dims: tuple[Expr | None, ...]
    semantic: str | None
    interpolation: tuple[str, ...]          # 'linear', 'centroid', 'nointerpolation', ...
    semantic_span: Span | None              # the semantic's name only

    def __init__(
            self,
            span: Span,
            name: str,
            type: TypeRef,
            array_dims: tuple[Expr | None, ...] = (),
            semantic: str | None = None,
            interpolation: tuple[str, ...] = (),
            semantic_span: Span | None = None,
    ) -> None:
        _Field_span(self, span)
        _Field_name(self, name)
        _Field_type(self, type)
        _Field_array_dims(self, array_dims)
        _Field_semantic(self, semantic)
        _Field_interpolation(self, interpolation)
        _Field_semantic_span(self, semantic_span)


(_Field_span, _Field_name, _Field_type, _Field_array_dims, _Field_semantic, _Field_interpolation,
 _Field_semantic_span) = slot_setters(Field)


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
        _Struct_span(self, span)
        _Struct_name(self, name)
        _Struct_fields(self, fields)
        _Struct_base(self, base)


_Struct_span, _Struct_name, _Struct_fields, _Struct_base = slot_setters(Struct)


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
        _Typedef_span(self, span)
        _Typedef_name(self, name)
        _Typedef_type(self, type)
        _Typedef_array_dims(self, array_dims)


_Typedef_span, _Typedef_name, _Typedef_type, _Typedef_array_dims = slot_setters(Typedef)


class Param(Node):
    __slots__ = ('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default',
                 'name_span', 'semantic_span')
    __match_args__ = ('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default',
                      'name_span', 'semantic_span')
    _cmp = _key('span', 'name', 'type', 'qualifiers', 'array_dims', 'semantic', 'default')
    _uncompared = ('name_span', 'semantic_span')
    span: Span
    name: str
    type: TypeRef
    qualifiers: tuple[str, ...]             # 'in', 'out', 'inout', 'uniform', 'const', interp
    array_dims: tuple[Expr | None, ...]
    semantic: str | None
    default: Expr | None
    name_span: Span | None                  # the declared name only
    semantic_span: Span | None              # the semantic's name only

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
            semantic_span: Span | None = None,
    ) -> None:
        _Param_span(self, span)
        _Param_name(self, name)
        _Param_type(self, type)
        _Param_qualifiers(self, qualifiers)
        _Param_array_dims(self, array_dims)
        _Param_semantic(self, semantic)
        _Param_default(self, default)
        _Param_name_span(self, name_span)
        _Param_semantic_span(self, semantic_span)


(_Param_span, _Param_name, _Param_type, _Param_qualifiers, _Param_array_dims, _Param_semantic,
 _Param_default, _Param_name_span, _Param_semantic_span) = slot_setters(Param)


class Function(Node):
    __slots__ = ('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                 'storage', 'name_span', 'semantic_span')
    __match_args__ = ('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                      'storage', 'name_span', 'semantic_span')
    _cmp = _key('span', 'name', 'return_type', 'params', 'body', 'semantic', 'attributes',
                'storage', 'name_span')
    _uncompared = ('semantic_span',)
    span: Span
    name: str
    return_type: TypeRef
    params: tuple[Param, ...]
    body: Block | None                      # None for a prototype
    semantic: str | None                    # float4 PS() : COLOR
    attributes: tuple[Attribute, ...]
    storage: tuple[str, ...]                # 'inline', 'static', 'precise'
    name_span: Span | None
    semantic_span: Span | None              # the return semantic's name only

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
            semantic_span: Span | None = None,
    ) -> None:
        _Function_span(self, span)
        _Function_name(self, name)
        _Function_return_type(self, return_type)
        _Function_params(self, params)
        _Function_body(self, body)
        _Function_semantic(self, semantic)
        _Function_attributes(self, attributes)
        _Function_storage(self, storage)
        _Function_name_span(self, name_span)
        _Function_semantic_span(self, semantic_span)


(_Function_span, _Function_name, _Function_return_type, _Function_params, _Function_body,
 _Function_semantic, _Function_attributes, _Function_storage, _Function_name_span,
 _Function_semantic_span) = slot_setters(Function)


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
        _Pass_span(self, span)
        _Pass_name(self, name)
        _Pass_annotations(self, annotations)
        _Pass_states(self, states)


_Pass_span, _Pass_name, _Pass_annotations, _Pass_states = slot_setters(Pass)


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
        _Technique_span(self, span)
        _Technique_name(self, name)
        _Technique_kind(self, kind)
        _Technique_annotations(self, annotations)
        _Technique_passes(self, passes)


(_Technique_span, _Technique_name, _Technique_kind, _Technique_annotations,
 _Technique_passes) = slot_setters(Technique)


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
        _FxGroup_span(self, span)
        _FxGroup_name(self, name)
        _FxGroup_annotations(self, annotations)
        _FxGroup_techniques(self, techniques)


_FxGroup_span, _FxGroup_name, _FxGroup_annotations, _FxGroup_techniques = slot_setters(FxGroup)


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
        _Buffer_span(self, span)
        _Buffer_kind(self, kind)
        _Buffer_name(self, name)
        _Buffer_register(self, register)
        _Buffer_members(self, members)
        _Buffer_annotations(self, annotations)


(_Buffer_span, _Buffer_kind, _Buffer_name, _Buffer_register, _Buffer_members,
 _Buffer_annotations) = slot_setters(Buffer)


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
        _Module_items(self, items)
        _Module_source_map(self, source_map)
        _Module_pragmas(self, pragmas)
        _Module_path(self, path)


_Module_items, _Module_source_map, _Module_pragmas, _Module_path = slot_setters(Module)


__all__ = ['Node', 'TypeRef', 'IntLit', 'FloatLit', 'BoolLit', 'StringLit', 'Ident', 'Unary',
           'Postfix', 'Binary', 'Assign', 'Conditional', 'Comma', 'Call', 'MethodCall',
           'Constructor', 'Cast', 'Member', 'Index', 'InitList', 'CompileExpr', 'AsmBlock',
           'StateBlock', 'Expr', 'Annotation', 'StateAssign', 'Attribute', 'Block', 'DeclStmt',
           'ExprStmt', 'If', 'For', 'While', 'DoWhile', 'Case', 'Switch', 'Return', 'Break',
           'Continue', 'Discard', 'Empty', 'Stmt', 'Variable', 'Field', 'Struct', 'Typedef',
           'Param', 'Function', 'Pass', 'Technique', 'FxGroup', 'Buffer', 'Decl', 'Module']
