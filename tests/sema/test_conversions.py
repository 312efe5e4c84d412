"""Every implicit conversion is the checker's record (``CheckedModule.implicit`` /
``copy_back``, one ``symbols.Convert`` each: source and destination type, the HLSL rule that
put it there, the converted expression's position), and the two readers apply it without
deriving one: the GLSL writer (run on llvmpipe through tests/execgl.py) and the float64
interpreter.

The expected lists are written from the HLSL rules (the operand type of an operator, the
target of an assignment or initializer, the parameter of an argument, bool of a condition,
int of an index or switch, the argument's own type for an out value), not read back from the
checker. Tolerance GPU vs interpreter: exact for integers, rtol 1e-6 for floats.
"""
from __future__ import annotations

import ast as pyast
import re
from pathlib import Path

import pytest

from execgl import assert_gpu_matches_interpreter
from fxc import api
from fxc.sema.symbols import CONVERT_KINDS

ROOT = Path(__file__).resolve().parents[2]


def _changes(src: str) -> list[tuple[int, int, str, str, str]]:
    """(line, column, kind, from, to) of each recorded conversion that changes the type, in
    source order (copy-backs included)."""
    comp = api.front_end(src, path="t.fx")
    assert not comp.diagnostics.errors, comp.diagnostics.errors
    cm, sm = comp.checked, comp.diagnostics.source_map
    out = []
    for c in list(cm.implicit.values()) + list(cm.copy_back.values()):
        assert c.kind in CONVERT_KINDS
        if c.changes:
            o = sm.origin(c.span.start)
            out.append((o.line, o.col, c.kind, str(c.src), str(c.dst)))
    return sorted(out)


def test_operands_assignments_initializers_and_returns():
    src = (
        "float4 f(float4 v, int i, bool b)\n"              # line 1
        "{\n"
        "    float3 w = v;\n"                               # 3: float4 -> float3 (truncation)
        "    float2 s = 1;\n"                               # 4: int -> float2 (splat)
        "    int k = b + b;\n"                              # 5: bool operands of + are int
        "    w = i;\n"                                      # 6: int -> float3
        "    k += 1.5;\n"                                   # 7: a op= b computes in float
        "    return v * i;\n"                               # 8: int operand -> float4
        "}\n")
    assert _changes(src) == [
        (3, 16, "initializer", "float4", "float3"),
        (4, 16, "initializer", "int", "float2"),
        (5, 13, "operand", "bool", "int"),
        (5, 17, "operand", "bool", "int"),
        (6, 9, "assignment", "int", "float3"),
        # 7: k += 1.5 computes k + 1.5 in float: the value 1.5 does not change type, k is
        # read at float and the result goes back to int
        (7, 5, "assignment", "float", "int"),
        (7, 5, "operand", "int", "float"),
        (8, 16, "operand", "int", "float4"),
    ]


def test_arguments_conditions_indices_switches_and_selects():
    src = (
        "float2 g(float2 a, float d = 1) { return a * d; }\n"      # 1
        "float h(float4 w, float x, uint u)\n"                     # 2
        "{\n"
        "    float arr[3] = {1, 2, 3};\n"                          # 4: per component: none here
        "    if (x) { x = 2; }\n"                                  # 5: float -> bool; 2 -> float
        "    while (u) { u = u - 1; }\n"                           # 6: uint -> bool; 1 int->uint
        "    switch (u) { case 1: break; }\n"                      # 7: uint -> int
        "    return g(w).x + arr[x] + (x ? 1 : 2.5) + sin(u);\n"   # 8
        "}\n")
    got = _changes(src)
    assert got == [
        (1, 30, "default", "int", "float"),               # a parameter's default value
        (1, 46, "operand", "float", "float2"),            # a * d: the scalar splats
        (5, 9, "condition", "float", "bool"),
        (5, 18, "assignment", "int", "float"),
        (6, 12, "condition", "uint", "bool"),
        (6, 25, "operand", "int", "uint"),
        (7, 13, "switch", "uint", "int"),
        (8, 14, "argument", "float4", "float2"),          # truncation to the parameter
        (8, 25, "index", "float", "int"),
        (8, 31, "condition", "float", "bool"),
        (8, 35, "select", "int", "float"),                # ?: branches at the common type
        (8, 50, "argument", "uint", "float"),             # sin(uint) takes float
    ]


def test_out_and_inout_arguments_record_copy_in_and_copy_back():
    src = (
        "void f(inout float x, out float4 y) { x = x * 1.5; y = x; }\n"   # 1
        "float4 main(float4 p : TEXCOORD0) : COLOR0\n"
        "{\n"
        "    int k = 3; float3 v = 0;\n"                                 # 4
        "    f(k, v);\n"                                                 # 5
        "    float s, c; sincos(p.x, s, c);\n"                           # 6
        "    half h; modf(p.y, h);\n"                                    # 7
        "    return v.x + k + s + h;\n"
        "}\n")
    got = [g for g in _changes(src) if g[0] in (5, 6, 7)]
    assert got == [
        (5, 7, "argument", "int", "float"),               # inout: copy-in at the parameter
        (5, 7, "copy-back", "float", "int"),              # and its value back to the argument
        (5, 10, "copy-back", "float4", "float3"),         # out float4 -> float3 argument
        (7, 23, "copy-back", "float", "half"),            # modf computes at float
    ]


def test_casts_and_constructor_arguments():
    src = (
        "float4 f(float4 v, int i, bool b, float a[4])\n"        # 1
        "{\n"
        "    int3 k = (int3)v;\n"                                 # 3: cast float4 -> int3
        "    float4 w = float4(i, b, v.xy);\n"                    # 4: components to float
        "    float4 x = float4(i);\n"                             # 5: one argument: the whole
        "    float4 y = float4(a);\n"                             # 6: an array's components
        "    return w + x + y + k.x;\n"                           # 7
        "}\n")
    assert _changes(src) == [
        (3, 20, "cast", "float4", "int3"),
        (4, 23, "constructor", "int", "float"),
        (4, 26, "constructor", "bool", "float"),
        (5, 23, "constructor", "int", "float4"),
        (6, 23, "constructor", "float[4]", "float4"),
        (7, 24, "operand", "int", "float4"),
    ]


def _slots(src: str, name: str) -> list[tuple[int, int, str, str]]:
    """(line, column, from, to) of each component slot of variable ``name``'s initializer
    list (``cm.init_lists``)."""
    comp = api.front_end(src, path="t.fx")
    assert not comp.diagnostics.errors, comp.diagnostics.errors
    cm, sm = comp.checked, comp.diagnostics.source_map
    from fxc.front import ast
    v = next(n for n in ast.walk(cm.module) if isinstance(n, ast.Variable) and n.name == name)
    out = []
    for c in cm.init_lists[id(v.init)]:
        assert c.kind == "initializer"
        o = sm.origin(c.span.start)
        out.append((o.line, o.col, str(c.src), str(c.dst)))
    return out


def test_initializer_lists_convert_each_component_to_its_slot():
    src = (
        "struct S { int2 a; float b; bool c; };\n"                 # 1
        "float4 f(float3 v, int i)\n"
        "{\n"
        "    S s = {v, {i}};\n"                                    # 4: nested lists flatten
        "    float2x2 m = {1, i, 2.5, false};\n"                   # 5: a matrix row by row
        "    return s.b + m._11;\n"
        "}\n")
    # v's three floats fill a.x, a.y (to int) and b; i fills c (int -> bool)
    assert _slots(src, "s") == [
        (4, 12, "float", "int"), (4, 12, "float", "int"), (4, 12, "float", "float"),
        (4, 16, "int", "bool")]
    assert _slots(src, "m") == [
        (5, 19, "int", "float"), (5, 22, "int", "float"), (5, 25, "float", "float"),
        (5, 30, "bool", "float")]


def _agree(body: str, u: tuple[float, ...], pre: str = "") -> None:
    assert_gpu_matches_interpreter(f"float4 u; {pre} float4 main() : COLOR0 {{ {body} }}", u)


@pytest.mark.parametrize("u", [(3.0, -2.5, 0.0, 1.0), (-3.0, 0.75, 2.0, 0.0)])
def test_writer_and_interpreter_apply_the_same_copy_in_and_copy_back(u):
    # int k = -3: copy-in -3.0, x * 1.5 = -4.5, copy-back int(-4.5) = -4 (truncation);
    # the out float3 lands in float4's first three components only where the argument has
    # three (a float3 argument here: the record's type, not a guess).
    _agree("int k = int(u.x); float3 v = 0; f(k, v, u.y); "
           "return float4(k, v.x, v.z, v.y);", u,
           pre="void f(inout float x, out float3 y, float z) { x = x * 1.5; y = float3(x, z, x + z); }")


@pytest.mark.parametrize("u", [(2.75, -1.5, 0.0, 3.0), (-0.5, 7.25, 1.0, -2.0)])
def test_writer_and_interpreter_apply_the_same_cast_and_constructor_records(u):
    # int4(u) truncates toward zero; bool2(u.zw) is != 0; float4(arr) takes the array's
    # components in order; (int2)u.xy then float2 of it: the cast's record, then the
    # constructor's.
    _agree("int4 k = int4(u); bool2 b = bool2(u.zw); float a[4] = {u.w, u.z, u.y, u.x};"
           "float4 y = float4(a); float2 t = float2((int2)u.xy);"
           "return float4(k.x + k.y, b.x + 2 * b.y, t.x - t.y, 0) + y;", u)


def test_a_parameter_default_initializer_list_is_recorded_per_component():
    src = "float4 f(float4 b = {1, 2.5, true, 4}) { return b; }\n"
    comp = api.front_end(src, path="t.fx")
    cm = comp.checked
    from fxc.front import ast
    p = next(n for n in ast.walk(cm.module) if isinstance(n, ast.Param))
    assert [(str(c.src), str(c.dst)) for c in cm.init_lists[id(p.default)]] == [
        ("int", "float"), ("float", "float"), ("bool", "float"), ("int", "float")]


@pytest.mark.parametrize("u", [(2.75, -1.5, 0.0, 3.0), (-0.5, 7.25, 1.0, -2.0)])
def test_writer_and_interpreter_apply_the_same_initializer_list_records(u):
    # {u.xyz, {u.w}} into (int2, float, bool): 2.75 -> 2, -1.5 -> -1, 0.0, 3.0 -> true
    _agree("S s = {u.xyz, {u.w}}; int k[3] = {u.x, u.y, 7}; float2x2 m = {k[0], u.y, true, k[1]};"
           "return float4(s.a.x * 10 + s.a.y, s.b + s.c, m._11 + m._12 * 3, m._21 - m._22 + k[2]);",
           u, pre="struct S { int2 a; float b; bool c; };")


def test_writer_and_interpreter_apply_a_default_initializer_list():
    # the default's components convert to float4 (int, bool -> float) in both readers
    _agree("return f() + f(u);", (0.5, -1.0, 2.0, 0.25),
           pre="float4 f(float4 b = {1, 2.5, true, 4}) { return b * 2; }")


@pytest.mark.parametrize("u", [(0.0, 1.0, 3.0, -2.0), (-0.5, 0.0, 0.25, 4.0)])
def test_writer_and_interpreter_apply_the_same_vector_select_condition(u):
    # a float2 condition of ?: over float2/int2 operands: bool2 of it (the record), per
    # component; the int branch goes through the writer's fxc_select helper
    _agree("float2 c = u.xy; float2 r = c ? u.zw : u.wz; int2 k = c ? int2(1, 2) : int2(3, 4);"
           "return float4(r, k);", u)


# --- no conversion logic of the moved kinds left in the readers ---------------------------

READERS = sorted([*(ROOT / "fxc/back/glsl").glob("*.py"),
                  *(ROOT / "fxc/analysis").glob("interp*.py")])


def _calls(path: Path, names: set[str]):
    tree = pyast.parse(path.read_text())
    for node in pyast.walk(tree):
        if isinstance(node, pyast.Call) and isinstance(node.func, pyast.Attribute) \
                and node.func.attr in names:
            yield node


def test_readers_take_argument_and_copy_back_types_from_the_record_not_from_parameters():
    """No ``convert(...)``/``expr_as(...)`` in the writer or the interpreter takes its source or
    destination from a parameter or a signature (``p.type``, ``f.params[i].type``,
    ``sig.params[0]``): argument, copy-in and copy-back conversions are ``cm.implicit`` /
    ``cm.copy_back``."""
    bad = []
    for path in READERS:
        for call in _calls(path, {"convert", "expr_as"}):
            for arg in call.args[1:]:
                for n in pyast.walk(arg):
                    if isinstance(n, pyast.Attribute) and (
                            n.attr == "params" or (n.attr == "type" and isinstance(
                                n.value, (pyast.Name, pyast.Subscript, pyast.Attribute))
                                and "param" in pyast.unparse(n.value).lower() or
                                pyast.unparse(n).startswith("p.type"))):
                        bad.append(f"{path.name}:{call.lineno}: {pyast.unparse(call)}")
    assert not bad, bad


def test_readers_take_casts_and_constructor_arguments_from_the_record():
    """The writer's and the interpreter's casts and constructors read the checker's records
    (``cm.implicit``), and neither derives a component type of its own (``with_base``)."""
    seen = set()
    for path in READERS:
        tree = pyast.parse(path.read_text())
        for fn in pyast.walk(tree):
            if isinstance(fn, pyast.FunctionDef) and fn.name in (
                    "x_Cast", "x_Constructor", "ev_Cast", "ev_Constructor"):
                text = pyast.unparse(fn)
                assert "cm.implicit" in text and ".with_base(" not in text, (path.name, fn.name)
                seen.add(fn.name)
    assert seen == {"x_Cast", "x_Constructor", "ev_Cast", "ev_Constructor"}


def test_readers_take_initializer_list_components_from_the_record():
    """Both readers of an initializer list read the checker's per-slot record."""
    texts = {p.name: p.read_text() for p in READERS}
    assert "cm.init_lists" in texts["expr.py"] and "cm.init_lists" in texts["interp_exprs.py"]
    tree = pyast.parse(texts["expr.py"])
    fn = next(n for n in pyast.walk(tree) if isinstance(n, pyast.FunctionDef)
              and n.name == "init_list")
    assert not re.search(r"\bt\.base", pyast.unparse(fn))   # no component type from the walk


def test_readers_convert_conditions_from_the_record():
    """The writer's and the interpreter's condition readers take the checker's record; neither
    gives a vector condition a meaning of its own (the writer's old any() spelling)."""
    for path in READERS:
        tree = pyast.parse(path.read_text())
        for fn in pyast.walk(tree):
            if isinstance(fn, pyast.FunctionDef) and fn.name in ("truth", "condition"):
                text = pyast.unparse(fn)
                assert "any(" not in text and "[:, 0]" not in text, (path.name, fn.name)


def test_made_numeric_types_are_shared_values_and_keep_their_spelling():
    """vec/mat/with_base hand out one instance per type (a frozen value), equal to a newly
    made one; a min-precision type keeps its spelling (with_base drops it, as before)."""
    from fxc.sema import types as T
    a, b = T.vec("float", 3), T.vec("float", 3)
    assert a is b and a == T.Numeric("float", 1, 3, "vector") and str(a) == "float3"
    assert T.mat("half", 2, 3) is T.mat("half", 2, 3) and str(T.mat("half", 2, 3)) == "half2x3"
    assert a.with_base("bool") is T.vec("bool", 3) and str(a.with_base("bool")) == "bool3"
    low = T.parse_builtin("min16float2")
    assert str(low) == "min16float2" and low.minprec == "min16float"
    assert str(low.with_base("int")) == "int2" and low.with_base("int").minprec == ""
    assert T.conversion(a, a) is T.conversion(T.INT, T.INT) and T.conversion(a, a).cost == 0
