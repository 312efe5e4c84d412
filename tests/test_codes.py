"""The diagnostic-code catalogue (STYLE.md 8: every error code has at least one test).

Three kinds of test:
- catalogue: every code literal the sources raise is in ``fxc.diagnostics.CODES`` (after
  importing every module, since several extend the table at import) with a description, each
  code is defined once, and no table entry is dead (defined but raised nowhere);
- coverage: every code the sources raise is named by at least one test or fixture under tests/
  (this file counts only through its ``test_*`` functions, never through its catalogue lists);
- one test per code no other test exercised: each triggers the code through the public API or
  the CLI and checks the code, the location and the key words of the message (full rendered
  text where the diagnostic is deterministic).

A "use" is a string constant that is exactly a code (``"E0101"``) anywhere in fxc/ (runtime included),
except the keys of the dict literals that define the table (``CODES = {...}`` and
``CODES.update({...})``). A code named only in a docstring or comment is not a use.
Fixtures: tests/codes/*.fx. Render sizes are tiny (16x16) and images 8-bit: tolerance 0.006.
"""
from __future__ import annotations

import ast
import functools
import importlib
import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import fxc
from fxc import cli
from fxc.diagnostics import CODES, FxcError, Severity

import needs
from fxc.effect.model import Location, Parameter, Pass, Sampler, Texture

ROOT = Path(__file__).resolve().parent.parent
TESTS = ROOT / "tests"
FIX = TESTS / "codes"
CODE = re.compile(r"[EW]\d{4}")
TOL = 0.006

# Codes defined in the table that no source raises yet, each with why (reported to the lead).
# The catalogue test fails when this list is wrong either way, so it cannot go stale.
KNOWN_DEAD: dict[str, str] = {}


# ---------------------------------------------------------------------------------------------
# Scanning the sources


def _source_files() -> list[Path]:
    return sorted(p for p in (ROOT / "fxc").rglob("*.py")
                  if "__pycache__" not in p.parts)


def _is_table(node: ast.AST, parent: ast.AST | None) -> bool:
    """``CODES = {...}``, ``CODES: dict = {...}`` or ``<...>CODES.update({...})``."""
    def codes_name(n: ast.AST) -> bool:
        return (isinstance(n, ast.Name) and n.id.endswith("CODES")) or \
            (isinstance(n, ast.Attribute) and n.attr.endswith("CODES"))
    if isinstance(parent, ast.Assign):
        return any(codes_name(t) for t in parent.targets)
    if isinstance(parent, ast.AnnAssign):
        return codes_name(parent.target)
    if isinstance(parent, ast.Call) and isinstance(parent.func, ast.Attribute):
        return parent.func.attr == "update" and codes_name(parent.func.value)
    return False


@functools.cache      # the sources do not change during a test run
def scan_sources() -> tuple[dict[str, list[str]], dict[str, list[str]]]:
    """(definitions, uses): code -> ['file:line', ...]."""
    defs: dict[str, list[str]] = {}
    uses: dict[str, list[str]] = {}
    for path in _source_files():
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        parents = {id(c): n for n in ast.walk(tree) for c in ast.iter_child_nodes(n)}
        table_keys = {id(k) for n in ast.walk(tree)
                      if isinstance(n, ast.Dict) and _is_table(n, parents.get(id(n)))
                      for k in n.keys if k is not None}
        rel = path.relative_to(ROOT)
        for n in ast.walk(tree):
            if isinstance(n, ast.Constant) and isinstance(n.value, str) and CODE.fullmatch(n.value):
                where = defs if id(n) in table_keys else uses
                where.setdefault(n.value, []).append(f"{rel}:{n.lineno}")
    return defs, uses


def import_everything() -> list[str]:
    """Import every module of fxc (fxc.runtime included): each may extend CODES."""
    names = []
    for info in pkgutil.walk_packages(fxc.__path__, "fxc."):
        if info.name.endswith("__main__"):
            continue
        importlib.import_module(info.name)
        names.append(info.name)
    return names


def test_every_module_is_imported_and_scanned():
    names = import_everything()
    # The walk reaches the nested packages and the runtime (a regression guard on the walk).
    for must in ("fxc.sema.check", "fxc.ir.lower", "fxc.analysis.numerics", "fxc.back.glsl.writer",
                 "fxc.runtime.render", "fxc.runtime.script", "fxc.back.tools"):
        assert any(n == must or n.startswith(must + ".") for n in names), must
    scanned = {str(p.relative_to(ROOT)) for p in _source_files()}
    assert "fxc/runtime/context.py" in scanned and "fxc/front/preprocess.py" in scanned


def test_every_used_code_is_in_the_table_with_a_description():
    import_everything()
    _defs, uses = scan_sources()
    assert len(uses) > 100, "the scan found too few codes: is it still reading the sources?"
    missing = {c: w for c, w in uses.items() if c not in CODES}
    assert not missing, f"codes raised but not in diagnostics.CODES: {missing}"
    blank = [c for c in uses if not CODES[c].strip()]
    assert not blank, f"codes without a description: {blank}"


def test_the_table_is_well_formed_and_each_code_defined_once():
    import_everything()
    defs, _uses = scan_sources()
    assert all(CODE.fullmatch(c) for c in CODES), [c for c in CODES if not CODE.fullmatch(c)]
    twice = {c: w for c, w in defs.items() if len(w) > 1}
    assert not twice, f"codes defined in more than one table (the later update wins): {twice}"
    assert set(defs) == set(CODES), "the scan of the tables and the imported table disagree: " \
        f"{sorted(set(defs) ^ set(CODES))}"


def test_no_dead_codes():
    import_everything()
    _defs, uses = scan_sources()
    dead = sorted(set(CODES) - set(uses))
    assert dead == sorted(KNOWN_DEAD), (
        f"defined in CODES but raised by no source: {dead}; KNOWN_DEAD lists {sorted(KNOWN_DEAD)}"
        " (remove a code from KNOWN_DEAD once it is raised, or the table entry if it never will)")


# ---------------------------------------------------------------------------------------------
# Coverage: every code raised is named by a test or a fixture


def _codes_in_tests(source: str) -> set[str]:
    """Codes named inside the ``test_*`` functions of a test module's source (their
    decorators included); module-level lists such as KNOWN_DEAD do not count."""
    tree = ast.parse(source)
    found: set[str] = set()
    for fn in tree.body:
        if isinstance(fn, ast.FunctionDef) and fn.name.startswith("test_"):
            for n in ast.walk(fn):
                if isinstance(n, ast.Constant) and isinstance(n.value, str):
                    found.update(CODE.findall(n.value))
    return found


def codes_named_by_tests() -> set[str]:
    found = _codes_in_tests(Path(__file__).read_text(encoding="utf-8"))
    me = Path(__file__).resolve()
    for p in TESTS.rglob("*"):
        if not p.is_file() or "__pycache__" in p.parts or p.resolve() == me:
            continue
        try:
            text = p.read_text(encoding="utf-8", errors="ignore")
        except OSError:
            continue
        found.update(re.findall(r"(?<![A-Za-z0-9])[EW]\d{4}(?!\d)", text))
    return found


def test_every_raised_code_is_named_by_a_test_or_fixture():
    _defs, uses = scan_sources()
    named = codes_named_by_tests()
    untested = {c: w for c, w in sorted(uses.items()) if c not in named}
    assert not untested, f"codes no test or fixture under tests/ names (STYLE.md 8): {untested}"


def test_coverage_ignores_this_files_catalogue_lists():
    a, b = "E" + "0998", "W" + "0999"     # built here so that this test names neither
    src = (f"LISTED = {{'{a}': 'dead'}}\n"
           f"@pytest.mark.parametrize('c', ['{b}'])\n"
           f"def test_x(c):\n    assert c\n")
    assert _codes_in_tests(src) == {b}


# ---------------------------------------------------------------------------------------------
# Compile-time codes


def _check(capsys, path: Path) -> tuple[int, str]:
    rc = cli.main(["check", str(path)])
    return rc, capsys.readouterr().err


def test_W0105_extra_tokens_after_a_directive(capsys):
    path = FIX / "extra_tokens.fx"
    rc, err = _check(capsys, path)
    assert rc == 0    # a warning: tokens ignored, the effect still checks
    assert err == (f"{path}:3:13: warning[W0105]: extra tokens at end of #ifdef directive\n"
                   " 3 | #ifdef FAST junk\n"
                   "   |             ^\n"
                   f"{path}:4:8: warning[W0105]: extra tokens at end of #endif directive\n"
                   " 4 | #endif FAST\n"
                   "   |        ^\n")


def test_E0425_void_variable(capsys):
    path = FIX / "void_var.fx"
    rc, err = _check(capsys, path)
    assert rc == 1
    assert err == (f"{path}:4:10: error[E0425]: 'v': void variables not allowed\n"
                   " 4 |     void v;\n"
                   "   |          ^\n")


def test_E0425_void_struct_member():
    with pytest.raises(FxcError) as e:
        fxc.load(str(FIX / "void_member.fx"))
    d = e.value.diagnostics.errors[0]
    assert (d.code, d.origin.line, d.origin.col) == ("E0425", 5, 5)
    assert d.message == "'b': void struct members not allowed"


def test_E0561_accuracy_of_a_pass_without_pixel_shader(capsys):
    rc = cli.main(["accuracy", str(FIX / "runtime_codes.fx"), "-t", "Fixed"])
    assert rc == 1
    # No source location: the pass exists, it just has nothing for the probe to run.
    assert capsys.readouterr().err == "fxc: error[E0561]: pass 'Fixed/P0' has no pixel shader\n"


# ---------------------------------------------------------------------------------------------
# Runtime codes


@pytest.fixture()
def rt():
    from fxc.runtime import Runtime
    return Runtime()   # fresh warnings; the GL context itself is shared per process


def _warnings(rt, code: str):
    return [d for d in rt.warnings.diagnostics.items if d.code == code]


def test_E0602_gpu_required_on_a_software_renderer(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    r = subprocess.run([sys.executable, "-m", "fxc", "render", str(FIX / "runtime_codes.fx"),
                        "-o", str(tmp_path / "o.png"), "--size", "16x16", "--gpu"],
                       capture_output=True, text=True, timeout=120, env=env, cwd=ROOT)
    if r.returncode == 0:
        pytest.skip("this machine has a hardware OpenGL renderer: --gpu is satisfied")
    if "E0601" in r.stderr:
        needs.missing("no OpenGL context at all on this machine")
    assert r.returncode == 1, r.stderr
    assert r.stderr.startswith("fxc: error[E0602]: --gpu: no hardware OpenGL renderer found "
                               "(only '"), r.stderr
    assert "run without --gpu" in r.stderr
    assert not (tmp_path / "o.png").exists()


def test_W0605_skipped_technique_and_W0604_ignored_render_state(rt):
    path = str(FIX / "runtime_codes.fx")
    fx = rt.load(path)
    run = fx.technique()            # STANDARDSGLOBAL "Technique=Fixed:Good;"
    assert run.name == "Good"
    (w,) = _warnings(rt, "W0605")
    assert (w.severity, w.origin.file, w.origin.line, w.origin.col) == \
        (Severity.WARNING, path, 9, 22)
    assert w.message == "technique 'Fixed' skipped: pass 'P0' has no vertex or pixel shader"

    img = run.render(size=(16, 16))
    (w,) = _warnings(rt, "W0604")
    assert (w.origin.file, w.origin.line, w.origin.col) == (path, 34, 9)
    assert w.message == "render state 'LastPixel' is not supported: ignored"
    # Ignored, not fatal: the pass still draws its constant colour over the sphere's centre.
    assert img[8, 8] == pytest.approx([0.25, 0.5, 0.75, 1.0], abs=TOL)


def test_W0604_unsupported_sampler_address_mode(rt, tmp_path):
    from fxc.runtime import testing as T
    from fxc.runtime.textures import write_image
    tex = str(tmp_path / "red.png")
    write_image(tex, np.full((2, 2, 4), (1, 0, 0, 1), np.float32))
    eff = T.fake_effect(
        parameters=[Parameter("ProbeUV", "float2", initial=[1.25, 0.25])],
        textures=[Texture("Tex", "texture")],
        samplers=[Sampler("Samp", "sampler2D", texture="Tex", states={"AddressU": "SPIRAL"})],
        techniques=[T.technique("Main", [T.pass_("p", "Draw=Buffer;")])],
        programs={("Main", "p"): T.uv_probe_program("Main", "p")})
    img = rt.load(eff, textures={"Tex": tex}).technique("Main").render(
        size=(4, 4), format="A32B32G32R32F")
    (w,) = _warnings(rt, "W0604")
    assert w.message == "sampler AddressU=SPIRAL not supported: using WRAP"
    assert img[1, 1] == pytest.approx([1, 0, 0, 1], abs=TOL)   # WRAP of a uniform texture


def test_E0617_fixed_function_pass_cannot_run(capsys, tmp_path):
    path = FIX / "runtime_codes.fx"
    rc = cli.main(["render", str(path), "-o", str(tmp_path / "o.png"), "--size", "16x16",
                   "--technique", "Fixed"])
    assert rc == 1
    assert capsys.readouterr().err == (
        f"{path}:24:5: error[E0617]: pass 'Fixed/P0' has no vertex or pixel shader "
        "and sets no fixed-function state\n"
        " 24 |     pass P0\n"
        "    |     ^\n")
    assert not (tmp_path / "o.png").exists()


def _quad_effect(script: str):
    from fxc.runtime import testing as T
    return T.fake_effect(
        parameters=[Parameter("Color", "float4", initial=[1, 0, 0, 1])],
        techniques=[T.technique("Main", [T.pass_("p", "Draw=Buffer;")], script)],
        programs={("Main", "p"): T.solid_quad_program("Main", "p")})


@pytest.mark.parametrize("script,col,name", [
    # LoopByCount reads its count from a parameter (host.param_value) ...
    ("LoopByCount=Nope;Pass=p;LoopEnd;", 1, "Nope"),
    # ... and LoopGetIndex writes the index into one (host.set_param).
    ("LoopByCount=2;LoopGetIndex=Idx;Pass=p;LoopEnd;", 2, "Idx"),
])
def test_E0607_script_names_an_unknown_parameter(rt, script, col, name):
    # Only a hand-built Effect gets here: fxc.effect.sas rejects such a script at load (E0647).
    fx = rt.load(_quad_effect(script))
    with pytest.raises(FxcError) as e:
        fx.technique("Main").render(size=(4, 4))
    (d,) = e.value.diagnostics.errors
    assert (d.code, d.origin.file, d.origin.line, d.origin.col) == ("E0607", "test.fx", 1, col)
    assert d.message == f"no parameter '{name}'"


def test_E0607_control_the_same_script_with_the_parameter_runs(rt):
    fx = rt.load(_quad_effect("LoopByCount=2;LoopGetIndex=Idx;Pass=p;LoopEnd;"))
    fx.effect.parameters.append(Parameter("Idx", "float", initial=0.0))
    img = fx.technique("Main").render(size=(4, 4))
    assert img[2, 2] == pytest.approx([1, 0, 0, 1], abs=TOL)


def test_E0611_gl_driver_rejects_the_glsl(rt):
    from fxc.runtime import testing as T
    good = T.solid_quad_program("Main", "p")
    bad_fs = "#version 330 core\nlayout(location = 0) out vec4 o_color;\n" \
             "void main() { o_color = vec4(1.0) +* 2.0; }\n"
    prog = T.program("Main", "p", good.vertex.code, bad_fs,
                     uniforms=[("Color", "float4")], attributes=[("a_pos", "POSITION0", "float4")],
                     half_pixel=False)
    loc = Location("bad.fx", 7, 5)
    eff = T.fake_effect(
        techniques=[T.technique("Main", [Pass("p", script=T.cmds("Draw=Buffer;"), location=loc)])],
        programs={("Main", "p"): prog})
    with pytest.raises(FxcError) as e:
        rt.load(eff).technique("Main").render(size=(4, 4))
    (d,) = e.value.diagnostics.errors
    assert (d.code, d.origin.file, d.origin.line, d.origin.col) == ("E0611", "bad.fx", 7, 5)
    assert d.message.startswith("pass 'Main/p': the GL driver rejected the generated GLSL: ")
    assert "error" in d.message.lower()      # the driver's compile log is carried along
