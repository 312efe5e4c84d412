"""One definition per intrinsic and conversion: the folded constant, the float64 interpreter and
the GPU (llvmpipe through tests/execgl.py) agree on it.

Parametrized over ``fxc.sema.intrinsics.TABLE``: every row with a reference (``ref``) is run,
so a new intrinsic is covered as soon as it has one (a row whose arguments are not the default
``float4``s needs an entry in ``CASES``; the test says so when it is missing). Per case:
- the interpreter (float64, lanes) runs ``R r = f(args)`` with the arguments as uniforms;
- the GPU runs the same shader with the same uniforms (the GLSL writer's lowering of the row);
- if the row folds, ``static const R F = f(literal args);`` is folded by the checker (float32)
  and by ``consteval.evaluate`` (the Effect's evaluator).
Tolerances: GPU vs interpreter rtol 2e-5 / atol 2e-6 (float32 GPU arithmetic, transcendentals
within a few ulps on llvmpipe; its acos/asin/atan/atan2 approximations rtol 5e-4); fold vs interpreter rtol 2e-6 / atol 1e-6 (float32 against
float64: a few roundings). NaN equals NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

from execgl import compile_entry, run
from fxc import api
from fxc.analysis.interp import Interpreter
from fxc.analysis.stages import entry_stage
from fxc.front import ast
from fxc.sema import consteval
from fxc.sema import intrinsics as I
from fxc.sema import rules as R
from fxc.sema import types as T

NAN, INF = float("nan"), float("inf")
A = [-2.5, -0.5, 0.0, 3.75]
B = [1.5, 6.5, 2.0, -1.25]
C = [0.25, 0.5, 0.75, 1.0]
POS = [0.5, 1.0, 2.0, 7.25]
UNIT = [-0.9, -0.25, 0.0, 0.8]


@dataclass(frozen=True)
class Case:
    types: tuple[str, ...]                 # HLSL argument types (out arguments included)
    values: tuple[tuple[float, ...], ...]  # row-major components of each in argument
    atol_gpu: float = 2e-6


def f4(*vals: list[float]) -> Case:
    return Case(("float4",) * len(vals), tuple(tuple(v) for v in vals))


# Arguments per intrinsic (default: f4(A), f4(A, B), f4(A, B, C) by arity). Domains keep the
# reference defined (logs of positives, asin in [-1, 1]); ties and signs where rules differ.
CASES: dict[str, list[Case]] = {
    "acos": [f4(UNIT)], "asin": [f4(UNIT)],
    "log": [f4(POS)], "log2": [f4(POS)], "log10": [f4(POS)], "sqrt": [f4(POS)],
    "rsqrt": [f4(POS)], "rcp": [f4([0.5, -4.0, 3.0, 7.25])],
    "pow": [f4(POS, [2.0, 0.5, -1.5, 3.0])],
    "round": [f4([2.5, -0.5, 0.5, -1.5]), f4([1.5, -2.5, 0.4, -0.6])],   # ties to even
    "ldexp": [f4(A, [1.0, -2.0, 0.0, 3.0])],
    "smoothstep": [f4([0.0] * 4, [1.0] * 4, [-0.5, 0.25, 0.5, 2.0])],
    "clamp": [f4(A, [-1.0] * 4, [2.0] * 4)],
    "isnan": [f4([NAN, INF, -INF, 1.0])], "isinf": [f4([NAN, INF, -INF, 1.0])],
    "isfinite": [f4([NAN, INF, -INF, 1.0])],
    "all": [f4([0.0, 1.0, 0.0, 2.0]), f4([1.0, 1.0, -1.0, 2.0])],
    "any": [f4([0.0, 1.0, 0.0, 2.0]), f4([0.0, 0.0, 0.0, 0.0])],
    "saturate": [f4([-2.5, 0.25, 1.0, 3.75])],
    "D3DCOLORtoUBYTE4": [f4(C)],
    "dot": [Case(("float3", "float3"), (tuple(A[:3]), tuple(B[:3])))],
    "cross": [Case(("float3", "float3"), ((1.0, 2.0, 3.0), (-2.0, 0.5, 4.0)))],
    "distance": [Case(("float3", "float3"), (tuple(A[:3]), tuple(B[:3])))],
    "length": [Case(("float3",), ((3.0, 0.0, 4.0),))],
    "normalize": [Case(("float3",), ((1.0, -2.0, 0.5),))],
    "reflect": [Case(("float3", "float3"), ((0.6, -0.8, 0.0), (0.0, 1.0, 0.0)))],
    "refract": [Case(("float3", "float3", "float"), ((0.6, -0.8, 0.0), (0.0, 1.0, 0.0), (0.9,))),
                Case(("float3", "float3", "float"), ((0.8, -0.6, 0.0), (0.0, 1.0, 0.0),
                                                     (1.5,)))],     # total internal reflection
    # dot(i, ng) == 0 gives -n (D3D and GLSL), < 0 gives n
    "faceforward": [Case(("float3",) * 3, ((1.0, 2.0, 3.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0))),
                    Case(("float3",) * 3, ((1.0, 2.0, 3.0), (1.0, 0.0, 0.0), (-1.0, 0.2, 0.0)))],
    "lit": [Case(("float",) * 3, ((0.5,), (0.8,), (4.0,))),
            Case(("float",) * 3, ((-0.5,), (0.8,), (4.0,)))],
    "dst": [f4(A, B)],
    "transpose": [Case(("float2x3",), ((1.0, 2.0, 3.0, 4.0, 5.0, 6.0),))],
    "determinant": [Case(("float3x3",), ((2.0, -1.0, 0.5, 1.0, 3.0, -2.0, 0.0, 1.5, 4.0),))],
    "mul": [Case(("float3", "float3x3"), ((1.0, -2.0, 0.5),
                                          (2.0, -1.0, 0.5, 1.0, 3.0, -2.0, 0.0, 1.5, 4.0))),
            Case(("float3x3", "float3"), ((2.0, -1.0, 0.5, 1.0, 3.0, -2.0, 0.0, 1.5, 4.0),
                                          (1.0, -2.0, 0.5))),
            Case(("float2x3", "float3x2"), ((1.0, 2.0, 3.0, 4.0, 5.0, 6.0),
                                            (0.5, -1.0, 2.0, 0.25, -3.0, 1.0))),
            Case(("float", "float4"), ((2.5,), tuple(A)))],
    "noise": [Case(("float3",), ((0.3, 1.7, -2.2),)), Case(("float2",), ((4.6, -0.4),)),
              Case(("float4",), ((-7.3, 2.05, 5.5, 9.0),))],
    "sincos": [Case(("float4", "float4", "float4"), (tuple(A),))],
    "modf": [Case(("float4", "float4"), ((-2.5, 1.75, 0.0, -0.25),))],
    "frexp": [Case(("float4", "float4"), ((-2.5, 1.75, 0.375, 12.0),))],
    "asint": [f4(A)], "asuint": [f4(A)], "asfloat": [f4(A)],
    "abs": [f4(A), Case(("int4",), ((-3.0, 0.0, 7.0, -2.0),))],
    "sign": [f4(A), Case(("int4",), ((-3.0, 0.0, 7.0, -2.0),))],
    "min": [f4(A, B), Case(("int4", "int4"), ((-3.0, 0.0, 7.0, 2.0), (1.0, -4.0, 7.0, 5.0)))],
    "max": [f4(A, B), Case(("int4", "int4"), ((-3.0, 0.0, 7.0, 2.0), (1.0, -4.0, 7.0, 5.0)))],
}

# llvmpipe's inverse trigonometry is a polynomial approximation (~1e-4 relative).
GPU_RTOL = {"acos": 5e-4, "asin": 5e-4, "atan": 3e-4, "atan2": 3e-4}
ROWS = sorted(n for n, r in I.TABLE.items() if r.ref is not None)
PROFILES = ("ps_3_0", "ps_4_0")
# D3D has these from shader model 5 only (below it they are E0506): run at ps_5_0
SM5_ONLY = {"ddx_fine", "ddy_fine", "ddx_coarse", "ddy_coarse"}
ROW_RUNS = [(n, p) for n in ROWS for p in (("ps_5_0",) if n in SM5_ONLY else PROFILES)]


def _cases(name: str) -> list[Case]:
    if name in CASES:
        return CASES[name]
    n = I.TABLE[name].arity[0]
    return [f4(*[A, B, C][:n])]


def _literal(x: float, base: str) -> str:
    if base in ("int", "uint"):
        return str(int(x)) + ("u" if base == "uint" else "")
    if math.isnan(x):
        return "(0.0 / 0.0)"
    if math.isinf(x):
        return "(1.0 / 0.0)" if x > 0 else "(-1.0 / 0.0)"
    return repr(float(x))


def _ctor(tname: str, vals: tuple[float, ...]) -> str:
    t = T.parse_builtin(tname)
    assert isinstance(t, T.Numeric)
    return f"{tname}({', '.join(_literal(v, t.base) for v in vals)})"


def _components(expr: str, t: T.Type) -> list[str]:
    """HLSL expressions of every component of ``expr`` (row by row)."""
    assert isinstance(t, T.Numeric)
    if t.is_matrix:
        return [f"{expr}[{r}][{c}]" for r in range(t.rows) for c in range(t.cols)]
    if t.is_scalar:
        return [expr]
    return [f"{expr}[{i}]" for i in range(t.size)]


def _shader(name: str, case: Case) -> tuple[str, list[str], T.Type | None, dict[str, list[float]]]:
    """The source, its output components, the result type and the uniform values."""
    types = [T.parse_builtin(t) for t in case.types]
    sig = I.TABLE[name].resolve(types)  # type: ignore[arg-type]
    assert not isinstance(sig, str), f"{name}{case.types}: {sig}; add a CASES entry"
    decls, args, body, comps = [], [], [], []
    uniforms: dict[str, list[float]] = {}
    vals = iter(case.values)
    for i, (tn, t) in enumerate(zip(case.types, types)):
        if i in sig.outs:
            body.append(f"{tn} o{i};")
            args.append(f"o{i}")
        else:
            v = next(vals)
            decls.append(f"uniform {tn} a{i};")
            uniforms[f"a{i}"] = list(v)
            args.append(f"a{i}")
    call = f"{name}({', '.join(args)})"
    res = sig.result if not isinstance(sig.result, T.VoidType) else None
    if res is not None:
        body.append(f"{res} r = {call};")
        comps += _components("r", res)
    else:
        body.append(f"{call};")
    for i in sig.outs:
        comps += _components(f"o{i}", types[i])  # type: ignore[arg-type]
    src = "\n".join(decls) + "\nfloat4 PS() : COLOR0 {\n" + "\n".join(body)
    src += "\nfloat c[%d] = {%s};\n" % (len(comps), ", ".join(f"(float){c}" for c in comps))
    return src, comps, res, uniforms


def _chunked_src(src: str, n: int, chunk: int) -> str:
    picks = [f"c[{4 * chunk + j}]" if 4 * chunk + j < n else "0" for j in range(4)]
    return src + f"return float4({', '.join(picks)});\n}}\n"


def _interp(src: str, uniforms: dict[str, list[float]], profile: str) -> np.ndarray:
    comp = api.front_end(src, path="t.fx")
    it = Interpreter(comp.checked, uniforms=uniforms, track=False)
    with np.errstate(all="ignore"):
        return it.run(entry_stage(comp, "PS", profile), {}, 1).outputs["COLOR0"][0]


def _gpu(src: str, uniforms: dict[str, list[float]], profile: str, types: dict[str, str]
         ) -> np.ndarray:
    prog = compile_entry(src, "PS", profile)
    up = {}
    for k, v in uniforms.items():
        t = T.parse_builtin(types[k])
        arr = np.array(v, np.float64)
        if isinstance(t, T.Numeric) and t.is_matrix:
            arr = arr.reshape(t.rows, t.cols)
        up[k] = arr.astype(np.int64) if isinstance(t, T.Numeric) and t.is_int else arr
    return run(prog, size=(1, 1), uniforms=up)[0, 0].astype(np.float64)


def _outputs(name: str, case: Case, profile: str, where: str) -> np.ndarray:
    src, comps, _res, uniforms = _shader(name, case)
    types = {f"a{i}": t for i, t in enumerate(case.types)}
    out = []
    for chunk in range((len(comps) + 3) // 4):
        s = _chunked_src(src, len(comps), chunk)
        got = _interp(s, uniforms, profile) if where == "interp" else _gpu(s, uniforms, profile,
                                                                           types)
        out.extend(got[:min(4, len(comps) - 4 * chunk)])
    return np.array(out, np.float64)


def _fold(name: str, case: Case) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The checker's fold and consteval.evaluate's of ``name(literal args)`` (None: no fold)."""
    row = I.TABLE[name]
    _src, _comps, res, _u = _shader(name, case)
    if not row.fold or res is None:
        return None, None
    args = [_ctor(tn, v) for tn, v in zip(case.types, case.values)]
    text = f"static const {res} F = {name}({', '.join(args)});\n"
    comp = api.front_end(text, path="t.fx")
    c = comp.checked.globals["F"].value
    assert c is not None, f"{name} did not fold"
    init = next(v for v in comp.module.items if isinstance(v, ast.Variable)).init
    ev = consteval.evaluate(init)
    ev = ev if isinstance(ev, list) else [ev]
    return (np.array([float(x) for x in c.values]), np.array([float(x) for x in ev]))


@pytest.mark.parametrize("name, profile", ROW_RUNS)
def test_fold_interpreter_and_gpu_agree(name: str, profile: str) -> None:
    for case in _cases(name):
        ref = _outputs(name, case, profile, "interp")
        gpu = _outputs(name, case, profile, "gpu")
        np.testing.assert_allclose(gpu, ref, rtol=GPU_RTOL.get(name, 2e-5), atol=case.atol_gpu,
                                   err_msg=f"{name}{case.types} {case.values} GPU vs interpreter")
        checked, evaluated = _fold(name, case)
        if checked is not None:
            np.testing.assert_allclose(checked, ref, rtol=2e-6, atol=1e-6,
                                       err_msg=f"{name}{case.values} checker fold vs interpreter")
            # the Effect's evaluator writes float32 values as their shortest decimal
            np.testing.assert_array_equal(evaluated.astype(np.float32), checked.astype(np.float32),
                                          err_msg=f"{name}: consteval.evaluate vs checker fold")


def test_every_row_with_a_reference_is_run():
    # The parametrization is the table: a row gains its test when it gains a reference; the
    # rows without one are the pipeline's (discard, sampling).
    assert set(ROWS) == {n for n, r in I.TABLE.items() if r.ref is not None}
    without = {n for n, r in I.TABLE.items() if r.ref is None}
    assert without == {"clip"} | {n for n in I.TABLE if n.startswith("tex")}


# --- conversions: every pair of bool/int/uint/float, with HLSL's rules (fxc.sema.rules) ----
CONVERSIONS = [
    ("float4", "int4", (2.7, -2.7, 0.5, -0.5)),
    ("float4", "uint4", (2.7, 0.5, 3e9, 7.0)),
    ("float4", "bool4", (0.0, 0.5, -0.0, -3.0)),
    ("int4", "float4", (16777217, -16777217, 7, -1)),     # rounds to float32
    ("int4", "uint4", (-1, 0, 7, -2147483648)),            # keeps the 32 bits
    ("int4", "bool4", (0, -1, 7, 0)),
    ("uint4", "int4", (0, 7, 2147483647, 1)),
    ("uint4", "float4", (0, 7, 16777217, 1)),
    ("uint4", "bool4", (0, 7, 0, 1)),
    ("bool4", "float4", (1, 0, 1, 0)),
    ("bool4", "int4", (1, 0, 1, 0)),
    ("bool4", "uint4", (0, 1, 1, 0)),
    ("float4x4", "float3x3", tuple(float(i) for i in range(16))),   # truncation
    ("float", "float3", (2.5,)),                                    # splat
]


@pytest.mark.parametrize("src_t, dst_t, vals", CONVERSIONS,
                         ids=[f"{a}-{b}" for a, b, _ in CONVERSIONS])
def test_conversions_agree(src_t: str, dst_t: str, vals: tuple[float, ...]) -> None:
    st, dt = T.parse_builtin(src_t), T.parse_builtin(dst_t)
    assert isinstance(st, T.Numeric) and isinstance(dt, T.Numeric)
    comps = _components("r", dt)
    src = (f"uniform {src_t} a0;\nfloat4 PS() : COLOR0 {{\n{dst_t} r = ({dst_t})a0;\n"
           f"float c[{len(comps)}] = {{{', '.join(f'(float){c}' for c in comps)}}};\n")
    uniforms = {"a0": [float(v) for v in vals]}
    for profile in PROFILES:
        ref, gpu = [], []
        for chunk in range((len(comps) + 3) // 4):
            s = _chunked_src(src, len(comps), chunk)
            k = min(4, len(comps) - 4 * chunk)
            ref.extend(_interp(s, uniforms, profile)[:k])
            gpu.extend(_gpu(s, uniforms, profile, {"a0": src_t})[:k])
        np.testing.assert_allclose(gpu, ref, rtol=2e-7, atol=0, err_msg=f"{profile} GPU")
        given = consteval.Const(st, tuple(R.convert(np.array(vals), st.base).tolist()))
        folded = consteval.convert_const(given, dt)
        assert folded is not None
        # compared as the float4 the shader writes (the fold keeps the exact int)
        np.testing.assert_array_equal(np.array([float(x) for x in folded.values], np.float32),
                                      np.array(ref, np.float32), err_msg=f"{profile} fold")


# --- operators whose rules differ from Python's or GLSL's (fxc.sema.rules) ----------------
OPERATORS = [
    ("int4", "/", (7, -7, 5, -2147483648), (2, 2, 0, -1)),      # x / 0, INT_MIN / -1
    ("int4", "%", (7, -7, -5, -2147483648), (2, 2, 0, -1)),
    ("uint4", "/", (7, 0, 5, 4000000000), (2, 3, 0, 7)),
    ("uint4", "%", (7, 0, 5, 4000000000), (2, 3, 0, 7)),
    ("int4", "<<", (1, -1, 3, 5), (33, 31, 0, 64)),              # the low 5 bits count
    ("int4", ">>", (-8, 8, -1, 1024), (33, 1, 31, 36)),
    ("uint4", ">>", (4294967295, 8, 1, 1024), (36, 1, 31, 4)),
    ("int4", "+", (2147483647, -2147483648, 5, 0), (1, -1, -5, 0)),   # wraps
    ("int4", "*", (65536, -65536, 3, 0), (65536, 65536, -3, 5)),
]


# SM2/3 emulate integers with floats: only int / and % have a D3D9 rule to compare there.
OPERATOR_RUNS = [(p, *o) for o in OPERATORS for p in PROFILES
                 if p == "ps_4_0" or (o[0] == "int4" and o[1] in ("/", "%"))]


@pytest.mark.parametrize("profile, t, op, xs, ys", OPERATOR_RUNS,
                         ids=[f"{r[0]}-{r[1]}{r[2]}" for r in OPERATOR_RUNS])
def test_integer_operators_agree(profile: str, t: str, op: str, xs: tuple[int, ...],
                                 ys: tuple[int, ...]) -> None:
    src = (f"uniform {t} a0; uniform {t} a1;\nfloat4 PS() : COLOR0 {{\n{t} r = a0 {op} a1;\n"
           "float c[4] = {(float)r[0], (float)r[1], (float)r[2], (float)r[3]};\n")
    s = _chunked_src(src, 4, 0)
    uniforms = {"a0": list(map(float, xs)), "a1": list(map(float, ys))}
    ref = _interp(s, uniforms, profile)
    gpu = _gpu(s, uniforms, profile, {"a0": t, "a1": t})
    np.testing.assert_allclose(gpu, ref, rtol=1e-7, atol=0)
