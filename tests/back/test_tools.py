"""The external-tool wrappers: finding binaries, running them, mapping their errors to .fx lines.

Inputs are hand-written GLSL in tests/fx/tools/ (the shapes the glsl330/essl300/glsl450
targets emit), so these tests do not depend on the compiler's front end.
"""
from __future__ import annotations

import os
import pathlib
import re
import stat

import pytest

from fxc.diagnostics import Diagnostics
from fxc.program import StageSource
from fxc.back.tools import glslang, locate, naga, spirv, spirv_cross

HERE = pathlib.Path(__file__).parents[1] / "fx" / "tools"
FX = "effect.fx"
# An effect whose line 34 is the statement the emitted GLSL line 5 comes from.
FX_TEXT = "\n" * 33 + "    return foo * 2;\n"

# Each test names the tools it runs (@pytest.mark.tools, tests/conftest.py): naga gates only
# the WGSL tests, spirv-cross the MSL ones, spirv-tools the SPIR-V ones.


def stage(name: str, kind: str | None = None) -> StageSource:
    kind = kind or ("vertex" if name.endswith(".vert") else "fragment")
    return StageSource(kind, (HERE / name).read_text(), "main", "ps_3_0")


def bad_frag(line5: str = "    o = vec4(foo);") -> str:
    return "#version 330 core\nout vec4 o;\nuniform float k;\nvoid main() {\n" + line5 + "\n}\n"


def fake_tool(tmp_path: pathlib.Path, name: str, body: str) -> str:
    p = tmp_path / name
    p.write_text("#!/bin/sh\n" + body + "\n")
    p.chmod(p.stat().st_mode | stat.S_IEXEC)
    return str(p)


# --- locate ---------------------------------------------------------------------------------

def test_find_tool_on_path():
    path = locate.find_tool("glslangValidator")
    assert path is not None and os.path.isabs(path) and os.access(path, os.X_OK)


def test_missing_tool_gives_install_hint(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")    # no glslang in process either
    monkeypatch.setattr(locate, "EXTRA_DIRS", (str(tmp_path / "nothing"),))
    d = Diagnostics()
    assert locate.require_tool("naga", d) is None
    assert [x.code for x in d.items] == ["E0701"]
    assert "cargo install naga-cli" in d.items[0].message
    d = Diagnostics()
    assert spirv_cross.to_msl(b"\x03\x02\x23\x07", d) is None
    assert [x.code for x in d.items] == ["E0701"]
    assert "apt-get install spirv-cross" in d.items[0].message
    d = Diagnostics()
    assert glslang.validate(stage("gl330.frag"), d) is False
    assert d.items[0].code == "E0701" and "install glslang-tools" in d.items[0].message
    assert len(d.items) == 1


def test_cargo_bin_is_searched(monkeypatch, tmp_path):
    cargo = tmp_path / ".cargo" / "bin"
    cargo.mkdir(parents=True)
    fake = fake_tool(cargo, "naga", "exit 0")
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("FXC_NAGA", raising=False)
    assert locate.find_tool("naga") == fake


def test_env_override(monkeypatch, tmp_path):
    fake = fake_tool(tmp_path, "myglslang", "exit 0")
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", fake)
    assert locate.find_tool("glslangValidator") == fake
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(tmp_path / "absent"))
    assert locate.find_tool("glslangValidator") is None
    assert "FXC_GLSLANGVALIDATOR=" in locate.missing_message("glslangValidator")


def test_timeout_is_an_error_not_a_hang(monkeypatch, tmp_path):
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", fake_tool(tmp_path, "slow", "sleep 5"))
    d = Diagnostics()
    assert glslang.validate(stage("gl330.frag"), d, timeout=0.3) is False
    assert [x.code for x in d.items] == ["E0702"] and "timed out" in d.items[0].message


def test_silent_tool_failure_is_reported(monkeypatch, tmp_path):
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", fake_tool(tmp_path, "crash", "echo boom; exit 3"))
    d = Diagnostics()
    assert glslang.validate(stage("gl330.frag"), d) is False
    assert d.items[0].code == "E0703" and "exit 3" in d.items[0].message
    assert "boom" in d.items[0].message


# --- line mapping ---------------------------------------------------------------------------

@pytest.mark.parametrize("code", ["", "a", "a\n", "#version 330 core\nx;\n\n", "a\r\nb\n",
                                  "x // #line is not at the start\ny\n", "a\n\x0cb"])
def test_line_table_of_code_without_directives_is_the_code_line_for_line(code):
    text, table = glslang.line_table(code, {2: ("e.fx", "7")}, "main.fx")
    assert text == "\n".join(code.splitlines()) + "\n"
    assert table == {2: ("e.fx", 7)}


def test_line_table_directives():
    code = ('#version 330\n#line 10\na\nb\n#line 40 1\nc\n#line 7 "inc/x.fxh"\nd\n')
    text, table = glslang.line_table(code, {}, "main.fx", ["main.fx", "lib.fxh"])
    assert text.splitlines()[1] == "" and text.splitlines()[4] == ""   # directives blanked
    assert len(text.splitlines()) == len(code.splitlines())
    assert table == {3: ("main.fx", 10), 4: ("main.fx", 11), 6: ("lib.fxh", 40),
                     8: ("inc/x.fxh", 7)}
    assert 1 not in table   # generated code before any directive has no origin


def test_line_map_wins_over_directives():
    _, table = glslang.line_table("#line 5\na\nb\n", {3: ("other.fx", 99)}, "main.fx")
    assert table == {2: ("main.fx", 5), 3: ("other.fx", 99)}


@pytest.mark.tools("glslangValidator")
def test_error_maps_to_fx_line_via_line_map():
    s = StageSource("fragment", bad_frag(), "PS", "ps_3_0", line_map={5: (FX, 34)})
    d = Diagnostics(files={FX: FX_TEXT})
    assert glslang.validate(s, d, file=FX) is False
    assert [x.code for x in d.items] == ["E0703"]
    text = d.render()
    # The quoted identifier is found on the .fx line, so the caret points at it.
    assert text.splitlines()[0] == (
        "effect.fx:34:12: error[E0703]: glslang: 'foo' : undeclared identifier")
    assert " 34 |     return foo * 2;" in text
    assert "back-end error" in text and "fxc bug" in text and "`o = vec4(foo);`" in text


@pytest.mark.tools("glslangValidator")
def test_error_maps_to_fx_line_via_line_directive():
    code = bad_frag().replace("void main() {\n", "void main() {\n#line 34\n")
    d = Diagnostics()   # no file text: column 1
    assert glslang.validate(StageSource("fragment", code, "PS", "ps_3_0"), d, file=FX) is False
    assert d.render_one(d.items[0]).splitlines()[0] == (
        "effect.fx:34:1: error[E0703]: glslang: 'foo' : undeclared identifier")


@pytest.mark.tools("glslangValidator")
def test_unmapped_line_still_reports_emitted_code():
    d = Diagnostics()
    assert glslang.validate(StageSource("fragment", bad_frag(), "PS", "ps_3_0"), d) is False
    msg = d.items[0]
    assert msg.origin is None and "at line 5" in msg.notes[0][0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_compile_error_maps_too():
    # -V reports `ERROR: fragment.frag:N:` rather than `ERROR: 0:N:`.
    code = (HERE / "vk.frag").read_text().replace("* Tint;", "* Tnt;")
    n = next(i for i, ln in enumerate(code.splitlines(), 1) if "Tnt" in ln)
    s = StageSource("fragment", code, "PS", "ps_3_0", line_map={n: (FX, 34)})
    d = Diagnostics()
    assert glslang.compile_spirv(s, d, file=FX) is None
    assert str(d.items[0].origin) == "effect.fx:34:1"
    assert d.items[0].message == "glslang: 'Tnt' : undeclared identifier"


def test_parse_messages_drops_summary_lines():
    out = ("fragment.frag\nERROR: 0:4: 'foo' : undeclared identifier \n"
           "ERROR: 0:4: '' : compilation terminated \nERROR: 2 compilation errors.  No code "
           "generated.\n\nWARNING: 0:2: 'x' : something\nERROR: Linking fragment stage: bad\n")
    msgs = glslang.parse_messages(out)
    assert [(m.severity, m.line, m.text) for m in msgs] == [
        ("ERROR", 4, "'foo' : undeclared identifier"), ("WARNING", 2, "'x' : something"),
        ("ERROR", None, "Linking fragment stage: bad")]


def test_parse_messages_of_a_run_that_said_nothing_is_empty():
    # A successful SPIR-V run: the file names, then only disassembly (indented lines), which
    # is no message (and would not continue one).
    out = ("vertex.vert\nfragment.frag\n; SPIR-V\n; Version: 1.0\n"
           "               OpCapability Shader\n")
    assert glslang.parse_messages(out, ["vertex.vert", "fragment.frag"]) == []
    # ... while one message among those lines is found
    said = out.replace("fragment.frag\n", "fragment.frag\nWARNING: 0:3: 'x' : unused\n")
    assert [(m.file, m.line) for m in glslang.parse_messages(
        said, ["vertex.vert", "fragment.frag"])] == [("fragment.frag", 3)]


@pytest.mark.parametrize("text", [
    "", "\n", "no module\n", "; SPIR-V\n", "; SPIR-V", "log\n; SPIR-V\n; a\n  b\n; SPIR-V\n c",
    "log\n; SPIR-V\n x\n\n\n; SPIR-V\n y\n\n", "; SPIR-V x\n\n; SPIR-V y\n\n\n",
    "; SPIR-V\r\n a\r\n; SPIR-V\n\x0c b", "a; SPIR-V\n  ; SPIR-V\n; SPIR-Vz\n"])
def test_split_disassembly_splits_as_line_by_line(text):
    # the text-level split and the line-by-line one give the same module texts, wherever the
    # line breaks and the ``; SPIR-V`` lines are
    assert glslang._split_disassembly(text) == glslang._split_lines(text)


# --- glslang accepts our shapes -------------------------------------------------------------

@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("name,target", [("gl330.vert", "glsl330"), ("gl330.frag", "glsl330"),
                                         ("es300.frag", "essl300")])
def test_glslang_accepts_gl_and_es(name, target):
    d = Diagnostics()
    assert glslang.validate(stage(name), d, target=target), d.render()
    assert not d.items


@pytest.mark.tools("glslangValidator")
def test_es_rules_are_applied():
    # ES 300 has no default float precision in fragment shaders: glslang must say so.
    code = (HERE / "es300.frag").read_text().replace("precision highp float;\n", "")
    d = Diagnostics()
    assert not glslang.validate(StageSource("fragment", code, "PS", "ps_3_0"), d,
                                target="essl300")
    assert "precision" in d.items[0].message


# --- SPIR-V ---------------------------------------------------------------------------------

@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_valid_and_interface():
    d = Diagnostics()
    vs = glslang.compile_spirv(stage("vk.vert"), d)
    fs = glslang.compile_spirv(stage("vk.frag"), d)
    assert vs is not None and fs is not None, d.render()
    assert vs[:4] == b"\x03\x02\x23\x07"   # SPIR-V magic, little-endian
    assert spirv.validate(vs, d) and spirv.validate(fs, d)
    vi, fi = spirv.interface(vs), spirv.interface(fs)
    assert (vi.stage, vi.inputs, vi.outputs) == ("vertex", {0: "vec4", 1: "vec2"}, {0: "vec2"})
    assert (fi.stage, fi.inputs, fi.outputs) == ("fragment", {0: "vec2"}, {0: "vec4"})
    assert spirv.check_link(vs, fs, d) and not d.items
    assert "OpEntryPoint Fragment" in (spirv.disassemble(fs, d) or "")


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_link_mismatch_reported():
    d = Diagnostics()
    vs = glslang.compile_spirv(stage("vk.vert"), d)
    fs = glslang.compile_spirv(stage("vk_mismatch.frag"), d)
    assert vs and fs
    assert not spirv.check_link(vs, fs, d, what="Main/P0")
    assert [x.code for x in d.items] == ["E0706"]
    assert d.items[0].message == ("Main/P0: fragment input at location 0 (vec3) does not match "
                                  "the vertex stage, which writes vec2 there")


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_val_failure_reported():
    d = Diagnostics()
    fs = glslang.compile_spirv(stage("vk.frag"), d)
    assert fs is not None
    broken = fs[:12] + (5).to_bytes(4, "little") + fs[16:]   # id bound 5: far too small
    assert spirv.validate(broken, d, what="Main/P0 fragment") is False
    assert [x.code for x in d.items] == ["E0704"]
    assert d.items[0].message.startswith("spirv-val (Main/P0 fragment): line ")
    assert "ID bound" in d.items[0].message and "back-end error" in d.items[0].notes[0][0]


def test_interface_rejects_garbage():
    with pytest.raises(ValueError):
        spirv.interface(b"\0" * 24)


# --- naga -----------------------------------------------------------------------------------

def _vk_modules(d: Diagnostics) -> tuple[bytes, bytes]:
    """The SPIR-V of vk.frag and vk.vert (a block, a texture and a sampler; two inputs)."""
    fs = glslang.compile_spirv(stage("vk.frag"), d)
    vs = glslang.compile_spirv(stage("vk.vert"), d)
    assert fs and vs
    return fs, vs


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_naga_writes_wgsl():
    d = Diagnostics()
    fs, vs = _vk_modules(d)
    wgsl = naga.translate(fs, "wgsl", d)
    assert wgsl is not None, d.render()
    assert "@fragment" in wgsl and "textureSample(DiffuseTexture, DiffuseSampler" in wgsl
    vwgsl = naga.translate(vs, "wgsl", d)
    assert vwgsl is not None and "@vertex" in vwgsl and "@builtin(position)" in vwgsl
    assert not d.items


# --- spirv-cross ----------------------------------------------------------------------------

@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "spirv-cross")
def test_spirv_cross_writes_msl_with_the_spirv_bindings():
    d = Diagnostics()
    fs, vs = _vk_modules(d)
    frag = spirv_cross.to_msl(fs, d)
    vert = spirv_cross.to_msl(vs, d)
    assert frag is not None and vert is not None, d.render()
    assert not d.items
    # vk.frag: the block at binding 0, the texture at 1, the sampler at 2 (each in its own
    # Metal index space); vk.vert: its inputs at locations 0 and 1
    assert re.search(r"^fragment \S+ main0\(.*constant fxc_Globals& \w+ \[\[buffer\(0\)\]\], "
                     r"texture2d<float> DiffuseTexture \[\[texture\(1\)\]\], "
                     r"sampler DiffuseSampler \[\[sampler\(2\)\]\]", frag.text, re.M)
    assert "in_POSITION0 [[attribute(0)]]" in vert.text
    assert "in_TEXCOORD0 [[attribute(1)]]" in vert.text
    assert frag.function == vert.function == "main0"
    assert re.search(r"^vertex \S+ main0\(", vert.text, re.M)
    # y flipped at the end of the vertex function, as naga's SPIR-V front end did; z untouched
    body = vert.text[vert.text.index("vertex "):]
    assert "gl_Position.y = -(out.gl_Position.y);" in body and "gl_Position.z" not in body
    assert "[[user(fake" not in frag.text + vert.text


def test_metal_entry_function_read_from_the_declaration():
    text = ("vertex2fragment std_VS(thread const app2vertex& IN)\n{\n}\n"
            "vertex main0_out main0(main0_in in [[stage_in]])\n{\n}\n")
    assert spirv_cross.entry_function(text) == "main0"
    assert spirv_cross.entry_function("fragment void frag_main(float4 p [[position]])") == \
        "frag_main"
    assert spirv_cross.entry_function("vertex2fragment f(int a)\n") is None


@pytest.mark.tools("spirv-cross")
def test_spirv_cross_refusal_reported():
    d = Diagnostics()
    bad = b"\x03\x02\x23\x07" + b"\0" * 16          # a header and nothing else
    assert spirv_cross.to_msl(bad, d, what="Main/P0 fragment") is None
    assert [x.code for x in d.items] == ["E0705"]
    assert d.items[0].message.startswith("spirv-cross (Main/P0 fragment -> msl): ")
    assert "back-end error" in d.items[0].notes[0][0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_naga_refusal_reported():
    d = Diagnostics()
    spv = glslang.compile_spirv(stage("combined.frag"), d)
    assert spv is not None and spirv.validate(spv, d)   # valid SPIR-V...
    assert naga.translate(spv, "wgsl", d, what="Main/P0 fragment") is None   # ...naga refuses
    assert [x.code for x in d.items] == ["E0705"]
    assert d.items[0].message.startswith("naga (Main/P0 fragment -> wgsl): ")


# --- several stages in one glslang run --------------------------------------------------------

@pytest.mark.tools("glslangValidator")
def test_two_stages_one_run_errors_attributed_per_stage():
    vs_code = (HERE / "gl330.vert").read_text().replace("in_TEXCOORD0;\n    gl_Position",
                                                          "in_TEXCORD0;\n    gl_Position")
    n_vs = next(i for i, ln in enumerate(vs_code.splitlines(), 1) if "in_TEXCORD0;" in ln)
    vs = StageSource("vertex", vs_code, "VS", "vs_2_0", line_map={n_vs: ("effect.fx", 12)})
    fs = StageSource("fragment", bad_frag(), "PS", "ps_2_0", line_map={5: (FX, 34)})
    d = Diagnostics()
    assert glslang.validate_stages([vs, fs], d, file=FX) is False
    got = [(str(x.origin), x.message) for x in d.items]
    # glslang adds a follow-on error on the vertex line; the first and last are the causes.
    assert got[0] == ("effect.fx:12:1", "glslang: 'in_TEXCORD0' : undeclared identifier")
    assert got[-1] == ("effect.fx:34:1", "glslang: 'foo' : undeclared identifier")
    assert "vertex shader" in d.items[0].notes[0][0]
    assert "fragment shader" in d.items[-1].notes[0][0]


@pytest.mark.tools("glslangValidator")
def test_gl_link_mismatch_reported():
    fs_code = (HERE / "gl330.frag").read_text().replace("in vec2 v_TEXCOORD0;",
                                                        "in vec3 v_TEXCOORD0;").replace(
        "v_TEXCOORD0)", "v_TEXCOORD0.xy)")
    d = Diagnostics()
    ok = glslang.validate_stages(
        [stage("gl330.vert"), StageSource("fragment", fs_code, "PS", "ps_2_0")], d)
    assert ok is False and [x.code for x in d.items] == ["E0703"]
    msg = d.items[0].message
    assert msg.startswith("glslang: Linking vertex and fragment stages: Types must match:")
    assert '" vec2 v_TEXCOORD0"' in msg and '" vec3 v_TEXCOORD0"' in msg


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_stages_in_one_run():
    d = Diagnostics()
    mods = glslang.compile_spirv_stages([stage("vk.vert"), stage("vk.frag")], d)
    assert mods is not None and sorted(mods) == ["fragment", "vertex"], d.render()
    assert spirv.interface(mods["vertex"]).stage == "vertex"
    assert spirv.interface(mods["fragment"]).stage == "fragment"


def test_successful_runs_are_remembered_failures_are_not(tmp_path):
    from fxc.back.tools import process
    log = tmp_path / "calls"
    ok = fake_tool(tmp_path, "ok", f'echo run >> "{log}"; cp in.txt out.txt')
    bad = fake_tool(tmp_path, "bad", f'echo run >> "{log}"; echo nope; exit 1')
    process.clear_memo()
    d = Diagnostics()
    runs = [process.run_tool(ok, [], d, inputs={"in.txt": "A"}, outputs=("out.txt",))
            for _ in range(3)]
    assert all(r is not None and r.outputs == {"out.txt": b"A"} for r in runs)
    assert log.read_text().count("run") == 1               # one process for three calls
    r = process.run_tool(ok, [], d, inputs={"in.txt": "B"}, outputs=("out.txt",))
    assert r is not None and r.outputs == {"out.txt": b"B"}  # other input, other run
    assert log.read_text().count("run") == 2
    for _ in range(2):
        r = process.run_tool(bad, [], d)
        assert r is not None and r.returncode == 1 and "nope" in r.stdout
    assert log.read_text().count("run") == 4                # failures run every time
    process.clear_memo()
    process.run_tool(ok, [], d, inputs={"in.txt": "A"}, outputs=("out.txt",))
    assert log.read_text().count("run") == 5
    assert not d.items


@pytest.mark.tools("glslangValidator")
def test_warnings_only_on_request():
    code = ("#version 330 core\n#extension GL_fxc_nothing : warn\nout vec4 o;\n"
            "void main() { o = vec4(1); }\n")
    s = StageSource("fragment", code, "PS", "ps_2_0", line_map={2: (FX, 7)})
    d = Diagnostics()
    assert glslang.validate_stages([s], d, file=FX) and not d.items
    assert glslang.validate_stages([s], d, file=FX, warnings=True)   # a warning is no failure
    assert [(x.code, str(x.origin)) for x in d.items] == [("W0703", "effect.fx:7:1")]
    assert d.items[0].message == ("glslang: '#extension' : extension not supported: "
                                  "GL_fxc_nothing")


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_naga_wgsl_round_trip_check():
    d = Diagnostics()
    assert naga.validate_wgsl("@fragment fn main() -> @location(0) vec4<f32> "
                              "{ return vec4<f32>(1.0); }\n", d) and not d.items
    assert not naga.validate_wgsl("@fragment fn main() -> @location(0) vec4<f32> "
                                  "{ return nope; }\n", d, what="T/P fragment")
    assert [x.code for x in d.items] == ["E0705"]
    assert d.items[0].message.startswith("naga (WGSL of T/P fragment): ")
    assert "nope" in d.items[0].message


# --- SPIR-V from GLSL 4.50 compiled as 4.40 (glslang._as_440) --------------------------------

def _spy_runs(monkeypatch) -> list[str]:
    """The #version line of each glslang -V run compile_spirv_checked makes."""
    runs: list[str] = []
    real = glslang._run_spirv

    def spy(stages, *a, **k):
        runs.append(stages[0].code.splitlines()[0])
        return real(stages, *a, **k)
    monkeypatch.setattr(glslang, "_run_spirv", spy)
    return runs


def _checked(code: str, d: Diagnostics):
    s = StageSource("fragment", code, "main", "ps_3_0", {11: (FX, 34)})
    d.files[FX] = FX_TEXT
    return glslang.compile_spirv_checked([s], d, file=FX, what="Main/P0")


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_plain_450_code_is_compiled_once_as_440(monkeypatch):
    runs = _spy_runs(monkeypatch)
    d = Diagnostics()
    got = _checked((HERE / "vk.frag").read_text(), d)
    assert got is not None and not d.items, d.render()
    assert runs == ["#version 440"]
    assert "OpSource GLSL 440" in got["fragment"][1]
    assert spirv.interface(got["fragment"][0]).inputs == {0: "vec2"}


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_450_only_functions_are_compiled_as_written(monkeypatch):
    runs = _spy_runs(monkeypatch)
    code = (HERE / "vk.frag").read_text().replace("* Tint;",
                                                  "* Tint + float(gl_HelperInvocation);")
    d = Diagnostics()
    got = _checked(code, d)
    assert got is not None and not d.items, d.render()
    assert runs == ["#version 450"]                     # named: 4.40 not even tried
    assert "OpSource GLSL 450" in got["fragment"][1]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_derivative_control_is_compiled_as_440_with_its_extension(monkeypatch):
    # fxc's ddx/ddy are dFdxCoarse/dFdyCoarse in 4.50 (fxc.sema.intrinsic_glsl): 4.40 has them
    # through GL_ARB_derivative_control, and the module has the same instructions.
    runs = _spy_runs(monkeypatch)
    code = (HERE / "vk.frag").read_text().replace(
        "* Tint;", "* Tint + dFdxCoarse(v_TEXCOORD0).x + dFdyFine(v_TEXCOORD0).y;")
    d = Diagnostics()
    got = _checked(code, d)
    assert got is not None and not d.items, d.render()
    assert runs == ["#version 440"]
    dis = got["fragment"][1]
    assert 'OpSourceExtension "GL_ARB_derivative_control"' in dis
    assert "OpCapability DerivativeControl" in dis
    assert "OpDPdxCoarse" in dis and "OpDPdyFine" in dis


@pytest.mark.parametrize("use,as_440", [
    ("textureSamples(t)", False), ("imageSamples(i)", False), ("gl_CullDistance[0]", False),
    ("gl_CullDistanceIn", False), ("gl_HelperInvocation", False),
    ("memoryBarrierByRegion()", False), ("mySamples + gl_Position.x", True),
    ("ddx_Fine + CoarseGrain", True), ("dFdxFine(x)", True), ("fwidthCoarse(x)", True)])
def test_450_only_names_keep_the_code_450(use, as_440):
    # a name GLSL 4.40 lacks keeps the code as written; other words that merely contain
    # parts of such names (or of the derivative-control functions) do not
    code = f"#version 450\nvoid main() {{ float x = {use}; }}\n"
    got = glslang._as_440([StageSource("fragment", code, "main", "ps_3_0")])
    assert (got is not None) == as_440
    if got is not None:
        ext = "#extension GL_ARB_derivative_control" in got[0].code
        assert ext == ("dFdxFine" in use or "fwidthCoarse" in use)


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_what_440_refuses_is_compiled_again_as_450(monkeypatch):
    # mix() of booleans is GLSL 4.50 (no name gives it away): 4.40 fails, 4.50 compiles it
    runs = _spy_runs(monkeypatch)
    code = (HERE / "vk.frag").read_text().replace(
        "* Tint;", "* Tint;\n    bvec2 b = mix(bvec2(true), bvec2(false), bvec2(true, false));"
        "\n    if (b.x) out_COLOR0.x = 0.0;")
    d = Diagnostics()
    got = _checked(code, d)
    assert got is not None and not d.items, d.render()
    assert runs == ["#version 440", "#version 450"]
    assert "OpSource GLSL 450" in got["fragment"][1]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_an_error_is_reported_once_at_the_fx_line_from_the_450_run(monkeypatch):
    runs = _spy_runs(monkeypatch)
    code = (HERE / "vk.frag").read_text().splitlines()
    assert code[10].startswith("    out_COLOR0 =")
    code[10] = "    out_COLOR0 = vec4(foo);"          # emitted line 11 -> effect.fx:34
    d = Diagnostics()
    assert _checked("\n".join(code) + "\n", d) is None
    assert runs == ["#version 440", "#version 450"]
    errs = [x for x in d.items if x.code == "E0703"]
    assert len(errs) == 1 and "'foo' : undeclared identifier" in errs[0].message
    assert (errs[0].origin.file, errs[0].origin.line) == (FX, 34)
    assert "(spirv)" in errs[0].notes[0][0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis")
def test_spirv_of_d3d_derivatives_is_vulkan_1_0(tmp_path):
    # ddx/ddy/ddx_fine/ddy_fine through the whole spirv target: DPdxCoarse/DPdyCoarse (the
    # coarse forms, fxc.sema.intrinsic_glsl) and DPdxFine/DPdyFine need the DerivativeControl
    # capability, which Vulkan 1.0 has; the module validates for vulkan1.0.
    import subprocess
    from fxc import cli
    fx = HERE.parent / "reference" / "deriv.fx"
    assert cli.main(["compile", str(fx), "-t", "Main", "-D", "MODE=2", "-T", "spirv", "-o",
                     str(tmp_path), "-q", "--no-cache"]) == 0
    spv = tmp_path / "Main.P.frag.spv"
    dis = subprocess.run(["spirv-dis", str(spv)], capture_output=True, text=True, check=True)
    for op in ("OpCapability DerivativeControl", "OpDPdxCoarse", "OpDPdyCoarse", "OpDPdxFine",
               "OpDPdyFine"):
        assert op in dis.stdout, op
    val = subprocess.run(["spirv-val", "--target-env", "vulkan1.0", str(spv)],
                         capture_output=True, text=True)
    assert val.returncode == 0, val.stderr
