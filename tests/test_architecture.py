"""The pipeline's one direction (DESIGN.md, STYLE.md rule 1), asserted on the import graph.

The graph has one node per module of the ``fxc`` package and an edge for every import of
another fxc module, imports inside functions included (a cycle hidden in a function is still a
cycle); imports under ``if TYPE_CHECKING:`` are annotations only and are not edges. Rules:
- no cycles between modules;
- each folder imports only the layers before it in the pipeline (LAYERS below);
- the runtime consumes only the contracts (effect model, program, diagnostics, source) and the
  public facade ``fxc.api``; the back ends never import the front end.
"""
from __future__ import annotations

import ast
import re
import pathlib

ROOT = pathlib.Path(__file__).resolve().parents[1]
PKG = ROOT / "fxc"

# What each layer may import, besides itself. The order is the pipeline's; "contracts" are the
# plain-data modules every stage shares (and fxc.lazy, the on-first-use import every layer may
# use, fxc.sealed, the checksummed-file layout of fxc's own cache files, fxc.codecache,
# whose ``regex`` keeps the modules' compiled patterns, and fxc.reads, where each loader of a
# user's file notes it for a depfile).
CONTRACTS = {"fxc", "fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.plain", "fxc.program",
             "fxc.effect", "fxc.effect.model", "fxc.lazy", "fxc.sealed", "fxc.codecache",
             "fxc.reads"}
LAYERS: dict[str, set[str]] = {
    "fxc.front": {"fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.lazy", "fxc.sealed",
                  "fxc.codecache", "fxc.reads", "fxc.warning_pragma"},
    "fxc.sema": {"fxc.source", "fxc.diagnostics", "fxc.limits", "fxc.lazy", "fxc.sealed",
                 "fxc.codecache", "fxc.front"},
    "fxc.effect": CONTRACTS | {"fxc.front", "fxc.sema"},
    "fxc.ir": CONTRACTS | {"fxc.front", "fxc.sema", "fxc.effect"},
    "fxc.back": CONTRACTS | {"fxc.sema", "fxc.front.ast", "fxc.ir"},
    "fxc.runtime": CONTRACTS | {"fxc.api"},
    # the analyses run lowered stages (fxc/ir) and, on a GPU, the writer's programs through
    # the runtime; the conformance runner draws with all of them
    "fxc.analysis": CONTRACTS | {"fxc.api", "fxc.front", "fxc.sema", "fxc.ir", "fxc.back",
                                 "fxc.runtime"},
    "fxc.conformance": CONTRACTS | {"fxc.api", "fxc.back", "fxc.runtime", "fxc.analysis"},
}
FRONT_END = {"fxc.front.preprocess", "fxc.front.parse", "fxc.front.typenames", "fxc.front.lexer",
             "fxc.front.lalr", "fxc.front.ast_builder", "fxc.front.syntax_errors"}


def module_name(path: pathlib.Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def modules() -> dict[str, pathlib.Path]:
    return {module_name(p): p for p in sorted(PKG.rglob("*.py")) if "__pycache__" not in p.parts}


def imports_of(path: pathlib.Path, known: set[str]) -> set[str]:
    """Every fxc module ``path`` imports, anywhere in its body; ``from a import b`` counts as
    ``a.b`` when that is a module, else as ``a``."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out: set[str] = set()
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = {id(n) for b in ast.walk(tree) if isinstance(b, ast.If)
                   and isinstance(b.test, ast.Name) and b.test.id == "TYPE_CHECKING"
                   for s in b.body for n in ast.walk(s)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            subs = {f"{mod}.{a.name}" for a in node.names} & known
            out.update(subs or {mod})
    return {m for m in out if m in known and m != name}


def graph() -> dict[str, set[str]]:
    mods = modules()
    return {m: imports_of(p, set(mods)) for m, p in mods.items()}


def cycles(g: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(g[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(g):
        if v not in index:
            visit(v)
    return out


def layer_of(mod: str) -> str | None:
    return next((l for l in LAYERS if mod == l or mod.startswith(l + ".")), None)


def allowed(mod: str, target: str) -> bool:
    layer = layer_of(mod)
    if layer is None or layer_of(target) == layer:
        return True
    # a package's __init__ re-export counts as its layer's contract (fxc.effect -> model);
    # the root package "fxc" is a contract by itself only, not everything below it (with
    # ``startswith("fxc.")`` every import passed: the rule checked nothing past fxc.sema)
    return any(target == a or (a != "fxc" and target.startswith(a + "."))
               for a in LAYERS[layer])


def test_the_graph_sees_in_function_imports():
    g = graph()
    assert "fxc.back.glsl.program" in g["fxc.api"], "api imports the back end inside a function"
    assert len(g) > 40


def test_no_import_cycles():
    found = cycles(graph())
    assert not found, "import cycles: " + "; ".join(" <-> ".join(c) for c in found)


def test_each_layer_imports_only_the_layers_before_it():
    bad = [f"{m} imports {t}" for m, ts in graph().items() for t in sorted(ts) if not allowed(m, t)]
    assert not bad, "\n".join(bad)


def test_the_layer_rule_can_fail():
    # each layer's rule refuses a module of a later layer (the root contract "fxc" must not
    # open every fxc.* import, as it once did)
    later = {"fxc.front": "fxc.sema.check", "fxc.sema": "fxc.effect.build",
             "fxc.effect": "fxc.ir.lower", "fxc.ir": "fxc.back.glsl.writer",
             "fxc.back": "fxc.api", "fxc.runtime": "fxc.sema.symbols",
             "fxc.analysis": "fxc.conformance.runner", "fxc.conformance": "fxc.cli.compile"}
    assert set(later) == set(LAYERS)
    assert [l for l, t in later.items() if allowed(l + ".m", t)] == []
    assert allowed("fxc.runtime.m", "fxc.effect.model") and allowed("fxc.back.m", "fxc")


def test_back_ends_do_not_import_the_front_end():
    g = graph()
    bad = {m: g[m] & FRONT_END for m in g if m.startswith("fxc.back") and g[m] & FRONT_END}
    assert not bad, bad


def test_a_cycle_is_found():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


# --------------------------------------------------------------------------------------------
# The stage IR holds no target names (issue 8): fxc/ir keeps source identities (symbols, HLSL
# names, semantics, roles); the GLSL back end's namer spells them.

NAMING_SOURCE = """
struct input { float4 c : COLOR0; };
float4 a_tint;
float4 level;
sampler2D s[2];
Texture2D tex;
SamplerState smp;

float4 fract(float4 x) { return x * 2; }
float f(float x) { return x; }
float f(float2 x) { return x.x; }
float counter() { static float n = 0; n += 1; return n; }
float4 global_level() { return level; }

float4 vs(float4 p : POSITION0) : POSITION0 { return p; }
float4 ps(input i, uniform float4 level) : COLOR0
{
    a_tint += 1;
    return fract(i.c) * a_tint * f(1.0) * f(float2(2, 3)) * counter() * level
        * global_level() + tex2D(s[1], float2(0, 0));
}
float4 ps4(float4 c : COLOR0) : SV_Target { return tex.Sample(smp, c.xy); }
technique T { pass P { VertexShader = compile vs_3_0 vs(); PixelShader = compile ps_3_0 ps(); } }
technique T4 { pass P { VertexShader = compile vs_4_0 vs(); PixelShader = compile ps_4_0 ps4(); } }
"""


def _ir_strings(obj: object, out: set[str], seen: set[int]) -> None:
    """Every string held by the IR's own records (fxc.ir.stage dataclasses and the containers
    in them); the checker's symbols, types, constants and the AST they point at are source."""
    import dataclasses
    if isinstance(obj, str):
        out.add(obj)
        return
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, dict):
        for k, v in obj.items():
            _ir_strings(k, out, seen)
            _ir_strings(v, out, seen)
    elif isinstance(obj, (list, tuple, set, frozenset)):
        for v in obj:
            _ir_strings(v, out, seen)
    elif dataclasses.is_dataclass(obj) and type(obj).__module__ == "fxc.ir.stage":
        for f in dataclasses.fields(obj):
            _ir_strings(getattr(obj, f.name), out, seen)


def test_the_stage_ir_holds_no_target_names():
    from fxc import api
    from fxc.back.glsl import namer as N
    from fxc.diagnostics import Diagnostics
    from fxc.ir.lower import lower_pass_stages
    comp = api.load(NAMING_SOURCE)._compilation
    source_words = set(re.findall(r"[A-Za-z_]\w*", NAMING_SOURCE))
    spelled: set[str] = set()
    held: set[str] = set()
    for tech in ("T", "T4"):
        for ir in lower_pass_stages(comp, tech, "P", Diagnostics()).stages:
            _ir_strings(ir, held, set())
            for separate in (False, True):          # GLSL 330 / ES 300, and GLSL 450
                names = N.name_stage(ir, separate)
                spelled |= {*names.symbols.values(), *names.specs.values(),
                            *names.written.values(), *names.elements.values()}
            spelled |= {N.struct_name(st.name) for st in ir.structs}
            spelled |= {N.sampler_name(b) for b in ir.samplers}
            spelled |= {N.io_name(v, 330) for v in ir.inputs + ir.outputs}
    target_only = spelled - source_words
    # the namer respells every kind of name this source has (so the check below can fail)
    assert {"fract_fx", "f_o0", "f_o1", "counter_n_s", "fxc_w_a_tint_fx", "a_tint_fx",
            "input_fx", "level_p", "s_1", "tex_smp", "sampler2D(s_1_t, s_1_s)",
            "v_COLOR0", "o_COLOR0"} <= target_only
    assert not held & target_only, f"GLSL spellings in the stage IR: {sorted(held & target_only)}"
    # and what the IR does hold is the source's own names
    assert {"s[1]", "tex", "smp", "COLOR0"} <= held


def test_the_ir_does_not_import_the_back_ends():
    g = graph()
    bad = {m: sorted(t for t in ts if t.startswith("fxc.back"))
           for m, ts in g.items() if m.startswith("fxc.ir") and
           any(t.startswith("fxc.back") for t in ts)}
    assert not bad, bad


# --------------------------------------------------------------------------------------------
# A writer reads the IR and never changes it (issue 8: a target decision such as a texture
# unit or a varying location lives in the back end, so one IR can feed several writers).

def _ir_fingerprint(obj: object, seen: dict[int, int] | None = None) -> object:
    """A comparable picture of everything the IR's own records hold: values of plain fields,
    the identity of each source object they point at (symbols, types, AST nodes), and the
    shape of every list and dict (a writer that appends, replaces or sets a field shows)."""
    import dataclasses
    seen = {} if seen is None else seen
    if obj is None or isinstance(obj, (str, int, float, bool)):
        return obj
    if id(obj) in seen:
        return ("ref", seen[id(obj)])
    if isinstance(obj, dict):
        seen[id(obj)] = len(seen)
        return ("dict", [(_ir_fingerprint(k, seen), _ir_fingerprint(v, seen))
                         for k, v in obj.items()])
    if isinstance(obj, (list, tuple)):
        seen[id(obj)] = len(seen)
        return (type(obj).__name__, [_ir_fingerprint(v, seen) for v in obj])
    if dataclasses.is_dataclass(obj) and type(obj).__module__ == "fxc.ir.stage":
        seen[id(obj)] = len(seen)
        return (type(obj).__name__, [(f.name, _ir_fingerprint(getattr(obj, f.name), seen))
                                     for f in dataclasses.fields(obj)])
    return ("source", type(obj).__name__, id(obj))


UNITS_SOURCE = NAMING_SOURCE + """
sampler2D a;
sampler2D b;
float4 vs_b(float4 p : POSITION0, out float4 t : TEXCOORD0) : POSITION0
{ t = tex2Dlod(b, p); return p; }
float4 ps_ab(float4 t : TEXCOORD0, float4 n : NORMAL0) : COLOR0
{ return tex2D(a, t.xy) + tex2D(b, n.xy); }
technique Units { pass P { VertexShader = compile vs_3_0 vs_b(); PixelShader = compile ps_3_0 ps_ab(); } }
"""


def test_writing_a_program_leaves_its_ir_unchanged():
    from fxc import api
    from fxc.back.glsl.program import write_program
    from fxc.diagnostics import Diagnostics
    from fxc.ir.lower import lower_pass_stages
    comp = api.load(UNITS_SOURCE)._compilation
    # Units: the pixel stage's second sampler gets unit 1 and its varyings locations 0 and
    # 20, numbers the back end gives and the IR does not hold.
    for tech in ("Units", "T", "T4"):
        lp = lower_pass_stages(comp, tech, "P", Diagnostics())
        assert any(ir.samplers for ir in lp.stages) and any(ir.inputs for ir in lp.stages)
        before = [_ir_fingerprint(ir) for ir in lp.stages]
        for target in ("glsl330", "glsl450", "essl300"):
            for probe in (False, True):
                d = Diagnostics()
                prog, _block = write_program(comp, tech, "P", target, lp.stages, d,
                                             lp.half_pixel, probe, lp.source_maps)
                assert not d.has_errors and prog.fragment is not None and prog.samplers
                if tech == "Units":
                    assert [(x.name, x.unit) for x in prog.samplers] == [("b", 0), ("a", 1)]
                assert [_ir_fingerprint(ir) for ir in lp.stages] == before, \
                    f"writing {tech} for {target} changed its stage IR"
    # the picture sees a field a writer might set
    lp = lower_pass_stages(comp, "Units", "P", Diagnostics())
    before = [_ir_fingerprint(ir) for ir in lp.stages]
    b = lp.stages[-1].samplers[0]
    b.shadow = not b.shadow
    assert _ir_fingerprint(lp.stages[-1]) != before[-1]


# --------------------------------------------------------------------------------------------
# The analysis spells no GLSL name (issue 8): what it binds on a GPU (uniforms, samplers, the
# accuracy probe's textures, its vertex stage) comes from the program and its reflection,
# which the back end's namer and writer made; a naming convention repeated here would drift.

GLSL_SPELLING = re.compile(r"\b[avo]_(?:[A-Z]\w*|\{\})|\bfxc_probe_|\bgl_[A-Z]\w*|#version"
                           r"|\btexelFetch\b|\blayout\s*\(|\b[iu]?vec[234]\b|\bsampler[123]D\b")


def glsl_spellings(path: pathlib.Path, root: pathlib.Path = ROOT) -> list[str]:
    """Each string (docstrings aside: prose may name a convention) or f-string of ``path``
    that spells a GLSL identifier or GLSL text; an f-string's fields read as ``{}``, so
    ``f"v_{semantic}"`` is caught."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr)
            and isinstance(n.body[0].value, ast.Constant)}
    parts = {id(v) for n in ast.walk(tree) if isinstance(n, ast.JoinedStr) for v in n.values}
    out = []
    for n in ast.walk(tree):
        if isinstance(n, ast.JoinedStr):
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in n.values)
        elif isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in docs \
                and id(n) not in parts:
            text = n.value
        else:
            continue
        out += [f"{path.relative_to(root)}:{n.lineno}: {m.group(0)!r}"
                for m in GLSL_SPELLING.finditer(text)]
    return out


def test_the_analysis_spells_no_glsl_name(tmp_path):
    bad = [s for p in sorted((PKG / "analysis").rglob("*.py")) for s in glsl_spellings(p)]
    assert not bad, "GLSL spelled in fxc/analysis:\n" + "\n".join(bad)
    # the check finds what it looks for
    planted = tmp_path / "planted.py"
    planted.write_text('def f(sem):\n    """v_TEXCOORD0 in prose is fine."""\n'
                       '    return f"v_{sem}", "#version 330 core", "o_COLOR0"\n')
    assert sorted(s.split(": ", 1)[1] for s in glsl_spellings(planted, tmp_path)) == \
        ["'#version'", "'o_COLOR0'", "'v_{}'"]


def test_the_conformance_runner_uses_the_runtime_public_api_only():
    # fxc.runtime's __all__ is its public API (runtime/__init__.py); a name there that is a
    # module (gl) may be imported as one, everything else through the package itself.
    init = ast.parse((PKG / "runtime" / "__init__.py").read_text(encoding="utf-8"))
    public = next(ast.literal_eval(n.value) for n in init.body if isinstance(n, ast.Assign)
                  and any(isinstance(t, ast.Name) and t.id == "__all__" for t in n.targets))
    allowed_mods = {"fxc.runtime"} | {f"fxc.runtime.{n}" for n in public}
    g = graph()
    used = {m: sorted(t for t in ts if layer_of(t) == "fxc.runtime")
            for m, ts in g.items() if m.startswith("fxc.conformance")}
    assert any(used.values()), "the runner draws through the runtime"
    bad = {m: [t for t in ts if t not in allowed_mods] for m, ts in used.items()}
    assert not any(bad.values()), f"runtime internals imported: {bad}"


# The float64 interpreter runs the stage IR (issue 8): what a stage is (its interface and
# the conversions at it, the functions it reaches and their copies, its arguments) is decided
# once, by lowering (fxc/ir), and both the GLSL writer and fxc/analysis read that record. So
# no analysis module may reach for the pieces lowering decides with: the interface flattening
# (fxc.sema.semantics), reachability (fxc.sema.reach) or lowering's own builders.
LOWERING_DECIDES = {"fxc.sema.semantics", "fxc.sema.reach", "fxc.ir.interface",
                    "fxc.ir.builder", "fxc.sema.objects"}


def test_the_analysis_derives_no_stage_fact_lowering_decides():
    g = graph()
    bad = sorted(f"{m} imports {t}" for m, ts in g.items() if m.startswith("fxc.analysis")
                 for t in ts & LOWERING_DECIDES)
    assert not bad, "\n".join(bad)
    # and what it runs is a lowered stage: Interpreter.run's first argument is a StageIR
    import inspect
    from fxc.analysis.interp import Interpreter
    first = list(inspect.signature(Interpreter.run).parameters.values())[1]
    assert first.annotation in ("StageIR", "fxc.ir.stage.StageIR"), first


# --------------------------------------------------------------------------------------------
# Files of one concern (issue 8, STYLE.md): about 800 lines at most; a module past
# MAX_LINES is several concerns and must be split. fxc/front/ast_nodes.py is generated from
# ast.cfg (tests/front/test_ast_gen.py keeps it current), one short class per node.
MAX_LINES = 800
GENERATED = {"fxc/front/ast_nodes.py"}


def long_modules(pkg: pathlib.Path, limit: int = MAX_LINES) -> dict[str, int]:
    out = {}
    for p in sorted(pkg.rglob("*.py")):
        rel = p.relative_to(pkg.parent).as_posix()
        if "__pycache__" in p.parts or rel in GENERATED:
            continue
        n = p.read_text(encoding="utf-8").count("\n")
        if n > limit:
            out[rel] = n
    return out


def test_no_module_is_several_files_long(tmp_path):
    assert long_modules(PKG) == {}
    (tmp_path / "fxc" / "front").mkdir(parents=True)
    (tmp_path / "fxc" / "big.py").write_text("x = 1\n" * (MAX_LINES + 1))
    (tmp_path / "fxc" / "front" / "ast_nodes.py").write_text("x = 1\n" * (MAX_LINES + 1))
    assert long_modules(tmp_path / "fxc") == {"fxc/big.py": MAX_LINES + 1}
