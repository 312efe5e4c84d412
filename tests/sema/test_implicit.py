"""The checker's record of implicit conversions (``CheckedModule.implicit`` / ``op_types``),
and the two readers of it agreeing: the GLSL writer (run on llvmpipe through tests/execgl.py)
and the float64 interpreter compute the same values for programs whose meaning hangs on where
a conversion goes.

Tolerance GPU vs interpreter: exact for integers, rtol 1e-6 for floats (one float32 rounding
of values that are exact in float64 here).
"""
from __future__ import annotations

import pytest

from execgl import assert_gpu_matches_interpreter
from fxc import api
from fxc.front import ast
from fxc.sema import types as T


def _checked(src: str):
    comp = api.front_end(src, path="t.fx")
    assert not comp.diagnostics.errors, comp.diagnostics.errors
    return comp.checked


def _nodes(cm, kind):
    return [n for n in ast.walk(cm.module) if isinstance(n, kind)]


def test_binary_operands_record_the_common_type_with_the_splat_and_the_bool_rule():
    cm = _checked("float4 f(float4 v, int i, bool b) { return v * i + (b + b); }")
    bins = _nodes(cm, ast.Binary)
    mul = next(n for n in bins if n.op == "*")
    badd = next(n for n in bins if n.op == "+" and isinstance(n.left, ast.Ident))
    add = next(n for n in bins if n.op == "+" and n is not badd)
    f4 = T.vec("float", 4)
    assert cm.op_types[id(mul)] == f4
    assert cm.implicit[id(mul.right)].dst == f4            # int -> float4: the splat is recorded
    assert cm.op_types[id(badd)] == T.INT               # bool + bool computes in int
    assert cm.implicit[id(badd.left)].dst == T.INT
    assert cm.implicit[id(add.right)].dst == f4
    ret = _nodes(cm, ast.Return)[0]
    assert cm.implicit[id(ret.value)].dst == f4


def test_arguments_returns_initializers_conditions_and_indices_are_recorded():
    cm = _checked("""
        float2 g(float2 a) { return a; }
        float h(int n) { float arr[3] = {1, 2, 3}; float3 v = 1; float4 w = float4(1, 2, 3, 4);
                         if (n) { v = w; } return g(w).x + arr[v.x] + (n ? 1 : 2.5); }""")
    call = next(c for c in _nodes(cm, ast.Call) if c.name == "g")
    assert cm.implicit[id(call.args[0])].dst == T.vec("float", 2)     # truncation float4 -> float2
    cond = _nodes(cm, ast.If)[0].cond
    assert cm.implicit[id(cond)].dst == T.BOOL
    v_init = next(v for v in _nodes(cm, ast.Variable) if v.name == "v").init
    assert cm.implicit[id(v_init)].dst == T.vec("float", 3)           # scalar splat on init
    assign = _nodes(cm, ast.Assign)[0]
    assert cm.implicit[id(assign.value)].dst == T.vec("float", 3)     # float4 -> float3
    index = _nodes(cm, ast.Index)[0]
    assert cm.implicit[id(index.index)].dst == T.INT                  # float index -> int
    sel = _nodes(cm, ast.Conditional)[0]
    assert cm.implicit[id(sel.cond)].dst == T.BOOL
    assert cm.implicit[id(sel.then)].dst == T.FLOAT and cm.implicit[id(sel.else_)].dst == T.FLOAT


def test_compound_assignment_records_the_operator_type_not_the_target_type():
    cm = _checked("int f(int i) { i += 1.5; return i; }")
    a = _nodes(cm, ast.Assign)[0]
    assert cm.op_types[id(a)] == T.FLOAT
    assert cm.implicit[id(a.value)].dst == T.FLOAT


AGREE = [
    # a op= b is a = a op b: int i = -3; i += 1.5 is int(-1.5) = -1 (not -3 + int(1.5) = -2)
    ("int i = int(u.x); i += u.y; int j = int(u.z); j *= u.w; j -= 0.75;"
     "return float4(i, j, 0, 1);", (-3.0, 1.5, 3.0, 0.5)),
    ("uint k = 7; k /= u.y; float3 v = u.x; v *= u.zzw; return float4(v, k);",
     (2.0, 2.5, 3.0, -1.0)),
    ("bool b = u.x; int n = b + b; float2 t = u.zw; t += u; "        # float4 -> float2
     "return float4(n, t, (u.y ? 1 : 2.5) + (u.x && u.w));", (1.0, 0.0, 0.25, 4.0)),
    # conditions are scalars used as bool (a vector one is E0426): float1, a component, any()
    ("float1 c = u.x; float r = 0; if (c) r = 1; if (any(u.yz)) r += 2; if (u.w) r += 4;"
     "int k = 0; while (u.y - k > 0) k++; return float4(r, k, 0, 1);", (0.0, 2.5, 0.0, -1.0)),
    ("float1 c = u.x; float r = 0; if (c) r = 1; if (any(u.yz)) r += 2; if (u.w) r += 4;"
     "int k = 0; while (u.y - k > 0) k++; return float4(r, k, 0, 1);", (-0.0, 0.0, 0.0, 0.5)),
]


@pytest.mark.parametrize("body,u", AGREE)
def test_writer_and_interpreter_read_the_same_conversions(body: str, u: tuple[float, ...]):
    assert_gpu_matches_interpreter(f"float4 u; float4 main() : COLOR0 {{ {body} }}", u)
