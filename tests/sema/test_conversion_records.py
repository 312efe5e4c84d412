"""The conversions session 6 moved onto the checker's records, and proof that both readers
follow them: componentwise records (``cm.components``: an array/struct constructor argument,
a cast to or from an aggregate, an assignment to a cast/constructor view), method out values
(``cm.copy_back`` of GetDimensions' arguments), the operands of ``&&``/``||``/``!`` and the
condition of a matrix ``?:``.

"Follow" is shown by planting a record that differs from the one HLSL gives (an int where the
rule says float) and checking that the GLSL writer's output, drawn on llvmpipe, and the
float64 interpreter both give the planted meaning, computed here independently with numpy.
Tolerance: exact for the integer-valued results used here (rtol 1e-6 for floats).
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np
import pytest

from execgl import run
from fxc import api
from fxc.analysis.interp import Interpreter
from fxc.analysis.stages import entry_stage
from fxc.analysis.interp_sampler import ImageSampler
from fxc.back.glsl.program import lower_entry
from fxc.diagnostics import Diagnostics, FxcError
from fxc.front import ast
from fxc.sema import types as T
from fxc.sema.symbols import Convert, CheckedModule

INT, FLOAT, BOOL, UINT = T.INT, T.FLOAT, T.BOOL, T.UINT


def _comp(src: str) -> Any:
    comp = api.front_end(src, path="t.fx")
    assert not comp.diagnostics.errors, comp.diagnostics.errors
    return comp


def _nodes(cm: CheckedModule, cls: type) -> list[Any]:
    return [n for n in ast.walk(cm.module) if isinstance(n, cls)]


def _both(src: str, u: tuple[float, ...], plant: Callable[[CheckedModule], None] | None = None,
          textures: dict[str, np.ndarray] | None = None) -> tuple[np.ndarray, np.ndarray, str]:
    """(GPU pixel, interpreter pixel, fragment GLSL) of ``main`` after ``plant`` changed the
    checker's records."""
    comp = _comp(src)
    if plant is not None:
        plant(comp.checked)
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", d)
    gpu = run(prog, size=(1, 1), uniforms={"u": np.array(u, np.float32)},
              textures=textures)[0, 0]
    it = Interpreter(comp.checked, uniforms={"u": np.array(u)}, track=False,
                     sampler=ImageSampler(images=dict(textures or {})))
    ref = it.run(entry_stage(comp, "main", "ps_4_0"), {}, 1).outputs["COLOR0"][0]
    assert prog.fragment is not None
    return gpu, ref, prog.fragment.code


def _close(gpu: np.ndarray, ref: np.ndarray, want: list[float]) -> None:
    np.testing.assert_allclose(ref, want, rtol=1e-6, atol=0)
    np.testing.assert_allclose(gpu, want, rtol=1e-6, atol=0)


# --- what the checker records ---------------------------------------------------------------

def test_componentwise_records_of_aggregate_constructor_arguments_casts_and_views():
    src = ("struct S { int a; float2 b; };\n"
           "float4 main(float4 p : TEXCOORD0) : COLOR0\n"
           "{\n"
           "    int k[2] = {1, 2};\n"
           "    float4 v = float4(k, p.xy);\n"          # k's two ints to float
           "    S s = (S)p.xyz;\n"                      # float -> int, float, float
           "    float3 w = (float3)s;\n"                # int, float, float -> float
           "    float4 x = float4(s, 1);\n"
           "    (int2)w = p.zw;\n"                      # w's float components take int2's
           "    return v + w.x + x;\n"
           "}\n")
    cm = _comp(src).checked
    ctor = [c for c in _nodes(cm, ast.Constructor) if len(c.args) == 2]
    k_arg, s_arg = ctor[0].args[0], ctor[1].args[0]
    pairs = lambda recs: [(str(r.src), str(r.dst), r.kind) for r in recs]   # noqa: E731
    assert pairs(cm.components[id(k_arg)]) == [("int", "float", "constructor")] * 2
    assert pairs(cm.components[id(s_arg)]) == [("int", "float", "constructor"),
                                                ("float", "float", "constructor"),
                                                ("float", "float", "constructor")]
    casts = _nodes(cm, ast.Cast)
    to_s = next(c for c in casts if c.type.name == "S")
    assert pairs(cm.components[id(to_s.operand)]) == [
        ("float", "int", "cast"), ("float", "float", "cast"), ("float", "float", "cast")]
    to_f3 = next(c for c in casts if c.type.name == "float3")
    assert pairs(cm.components[id(to_f3.operand)]) == [
        ("int", "float", "cast"), ("float", "float", "cast"), ("float", "float", "cast")]
    view = next(a for a in _nodes(cm, ast.Assign) if isinstance(a.target, ast.Cast))
    # the value at the view's type (int2), each component into w's float x and y
    assert pairs(cm.components[id(view)]) == [("int", "float", "assignment")] * 2
    # a numeric cast records no components
    assert all(id(c.operand) not in cm.components for c in casts if c.type.name == "int2")


def test_get_dimensions_out_arguments_record_their_copy_back():
    src = ("Texture2D t;\n"
           "float4 main() : COLOR0 { uint w, h; float fw, fh; t.GetDimensions(w, h);\n"
           "    t.GetDimensions(fw, fh); return float4(w, h, fw, fh); }\n")
    cm = _comp(src).checked
    calls = _nodes(cm, ast.MethodCall)
    got = [[(str(cm.copy_back[id(a)].src), str(cm.copy_back[id(a)].dst),
             cm.copy_back[id(a)].kind) for a in c.args] for c in calls]
    assert got == [[("uint", "uint", "copy-back")] * 2, [("float", "float", "copy-back")] * 2]


# --- ?: with a vector condition over structs or arrays (HLSL: rejected) ------------------

@pytest.mark.parametrize("operands", ["a : b", "arr : arr"])
def test_a_vector_condition_over_structs_or_arrays_is_an_error(operands):
    # fxc.exe rejects struct and array operands of ?: (X3020); a condition of more than one
    # component selects per component, which only numeric operands have.
    src = ("struct S { float v; };\n"
           "float4 main(float4 u : TEXCOORD0) : COLOR0\n"
           "{\n"
           f"    S a, b; float arr[2]; a.v = 1; b.v = 2; arr[0] = 0; arr[1] = 1;\n"
           f"    float r = (u.xy ? {operands})" + (".v" if operands == "a : b" else "[0]") + ";\n"
           "    return r;\n"
           "}\n")
    with pytest.raises(FxcError) as exc:
        api.front_end(src, path="t.fx")
    errs = exc.value.diagnostics.errors
    assert [e.code for e in errs] == ["E0448"], errs
    text = exc.value.diagnostics.render("caret")
    assert "t.fx:5:16" in text and "float2" in text, text


@pytest.mark.parametrize("decl,use", [("S a, b; a.v = 1; b.v = 2;", "S r = u.x ? a : b; return r.v;"),
                                      ("float a[2] = {1, 2};", "return (u.x ? a : a)[0];")])
def test_a_scalar_condition_over_structs_or_arrays_is_an_error(decl, use):
    # fxc.exe rejects these too (X3020 "type mismatch between conditional values", even for
    # one struct type under a scalar condition: DXC's -HV 2018 verify tests, whose fxc-error
    # annotations are checked against fxc.exe); ?: selects numeric values (and objects)
    src = ("struct S { float v; };\n"
           f"float4 main(float4 u : TEXCOORD0) : COLOR0 {{ {decl}\n"
           f"    {use} }}\n")
    with pytest.raises(FxcError) as exc:
        api.front_end(src, path="t.fx")
    errs = exc.value.diagnostics.errors
    assert [e.code for e in errs] == ["E0417"], errs
    text = exc.value.diagnostics.render("caret")
    col = use.index("u.x") + 5
    assert f"t.fx:3:{col}" in text and "must be numeric" in text, text


# --- both readers follow a planted record ----------------------------------------------------

def test_aggregate_constructor_argument_follows_its_component_records():
    src = ("float4 u;\nfloat4 main() : COLOR0 { float a[2] = {u.x, u.y};"
           " return float4(a, u.zw); }\n")

    def plant(cm: CheckedModule) -> None:   # a's first component through int
        arg = next(c for c in _nodes(cm, ast.Constructor) if len(c.args) == 2).args[0]
        recs = cm.components[id(arg)]
        cm.components[id(arg)] = (Convert(FLOAT, INT, "constructor", recs[0].span),) + recs[1:]

    gpu, ref, _ = _both(src, (2.75, -1.5, 0.25, 3.0))
    _close(gpu, ref, [2.75, -1.5, 0.25, 3.0])
    gpu, ref, code = _both(src, (2.75, -1.5, 0.25, 3.0), plant)
    assert "int(" in code
    _close(gpu, ref, [2.0, -1.5, 0.25, 3.0])


def test_aggregate_cast_follows_its_component_records():
    src = ("struct S { float a; float3 b; };\nfloat4 u;\n"
           "float4 main() : COLOR0 { S s = (S)u; return float4(s.a, s.b); }\n")

    def plant(cm: CheckedModule) -> None:   # the struct's third component through int
        cast = _nodes(cm, ast.Cast)[0]
        recs = list(cm.components[id(cast.operand)])
        recs[2] = Convert(FLOAT, INT, "cast", recs[2].span)
        cm.components[id(cast.operand)] = tuple(recs)

    gpu, ref, code = _both(src, (2.75, -1.5, 3.5, -0.25), plant)
    assert "fxc_cast" in code
    _close(gpu, ref, [2.75, -1.5, 3.0, -0.25])


def test_view_assignment_follows_its_component_records():
    src = ("float4 u;\nfloat4 main() : COLOR0 { float4 w = 0; (float2)w = u.xy;"
           " return w; }\n")

    def plant(cm: CheckedModule) -> None:   # the second component lands through int
        a = next(a for a in _nodes(cm, ast.Assign) if isinstance(a.target, ast.Cast))
        recs = cm.components[id(a)]
        cm.components[id(a)] = (recs[0], Convert(FLOAT, INT, "assignment", recs[1].span))

    gpu, ref, _ = _both(src, (2.75, -1.5, 0.0, 0.0))
    _close(gpu, ref, [2.75, -1.5, 0.0, 0.0])
    gpu, ref, _ = _both(src, (2.75, -1.5, 0.0, 0.0), plant)
    _close(gpu, ref, [2.75, -1.0, 0.0, 0.0])


def test_not_follows_its_operand_record():
    src = "float4 u;\nfloat4 main() : COLOR0 { return float4(!u.x, !u.yz, 0); }\n"

    def plant(cm: CheckedModule) -> None:   # !x of x through int first: 0.5 -> 0 -> true
        for n in _nodes(cm, ast.Unary):
            rec = cm.implicit[id(n.operand)]
            cm.implicit[id(n.operand)] = Convert(rec.src, rec.dst.with_base("int"),
                                                 "operand", rec.span)

    gpu, ref, _ = _both(src, (0.5, 0.0, -0.25, 0.0))
    _close(gpu, ref, [0.0, 1.0, 0.0, 0.0])
    gpu, ref, code = _both(src, (0.5, 0.0, -0.25, 0.0), plant)
    assert "!(int(u.x) != 0)" in code and "not(notEqual(ivec2(u.yz)" in code
    _close(gpu, ref, [1.0, 1.0, 1.0, 0.0])


def test_logical_operands_follow_their_records_in_the_interpreter():
    src = "float4 u;\nfloat4 main() : COLOR0 { return (u.x && u.y) ? 1 : 2; }\n"
    comp = _comp(src)
    cm = comp.checked
    b = _nodes(cm, ast.Binary)[0]
    u = {"u": np.array([0.5, 1.0, 0, 0])}
    ref = Interpreter(cm, uniforms=u, track=False).run(entry_stage(comp, "main", "ps_4_0"),
                                                       {}, 1)
    assert ref.outputs["COLOR0"][0][0] == 1.0            # 0.5 && 1.0: true
    rec = cm.implicit[id(b.left)]
    cm.implicit[id(b.left)] = Convert(rec.src, INT, "operand", rec.span)   # 0.5 -> 0: false
    ref = Interpreter(cm, uniforms=u, track=False).run(entry_stage(comp, "main", "ps_4_0"),
                                                       {}, 1)
    assert ref.outputs["COLOR0"][0][0] == 2.0


def test_matrix_select_takes_its_shape_from_the_condition_record():
    # a float2x2 condition selects per component; a planted scalar condition record makes
    # both readers select whole matrices by its first component
    src = ("float4 u;\nfloat4 main() : COLOR0 { float2x2 c = {u.x, u.y, u.z, u.w};"
           " float2x2 a = 1, b = 2; float2x2 r = c ? a : b;"
           " return float4(r[0], r[1]); }\n")

    def plant(cm: CheckedModule) -> None:
        cond = _nodes(cm, ast.Conditional)[0].cond
        rec = cm.implicit[id(cond)]
        cm.implicit[id(cond)] = Convert(rec.src, BOOL, "condition", rec.span)

    gpu, ref, code = _both(src, (1.0, 0.0, 0.0, 3.0))
    assert "fxc_msel" in code
    _close(gpu, ref, [1.0, 2.0, 2.0, 1.0])
    gpu, ref, code = _both(src, (1.0, 0.0, 0.0, 3.0), plant)
    assert "fxc_msel" not in code
    _close(gpu, ref, [1.0, 1.0, 1.0, 1.0])


def test_get_dimensions_follows_its_copy_back_record():
    src = ("Texture2D t;\nfloat4 u;\nfloat4 main() : COLOR0 { uint w, h; t.GetDimensions(w, h);"
           " return float4(w, h, 0, 0); }\n")
    tex = {"t": np.zeros((2, 3, 4), np.float32)}       # 3 wide, 2 high

    def plant(cm: CheckedModule) -> None:   # the width's value through bool: 3 -> true -> 1
        a = _nodes(cm, ast.MethodCall)[0].args[0]
        cm.copy_back[id(a)] = Convert(BOOL, UINT, "copy-back", a.span)

    gpu, ref, _ = _both(src, (0, 0, 0, 0), textures=tex)
    _close(gpu, ref, [3.0, 2.0, 0.0, 0.0])
    gpu, ref, code = _both(src, (0, 0, 0, 0), plant, textures=tex)
    assert "uint(bool(" in code
    _close(gpu, ref, [1.0, 2.0, 0.0, 0.0])


def test_compound_assignment_reads_and_stores_by_its_records():
    # int k += 1.5: k read at float, k + 1.5 stored back through int (truncation)
    src = "float4 u;\nfloat4 main() : COLOR0 { int k = int(u.x); k += u.y; return k; }\n"
    gpu, ref, _ = _both(src, (3.0, 1.75, 0, 0))
    _close(gpu, ref, [4.0] * 4)
    # a float target whose planted store record goes through int: both readers follow it
    # (the writer's text; GLSL would not take an int into the float, so it is not drawn)
    src = "float4 u;\nfloat4 main() : COLOR0 { float x = u.x; x += 0.25; return x; }\n"
    comp = _comp(src)
    cm = comp.checked
    a = next(a for a in _nodes(cm, ast.Assign) if a.op == "+=")
    cm.copy_back[id(a.target)] = Convert(FLOAT, INT, "assignment", a.span)
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    prog = lower_entry(comp, "main", "ps_4_0", "glsl330", d)
    assert prog.fragment is not None and " = int((" in prog.fragment.code
    it = Interpreter(cm, uniforms={"u": np.array([2.5, 0, 0, 0])}, track=False)
    assert it.run(entry_stage(comp, "main", "ps_4_0"), {}, 1).outputs["COLOR0"][0][0] == 2.0
