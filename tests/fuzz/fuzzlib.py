"""Fuzzing fxc: inputs (a grammar-aware generator, byte and token mutators over the samples and
tests/fx) and targets (every stage), with one oracle: nothing but ``FxcError`` may escape.

Inputs, as hypothesis strategies (so failures shrink to a small reproducer):
- ``effects()``: effect source built from the FX grammar's shapes: parameters with semantics
  and annotations, textures and samplers, structs, functions whose statements and expressions
  nest (if/else, for, while, swizzles, constructors, intrinsics, casts, ternaries), techniques
  and passes with states and SAS scripts (loops included);
- ``byte_mutants()``: a corpus file with bytes flipped, deleted, inserted (NUL, 0xFF, quotes,
  braces) or whole ranges duplicated;
- ``token_mutants()``: a corpus file lexed by the preprocessor, with tokens deleted,
  duplicated, swapped or replaced by other tokens of the corpus and of FX.

Targets (``run_all``), each a stage of the pipeline: the front end (preprocess, parse, check),
the effect model, lowering with the GLSL writer for glsl330/glsl450/essl300 (every pass), the
external back ends (SPIR-V, WGSL, MSL through glslang, spirv-tools, naga and spirv-cross; long
runs only), and the SAS script interpreter (every technique, on a host that records and counts).

A defect is any other exception, a diagnostic with a code missing from the table, or a
diagnostic that cannot be rendered. ``Stats`` counts inputs and defects per target.
"""
from __future__ import annotations

import hashlib
import os
import pathlib
import traceback
from dataclasses import dataclass, field
from typing import Any, Callable

from hypothesis import strategies as st

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPRODUCERS = pathlib.Path(__file__).resolve().parent / "reproducers"


def corpus() -> list[tuple[str, str]]:
    """(path, text) of every effect in samples/ and tests/fx/, sorted (a fixed corpus)."""
    out = []
    for base in (ROOT / "samples", ROOT / "tests" / "fx"):
        for p in sorted(base.rglob("*.fx")):
            out.append((str(p), p.read_text(encoding="utf-8", errors="surrogateescape")))
    return out


# ---- the generator -------------------------------------------------------------------------

SCALARS = ["float", "half", "int", "bool", "uint"]
VECTORS = ["float2", "float3", "float4", "int2", "int4", "bool3", "half4"]
MATRICES = ["float4x4", "float3x3", "float2x2", "float4x3"]
TYPES = SCALARS + VECTORS + MATRICES
SEMANTICS = ["WorldViewProjection", "World", "ViewInverse", "Time", "Diffuse", "Position",
             "ViewportPixelSize", "COLOR0", "TEXCOORD0", "POSITION", ""]
INTRINSICS = ["abs", "sin", "cos", "saturate", "frac", "floor", "sqrt", "rsqrt", "normalize",
              "length", "dot", "cross", "lerp", "max", "min", "clamp", "pow", "fmod", "atan2",
              "step", "smoothstep", "reflect", "mul", "exp", "log", "ddx", "fwidth", "any",
              "all", "round", "sign", "tex2D", "tex2Dlod", "noise", "lit", "determinant"]
BINOPS = ["+", "-", "*", "/", "%", "<", ">", "<=", ">=", "==", "!=", "&&", "||", "&", "|",
          "^", "<<", ">>"]
PROFILES = ["vs_2_0", "vs_3_0", "ps_2_0", "ps_2_b", "ps_3_0", "vs_4_0", "ps_4_0", "vs_1_1",
            "ps_1_4", "bogus"]
STATES = ["ZEnable = true", "ZEnable = false", "CullMode = None", "CullMode = CW",
          "AlphaBlendEnable = true", "SrcBlend = SrcAlpha", "DestBlend = InvSrcAlpha",
          "ZWriteEnable = false", "FillMode = Wireframe", "BlendOp = Add",
          "StencilEnable = true", "ColorWriteEnable = 0", "AlphaTestEnable = true",
          "Sampler[0] = (S0)", "Texture[0] = <T0>", "PointSize = 2", "Bogus = 1"]
SCRIPT_CMDS = ["RenderColorTarget0=T0", "RenderColorTarget0=", "RenderDepthStencilTarget=D0",
               "ClearSetColor=C0", "Clear=Color", "Clear=Depth", "ScriptExternal=color",
               "Pass=p0", "Pass=p1", "Draw=Buffer", "Draw=Geometry", "LoopByCount=N",
               "LoopByCount=3", "LoopEnd", "LoopGetIndex=I", "Technique=t0", "Hint=x",
               "RenderPort=x", "Bogus=1", "Pass=nope", "LoopByCount=99999"]

NAMES = st.sampled_from(["a", "b", "c", "x", "y", "uv", "p", "n", "i", "C0", "N", "I", "T0",
                         "S0", "D0", "f0", "g", "tmp", "color"])


def _lit() -> st.SearchStrategy[str]:
    return st.one_of(st.integers(-5, 2**33).map(str),
                     st.floats(allow_nan=False, allow_infinity=False, width=32).map(
                         lambda f: repr(f) if "e" not in repr(f) else "1e30"),
                     st.sampled_from(["0.5f", "1e-45", "3.4e38", "0x7fffffff", "true",
                                      "false", "1.#INF", "-0.0"]))


def expressions(depth: int = 3) -> st.SearchStrategy[str]:
    leaf = st.one_of(_lit(), NAMES)
    if depth <= 0:
        return leaf
    sub = expressions(depth - 1)
    return st.one_of(
        leaf,
        st.tuples(sub, st.sampled_from(BINOPS), sub).map(lambda t: f"({t[0]} {t[1]} {t[2]})"),
        st.tuples(st.sampled_from(["-", "!", "~", "++", ""]), sub).map(lambda t: t[0] + t[1]),
        st.tuples(sub, st.sampled_from(["x", "xy", "xyz", "wzyx", "rgba", "q", "x.y"]))
        .map(lambda t: f"{t[0]}.{t[1]}"),
        st.tuples(st.sampled_from(TYPES), st.lists(sub, min_size=1, max_size=4))
        .map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.tuples(st.sampled_from(INTRINSICS), st.lists(sub, min_size=0, max_size=3))
        .map(lambda t: f"{t[0]}({', '.join(t[1])})"),
        st.tuples(sub, sub, sub).map(lambda t: f"({t[0]} ? {t[1]} : {t[2]})"),
        st.tuples(st.sampled_from(TYPES), sub).map(lambda t: f"({t[0]}){t[1]}"),
        st.tuples(NAMES, sub).map(lambda t: f"{t[0]}[{t[1]}]"),
    )


def statements(depth: int = 1) -> st.SearchStrategy[str]:
    e = expressions(1)
    simple = st.one_of(
        st.tuples(st.sampled_from(TYPES), NAMES, e).map(lambda t: f"{t[0]} {t[1]} = {t[2]};"),
        st.tuples(NAMES, st.sampled_from(["=", "+=", "*=", "/=", "-="]), e)
        .map(lambda t: f"{t[0]} {t[1]} {t[2]};"),
        e.map(lambda x: f"return {x};"),
        st.sampled_from(["discard;", "break;", "continue;", "return;", ";", "clip(-1);"]),
    )
    if depth <= 0:
        return simple
    body = st.lists(statements(depth - 1), max_size=3).map(lambda xs: "{ " + " ".join(xs) + " }")
    return st.one_of(
        simple,
        st.tuples(e, body, st.one_of(st.just(""), body.map(lambda b: " else " + b)))
        .map(lambda t: f"if ({t[0]}) {t[1]}{t[2]}"),
        st.tuples(st.integers(-3, 2000), st.sampled_from(["<", "<=", "!=", ">"]),
                  st.integers(-3, 10**9), st.sampled_from(["i++", "i--", "i += 2"]), body)
        .map(lambda t: f"for (int i = {t[0]}; i {t[1]} {t[2]}; {t[3]}) {t[4]}"),
        st.tuples(e, body).map(lambda t: f"while ({t[0]}) {t[1]}"),
        st.tuples(st.sampled_from(["[unroll]", "[loop]", "[branch]", "[flatten]", ""]), body)
        .map(lambda t: f"{t[0]} do {t[1]} while (false);"),
    )


def _annotation() -> st.SearchStrategy[str]:
    return st.lists(st.tuples(st.sampled_from(["string", "float", "int", "float2", "bool"]),
                              st.sampled_from(["UIName", "UIMin", "Dimensions", "ResourceName",
                                               "Format", "Script", "ViewportRatio",
                                               "MipLevels", "Object", "Space"]),
                              st.one_of(_lit(), st.sampled_from(['"A8R8G8B8"', '"x.png"',
                                                                 '{-5, 0}', '{64, 64}',
                                                                 '"Pass=p0;"', '"../x.png"'])))
                    .map(lambda t: f"{t[0]} {t[1]} = {t[2]};"), max_size=3).map(
        lambda xs: f"< {' '.join(xs)} >" if xs else "")


def globals_() -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(st.sampled_from(["", "uniform ", "static ", "const ", "extern "]),
                  st.sampled_from(TYPES), NAMES, st.sampled_from(SEMANTICS), _annotation(),
                  st.one_of(st.just(""), expressions(1).map(lambda x: f" = {x}")))
        .map(lambda t: f"{t[0]}{t[1]} {t[2]}{' : ' + t[3] if t[3] else ''} {t[4]}{t[5]};"),
        st.tuples(st.sampled_from(["texture", "texture2D", "textureCUBE"]),
                  st.sampled_from(["T0", "D0", "T1"]),
                  st.sampled_from(["", " : RenderColorTarget", " : RenderDepthStencilTarget"]),
                  _annotation()).map(lambda t: f"{t[0]} {t[1]}{t[2]} {t[3]};"),
        st.tuples(st.sampled_from(["sampler2D", "sampler", "samplerCUBE"]),
                  st.sampled_from(["T0", "T1", "nope"]),
                  st.sampled_from(["Linear", "Point", "Bogus"]))
        .map(lambda t: f"sampler2D S0 = sampler_state {{ Texture = <{t[1]}>; "
                       f"MinFilter = {t[2]}; }};"),
        st.lists(st.tuples(st.sampled_from(TYPES), NAMES, st.sampled_from(SEMANTICS)),
                 min_size=1, max_size=3).map(
            lambda ms: "struct VSOut { " + " ".join(
                f"{t} {n}{' : ' + s if s else ''};" for t, n, s in ms) + " };"),
        st.just('float Script : STANDARDSGLOBAL < string ScriptClass = "object"; '
                'string ScriptOrder = "standard"; string Script = "Technique=t0;"; > = 0.8;'),
    )


def _function(name: str, ret: str, sem: str) -> st.SearchStrategy[str]:
    params = st.lists(st.tuples(st.sampled_from(["", "in ", "out ", "inout ", "uniform "]),
                                st.sampled_from(TYPES), NAMES, st.sampled_from(SEMANTICS)),
                      max_size=3).map(lambda ps: ", ".join(
                          f"{q}{t} {n}{' : ' + s if s else ''}" for q, t, n, s in ps))
    return st.tuples(params, st.lists(statements(), max_size=4), expressions(2)).map(
        lambda t: f"{ret} {name}({t[0]}) : {sem} {{ {' '.join(t[1])} return {t[2]}; }}")


def _technique() -> st.SearchStrategy[str]:
    script = st.lists(st.sampled_from(SCRIPT_CMDS), max_size=8).map(
        lambda cs: f'< string Script = "{";".join(cs)};"; >' if cs else "")
    pass_ = st.tuples(st.sampled_from(["p0", "p1", "p0"]), script,
                      st.sampled_from(PROFILES), st.sampled_from(PROFILES),
                      st.lists(st.sampled_from(STATES), max_size=3)).map(
        lambda t: f"pass {t[0]} {t[1]} {{ VertexShader = compile {t[2]} VS(); "
                  f"PixelShader = compile {t[3]} PS(); {' '.join(s + ';' for s in t[4])} }}")
    return st.tuples(st.sampled_from(["technique", "technique10"]),
                     st.sampled_from(["t0", "t1"]), script,
                     st.lists(pass_, min_size=1, max_size=3)).map(
        lambda t: f"{t[0]} {t[1]} {t[2]} {{ {' '.join(t[3])} }}")


def effects() -> st.SearchStrategy[str]:
    """Whole effects in the FX grammar's shapes (mostly well formed, often ill typed)."""
    return st.tuples(st.lists(globals_(), max_size=6),
                     _function("VS", "float4", "POSITION"), _function("PS", "float4", "COLOR0"),
                     st.lists(_technique(), min_size=1, max_size=2),
                     st.sampled_from(["", "#define N 4\n", "#pragma pack_matrix(row_major)\n",
                                      "#define F(x) (x)*(x)\n", "#if 1\n", "#include \"x.fxh\"\n"]),
                     ).map(lambda t: t[4] + "\n".join(t[0]) + "\n" + t[1] + "\n" + t[2] + "\n"
                           + "\n".join(t[3]) + "\n")


# ---- the mutators --------------------------------------------------------------------------

SPECIAL = [b"\0", b"\xff", b'"', b"'", b"{", b"}", b"(", b")", b"#", b"\\", b"\n", b"/*", b"*/",
           b"<", b">", b";", b"\r", b"\xef\xbb\xbf", b"\x1b", b"\xe2\x80\xae"]


def byte_mutants(files: list[tuple[str, str]]) -> st.SearchStrategy[tuple[str, bytes]]:
    """(path, bytes): a corpus file with a few byte-level edits."""
    def mutate(args: tuple[int, list[tuple[int, int, int, int]]]) -> tuple[str, bytes]:
        k, edits = args
        path, text = files[k % len(files)]
        data = bytearray(text.encode("utf-8", "surrogateescape"))
        for op, pos, arg, arg2 in edits:
            n = max(1, len(data))
            pos %= n
            if op == 0:                                   # flip a bit
                if data:
                    data[pos] ^= 1 << (arg % 8)
            elif op == 1:                                 # delete a range
                del data[pos:pos + 1 + arg % 16]
            elif op == 2:                                 # insert a special byte string
                data[pos:pos] = SPECIAL[arg % len(SPECIAL)]
            elif op == 3:                                 # duplicate a range
                seg = data[pos:pos + 1 + arg % 64]
                data[pos:pos] = seg * (1 + arg2 % 4)
            else:                                         # overwrite with a random byte
                if data:
                    data[pos] = arg % 256
        return path, bytes(data)
    edit = st.tuples(st.integers(0, 4), st.integers(0, 2**20), st.integers(0, 255),
                     st.integers(0, 255))
    return st.tuples(st.integers(0, 10**6), st.lists(edit, min_size=1, max_size=8)).map(mutate)


def token_mutants(files: list[tuple[str, str]]) -> st.SearchStrategy[tuple[str, str]]:
    """(path, text): a corpus file with a few token-level edits."""
    from fxc.front.preprocess import lex
    lexed = [(p, [t.text for t in lex(text, p)]) for p, text in files]
    vocab = sorted({t for _, toks in lexed for t in toks} | {"#define", "#include", "#if",
                                                             "#endif", "technique", "pass",
                                                             "sampler_state", "compile"})

    def mutate(args: tuple[int, list[tuple[int, int, int]]]) -> tuple[str, str]:
        k, edits = args
        path, toks = lexed[k % len(lexed)]
        toks = list(toks)
        for op, pos, arg in edits:
            if not toks:
                break
            pos %= len(toks)
            if op == 0:
                del toks[pos]
            elif op == 1:
                toks.insert(pos, toks[arg % len(toks)])
            elif op == 2:
                j = arg % len(toks)
                toks[pos], toks[j] = toks[j], toks[pos]
            else:
                toks[pos] = vocab[arg % len(vocab)]
        return path, " ".join(t if t != "\n" else "\n" for t in toks)
    edit = st.tuples(st.integers(0, 3), st.integers(0, 2**20), st.integers(0, 2**20))
    return st.tuples(st.integers(0, 10**6), st.lists(edit, min_size=1, max_size=6)).map(mutate)


# ---- the targets and the oracle ------------------------------------------------------------

@dataclass
class Stats:
    inputs: int = 0
    by_target: dict[str, int] = field(default_factory=dict)
    defects: dict[str, str] = field(default_factory=dict)     # signature -> reproducer file


class Defect(Exception):
    """Something other than FxcError escaped a target (or a diagnostic is malformed)."""

    def __init__(self, target: str, exc: BaseException | None, detail: str = "") -> None:
        self.target = target
        self.exc = exc
        tb = traceback.extract_tb(exc.__traceback__) if exc is not None else []
        where = next((f"{pathlib.Path(f.filename).name}:{f.lineno}" for f in reversed(tb)
                      if "/fxc/" in f.filename), "?")
        self.signature = f"{target}:{type(exc).__name__ if exc else 'diagnostic'}@{where}"
        super().__init__(f"{self.signature}: {exc!r} {detail}".strip())


class _Host:
    """A ScriptHost that records nothing and answers 2 for every parameter."""

    def __getattr__(self, name: str) -> Callable[..., Any]:
        return lambda *a, **k: 2 if name == "param_value" else None


def _check_diags(target: str, diags: Any) -> None:
    from fxc.diagnostics import CODES
    for d in diags.items:
        if d.code not in CODES:
            raise Defect(target, None, f"diagnostic code {d.code} is not in the table")
    try:
        diags.render("caret")
        diags.render("json")
    except Exception as e:   # noqa: BLE001 - rendering must never fail
        raise Defect(target, e) from e


def run_all(text: str, path: str, stats: Stats, *, tools: bool = False) -> None:
    """Run ``text`` (as if read from ``path``) through every target; raise ``Defect`` on the
    first thing that is not a clean FxcError."""
    from fxc import api
    from fxc.diagnostics import FxcError
    from fxc.effect.model import Effect
    from fxc.limits import Limits
    from fxc.runtime.errors import Warnings
    from fxc.runtime.script import Interpreter
    stats.inputs += 1
    # Small limits: the fuzzer looks for crashes, not for slow inputs inside the limits.
    limits = Limits(expansion_steps=20_000, expansion_tokens=40_000, script_passes=200,
                    script_commands=2_000)

    def step(target: str, fn: Callable[[], Any]) -> Any:
        stats.by_target[target] = stats.by_target.get(target, 0) + 1
        try:
            return fn()
        except FxcError as e:
            _check_diags(target, e.diagnostics)
            return None
        except RecursionError as e:
            raise Defect(target, e) from e
        except Exception as e:  # noqa: BLE001 - the oracle
            raise Defect(target, e) from e

    comp = step("front end", lambda: api.front_end(text, path=path, limits=limits))
    if comp is None:
        return
    effect: Effect | None = step("effect model", lambda: api.build(comp))
    if effect is None or comp.diagnostics.has_errors:
        _check_diags("effect model", comp.diagnostics)
        return
    # Short runs (make test) lower for glsl330 only; long runs for every GLSL flavour and,
    # with the tools present, every external back end.
    targets = ["glsl330"] + (["glsl450", "essl300"] if LONG else []) \
        + (["spirv", "wgsl", "msl"] if tools else [])
    for tech in effect.techniques[:2]:
        for p in tech.passes[:2]:
            if p.has_asm:
                continue
            for target in targets:
                if target in ("glsl330", "glsl450", "essl300"):
                    step(f"lower+{target}", lambda: effect.compile(tech.name, p.name, target))
                else:
                    from fxc.api import emit_target
                    from fxc.diagnostics import Diagnostics
                    d = Diagnostics(source_map=comp.diagnostics.source_map)
                    step(f"back end {target}",
                         lambda: emit_target(comp, tech.name, p.name, target, d))
        step("script", lambda: Interpreter(effect, tech, _Host(), Warnings(),
                                           limits=limits).run())
    _check_diags("all", comp.diagnostics)


def save(text: str | bytes, defect: Defect) -> pathlib.Path:
    """Write a reproducer (and its signature beside it) under tests/fuzz/reproducers/."""
    data = text.encode("utf-8", "surrogateescape") if isinstance(text, str) else text
    REPRODUCERS.mkdir(exist_ok=True)
    name = hashlib.sha1(data).hexdigest()[:12]
    p = REPRODUCERS / f"{name}.fx"
    p.write_bytes(data)
    (REPRODUCERS / f"{name}.txt").write_text(f"{defect.signature}\n{defect}\n")
    return p


def reproducers() -> list[pathlib.Path]:
    return sorted(REPRODUCERS.glob("*.fx")) if REPRODUCERS.is_dir() else []


def as_text(data: bytes) -> str:
    """Bytes as the CLI reads a file (UTF-8, undecodable bytes kept as surrogates)."""
    return data.decode("utf-8", "surrogateescape")


def tools_present() -> bool:
    from fxc.back.tools.locate import find_tool
    return all(find_tool(t) for t in ("glslangValidator", "spirv-val", "naga", "spirv-cross"))


LONG = os.environ.get("FXC_FUZZ_LONG") == "1"
