"""glslang in process (fxc/back/tools/glslang_lib.py) against the glslangValidator process it
stands in for: the same SPIR-V bytes, disassemblies and located diagnostics, no process; and
the same for the OpenGL / ES checks of the glsl330 and essl300 targets (``-l``, and one stage
without it).

Each comparison runs the two back ends on the same emitted GLSL: in process (the library that
``make setup`` builds, which must be there: a missing library fails under CI=1, like a missing
tool) and as a process (``FXC_GLSLANG_LIB=none``). Under CI the subprocess side needs
glslangValidator, spirv-val and spirv-dis as usual.
"""
from __future__ import annotations

import ctypes
import functools
import pathlib

import pytest

from fxc.diagnostics import Diagnostics
from fxc.program import StageSource
from fxc.back.tools import glslang, glslang_lib, locate, process, spirv

ROOT = pathlib.Path(__file__).resolve().parents[2]
HERE = ROOT / "tests" / "fx" / "tools"
FX = "effect.fx"
FX_TEXT = "\n" * 33 + "    return foo * 2;\n"
BOTH = pytest.mark.tools("libfxcglslang", "glslangValidator", "spirv-val", "spirv-dis")


def _subprocess(monkeypatch: pytest.MonkeyPatch, on: bool) -> None:
    """Run glslangValidator (on) or glslang in process (off) from now on."""
    if on:
        monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")
    else:
        monkeypatch.delenv(locate.GLSLANG_LIB_ENV, raising=False)
    monkeypatch.delenv("FXC_GLSLANGVALIDATOR", raising=False)
    process.clear_memo()


def _both(monkeypatch: pytest.MonkeyPatch, fn):  # type: ignore[no-untyped-def]
    """(fn() in process, fn() through glslangValidator), the process launches counted."""
    _subprocess(monkeypatch, False)
    before = process.LAUNCHES.get("glslangValidator", 0)
    inproc = fn()
    assert process.LAUNCHES.get("glslangValidator", 0) == before     # not one process
    _subprocess(monkeypatch, True)
    sub = fn()
    assert process.LAUNCHES.get("glslangValidator", 0) > before      # it did run the tool
    _subprocess(monkeypatch, False)
    return inproc, sub


# --- every sample pass: the same modules and texts -------------------------------------------

@functools.lru_cache(maxsize=None)
def _gl(sample: str, target: str) -> list[tuple[str, list[StageSource], str, list[str]]]:
    """(technique/pass, its GLSL stages for ``target``, effect path, files) of each pass."""
    import fxc.api as api
    effect = api.load(ROOT / "samples" / sample)
    comp = effect._compilation
    sm = comp.diagnostics.source_map
    files = list(sm.files) if sm is not None else []
    out = []
    for t in effect.techniques:
        for p in t.passes:
            if p.has_asm:
                continue
            prog = api.compile_pass(comp, t.name, p.name, target)
            stages = [s for s in (prog.vertex, prog.fragment) if s is not None]
            out.append((f"{t.name}/{p.name}", stages, comp.path, files))
    return out


SAMPLES = sorted(p.name for p in (ROOT / "samples").glob("*.fx"))


@BOTH
@pytest.mark.parametrize("sample", SAMPLES)
def test_every_sample_pass_gives_the_same_spirv_in_process(sample, monkeypatch):
    passes = _gl(sample, "glsl450")
    assert passes, sample

    def compile_all() -> list[object]:
        got = []
        for what, stages, file, files in passes:
            d = Diagnostics()
            # the spirv target's call (as 4.40 where that holds), then the code as written
            # (4.50), validated and disassembled, and the bare -V of compile_spirv_stages
            checked = glslang.compile_spirv_checked(stages, d, file=file, files=files,
                                                    what=what)
            as_written = glslang._run_spirv(
                stages, ["-V", "--target-env", "vulkan1.0", "--spirv-val", "--spirv-dis"], d,
                file=file, files=files, outputs=("vert.spv", "frag.spv"), timeout=60,
                what=what)
            bare = glslang.compile_spirv_stages(stages, d, file=file, files=files)
            assert not d.items, d.render()
            got.append((checked, as_written, bare))
        return got

    inproc, sub = _both(monkeypatch, compile_all)
    for (what, stages, _, _), a, b in zip(passes, inproc, sub):
        assert a == b, f"{sample} {what}: in-process SPIR-V differs from glslangValidator's"
        checked, as_written, _ = a
        assert checked is not None and set(checked) == {s.stage for s in stages}
        ok, (text, modules) = as_written
        assert ok and text.count("; SPIR-V") == len(stages)
        assert "OpSource GLSL 450" in text
        for st in stages:
            assert spirv.interface(checked[st.stage][0]).stage == st.stage


@BOTH
@pytest.mark.parametrize("names", [("vk.vert",), ("vk.frag",), ("vk.vert", "vk.frag"),
                                   ("vk.vert", "vk_mismatch.frag"), ("combined.frag",)])
def test_hand_written_stages_give_the_same_spirv(names, monkeypatch):
    stages = [StageSource("vertex" if n.endswith(".vert") else "fragment",
                          (HERE / n).read_text(), "main", "ps_3_0") for n in names]

    def run() -> object:
        d = Diagnostics()
        got = glslang.compile_spirv_checked(stages, d, what="T/P")
        return got, d.render()

    inproc, sub = _both(monkeypatch, run)
    assert inproc == sub and inproc[0] is not None


# --- errors: the same located diagnostics ----------------------------------------------------

def _broken(line11: str) -> StageSource:
    code = (HERE / "vk.frag").read_text().splitlines()
    assert code[10].startswith("    out_COLOR0 =")
    code[10] = line11
    return StageSource("fragment", "\n".join(code) + "\n", "main", "ps_3_0", {11: (FX, 34)})


@BOTH
@pytest.mark.parametrize("line11", ["    out_COLOR0 = vec4(foo);",
                                    "    out_COLOR0 = vec4(1.0) +;",
                                    "    out_COLOR0 = texture(DiffuseTexture, v_TEXCOORD0);"])
def test_a_compile_error_is_the_same_located_diagnostic(line11, monkeypatch):
    vs = StageSource("vertex", (HERE / "vk.vert").read_text(), "main", "vs_3_0")

    def run() -> str:
        d = Diagnostics(files={FX: FX_TEXT})
        assert glslang.compile_spirv_checked([vs, _broken(line11)], d, file=FX,
                                             what="Main/P0") is None
        assert d.errors and all(x.code == "E0703" for x in d.errors)
        return d.render()

    inproc, sub = _both(monkeypatch, run)
    assert inproc == sub
    assert "effect.fx:34:" in inproc.splitlines()[0]
    assert "Traceback" not in inproc


@BOTH
def test_the_quoted_identifier_gets_its_column_in_process(monkeypatch):
    _subprocess(monkeypatch, False)
    d = Diagnostics(files={FX: FX_TEXT})
    assert glslang.compile_spirv_checked([_broken("    out_COLOR0 = vec4(foo);")], d,
                                         file=FX) is None
    assert d.render().splitlines()[0] == (
        "effect.fx:34:12: error[E0703]: glslang: 'foo' : undeclared identifier")


# --- the validator: invalid SPIR-V is E0704 on both roads ------------------------------------

def _vk_frag() -> tuple[glslang_lib.Library, ctypes.Array[ctypes.c_uint32]]:
    """The library, and tests/fx/tools/vk.frag compiled by it: SPIR-V words to validate (and
    to break in place)."""
    lib = glslang_lib.load()
    assert lib is not None
    run = lib.compile_vulkan({"fragment.frag": (HERE / "vk.frag").read_text()},
                             validate=True, disassemble=False)
    words = run.outputs["frag.spv"]
    return lib, (ctypes.c_uint32 * (len(words) // 4)).from_buffer_copy(words)


@pytest.mark.tools("libfxcglslang")
def test_validator_lines_are_glslangs(monkeypatch):
    lib, arr = _vk_frag()
    assert lib._validate(arr) == []
    arr[3] = 5                                       # id bound 5: far too small
    got = lib._validate(arr)
    assert got[0] == "error: SPIRV-Tools Validation Errors"
    assert got[1].startswith("error: ") and "ID" in got[1] and "bound" in got[1]


@pytest.mark.tools("libfxcglslang", "spirv-val")
def test_validator_names_ids_as_spirv_val_does_and_only_builds_names_for_a_message(
        monkeypatch, tmp_path):
    # _validate checks without SPIRV-Tools' friendly names first (a second parse of the
    # module); a message is worded with them, as spirv-val's (and glslangValidator's) is.
    import subprocess
    lib, arr = _vk_frag()
    calls: list[bool] = []
    real = glslang_lib.Library._validate_once

    def counted(self, words, *, friendly):  # type: ignore[no-untyped-def]
        calls.append(friendly)
        return real(self, words, friendly=friendly)
    monkeypatch.setattr(glslang_lib.Library, "_validate_once", counted)
    assert lib._validate(arr) == [] and calls == [False]        # valid: one pass, no names
    load = next(i for i in range(5, len(arr)) if arr[i] == (4 << 16) | 61)   # 1st OpLoad
    arr[load + 1] = arr[load + 3] + 2       # its result type: the sampler's type, not the image's
    calls.clear()
    got = lib._validate(arr)
    assert calls == [False, True]
    spv = tmp_path / "bad.spv"
    spv.write_bytes(bytes(arr))
    cli = subprocess.run(["spirv-val", "--target-env", "vulkan1.0", str(spv)],
                         capture_output=True, text=True)
    want = cli.stderr.split(": ", 2)[2].rstrip("\n")    # without "error: line N: "
    assert cli.returncode != 0 and "[%DiffuseTexture]" in want
    assert got == ["error: SPIRV-Tools Validation Errors", f"error: {want}\n"]
    assert "[%DiffuseTexture]" not in (real(lib, arr, friendly=False) or "")


@pytest.mark.tools("libfxcglslang")
def test_invalid_spirv_in_process_is_e0704(monkeypatch):
    _subprocess(monkeypatch, False)
    real = glslang_lib.Library._generate

    def corrupt(self, program, stage, out):  # type: ignore[no-untyped-def]
        words = real(self, program, stage, out)
        words[3] = 5
        return words
    monkeypatch.setattr(glslang_lib.Library, "_generate", corrupt)
    d = Diagnostics()
    s = StageSource("fragment", (HERE / "vk.frag").read_text(), "main", "ps_3_0")
    assert glslang.compile_spirv_checked([s], d, what="Main/P0") is None
    assert [x.code for x in d.items] == ["E0704"]
    assert d.items[0].message.startswith("spirv-val (Main/P0): ")
    assert "bound" in d.items[0].message and "back-end error" in d.items[0].notes[0][0]


def test_validator_errors_fail_even_when_glslangvalidator_exits_0(monkeypatch, tmp_path):
    # glslangValidator 12 prints SPIRV-Tools' errors and exits 0 (only compile and link
    # errors set its status): the messages decide, on the process road too.
    fake = tmp_path / "glslangValidator"
    fake.write_text("#!/bin/sh\ntouch frag.spv\necho 'error: SPIRV-Tools Validation Errors'\n"
                    "echo 'error: Invalid SPIR-V: something'\nexit 0\n")
    fake.chmod(0o755)
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(fake))
    process.clear_memo()
    d = Diagnostics()
    s = StageSource("fragment", (HERE / "vk.frag").read_text(), "main", "ps_3_0")
    assert glslang.compile_spirv_checked([s], d, what="Main/P0") is None
    assert [(x.code, x.message) for x in d.items] == [
        ("E0704", "spirv-val (Main/P0): Invalid SPIR-V: something")]


# --- choosing the road -------------------------------------------------------------------------

def test_library_search_order(monkeypatch, tmp_path):
    import sys
    monkeypatch.delenv(locate.GLSLANG_LIB_ENV, raising=False)
    assert locate.glslang_lib_candidates() == [
        str(pathlib.Path(sys.prefix) / "lib" / "fxc" / "libfxcglslang.so")]
    lib = tmp_path / "mine.so"
    lib.write_bytes(b"")
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, str(lib))
    assert locate.find_glslang_lib() == str(lib)                  # the variable wins
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")
    assert locate.find_glslang_lib() is None                      # and can turn it off


def test_a_library_that_does_not_load_falls_back_to_the_process(monkeypatch, tmp_path):
    bad = tmp_path / "libfxcglslang.so"
    bad.write_bytes(b"not an ELF file")
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, str(bad))
    monkeypatch.delenv("FXC_GLSLANGVALIDATOR", raising=False)
    assert glslang_lib.load() is None and glslang.in_process() is None
    assert "does not load" in (glslang_lib.why_not() or "")
    assert "processes" in glslang.backend() and "does not load" in glslang.backend()


@pytest.mark.tools("libfxcglslang")
def test_the_library_exports_its_c_apis_and_links_nothing_it_does_not_call():
    """What makes the library cheap to load (Makefile's glslanglib): it exports the C APIs
    (fxc/back/tools/glslang_exports.map), every function glslang_lib calls among them, and
    none of glslang's and SPIRV-Tools' C++ functions (~3,200 of them, each looked up by the
    dynamic loader when they were exported); and it does not carry glslang's own disassembler
    tables (doc.cpp, 7.4 MB of bss built at every load), which linking libSPIRV.a whole did."""
    import shutil
    import subprocess

    import needs
    nm, size = shutil.which("nm"), shutil.which("size")
    if nm is None or size is None:
        needs.missing("nm and size (binutils, which make setup's g++ brings) not found")
    path = locate.find_glslang_lib()
    assert path is not None
    out = subprocess.run([nm, "-D", "--defined-only", path], capture_output=True, text=True,
                         check=True).stdout
    exported = {line.split()[-1] for line in out.splitlines() if line.split()[1:2] == ["T"]}
    wanted = set(glslang_lib._SIGNATURES) | {"fxc_glslang_shader_parse",
                                             "spvValidatorOptionsSetFriendlyNames"}
    assert wanted <= exported
    assert all(n.startswith(("glslang_", "spv", "fxc_")) for n in exported), \
        sorted(n for n in exported if not n.startswith(("glslang_", "spv", "fxc_")))[:5]
    sections = subprocess.run([size, "-A", path], capture_output=True, text=True,
                              check=True).stdout
    bss = next(int(line.split()[1]) for line in sections.splitlines()
               if line.startswith(".bss"))
    assert bss < 1 << 20, bss


@pytest.mark.tools("libfxcglslang")
def test_the_library_follows_the_variable_from_ask_to_ask(monkeypatch, tmp_path):
    """load() remembers its answer per value of $FXC_GLSLANG_LIB (glslang_lib._BY_VARIABLE),
    but each ask still follows the variable: "none" after a load turns it off, another path
    is that path's answer, and a relative path is looked for again from the current folder."""
    monkeypatch.delenv(locate.GLSLANG_LIB_ENV, raising=False)
    default, default_path = glslang_lib.load(), locate.find_glslang_lib()
    assert default is not None and default_path is not None
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")
    assert glslang_lib.load() is None
    bad = tmp_path / "bad.so"
    bad.write_bytes(b"not an ELF file")
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, str(bad))
    assert glslang_lib.load() is None
    here, elsewhere = tmp_path / "here", tmp_path / "elsewhere"
    here.mkdir()
    elsewhere.mkdir()
    (here / "rel.so").symlink_to(default_path)
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "rel.so")
    monkeypatch.chdir(here)
    assert glslang_lib.load() is not None
    monkeypatch.chdir(elsewhere)                   # no rel.so here: not the remembered one
    assert glslang_lib.load() is None
    monkeypatch.delenv(locate.GLSLANG_LIB_ENV)
    assert glslang_lib.load() is default


@pytest.mark.tools("libfxcglslang")
def test_a_named_glslangvalidator_is_the_one_that_runs(monkeypatch, tmp_path):
    monkeypatch.delenv(locate.GLSLANG_LIB_ENV, raising=False)
    assert glslang.in_process() is not None
    assert glslang.backend().startswith("glslang in process (")
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(tmp_path / "glslangValidator"))
    assert glslang.in_process() is None
    assert "FXC_GLSLANGVALIDATOR is set" in glslang.backend()


@pytest.mark.tools("libfxcglslang")
def test_spirv_compile_of_bloom_runs_no_glslang_process(monkeypatch, tmp_path):
    from fxc.cli import main
    _subprocess(monkeypatch, False)
    before = dict(process.LAUNCHES)
    out = tmp_path / "o"
    assert main(["compile", str(ROOT / "samples" / "bloom.fx"), "--all", "-T", "spirv",
                 "-o", str(out), "-q", "--no-cache"]) == 0
    assert process.LAUNCHES == before                   # no tool process of any kind
    spv = sorted(p.name for p in out.glob("*.spv"))
    assert len(spv) >= 6 and all((out / n).read_bytes()[:4] == b"\x03\x02\x23\x07" for n in spv)


@pytest.mark.tools("libfxcglslang")
def test_the_cache_key_changes_with_the_library(monkeypatch, tmp_path):
    import shutil
    from fxc.cache import tool_fingerprint
    monkeypatch.delenv(locate.GLSLANG_LIB_ENV, raising=False)
    real = locate.find_glslang_lib()
    assert real is not None
    here = tool_fingerprint(["libfxcglslang"])
    assert real in here
    copy = tmp_path / "libfxcglslang.so"
    shutil.copy(real, copy)
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, str(copy))
    assert tool_fingerprint(["libfxcglslang"]) not in (here, "libfxcglslang=none")
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")
    assert tool_fingerprint(["libfxcglslang"]) == "libfxcglslang=none"


@pytest.mark.tools("libfxcglslang")
def test_warmed_up_glslang_in_forked_workers_gives_the_same_files(monkeypatch, tmp_path):
    """-j 2 warms glslang up before forking (fxc/build/batch.py): the children inherit the
    library with its tables built and must write exactly what one process writes."""
    from fxc.cli import main
    _subprocess(monkeypatch, False)
    fx = [str(ROOT / "samples" / n) for n in ("bloom.fx", "blur.fx")]
    for jobs in ("1", "2"):
        assert main(["compile", *fx, "--all", "-T", "spirv", "-o", str(tmp_path / jobs),
                     "-q", "--no-cache", "-j", jobs]) == 0
    one = {p.relative_to(tmp_path / "1"): p.read_bytes() for p in (tmp_path / "1").rglob("*")
           if p.is_file()}
    two = {p.relative_to(tmp_path / "2"): p.read_bytes() for p in (tmp_path / "2").rglob("*")
           if p.is_file()}
    assert one == two and sum(str(k).endswith(".spv") for k in one) >= 8


@pytest.mark.tools("libfxcglslang")
def test_warm_up_builds_once_and_changes_nothing(monkeypatch):
    _subprocess(monkeypatch, False)
    lib = glslang_lib.load()
    assert lib is not None
    calls: list[dict[str, str]] = []
    real = glslang_lib.Library.compile_vulkan

    def spy(self, inputs, **k):  # type: ignore[no-untyped-def]
        calls.append(inputs)
        return real(self, inputs, **k)
    monkeypatch.setattr(glslang_lib.Library, "compile_vulkan", spy)
    monkeypatch.setattr(glslang_lib, "_WARM_STARTED", set())
    glslang_lib.warm_up(background=False)
    glslang_lib.warm_up(background=False)
    glslang_lib.warm_up()
    assert calls == [glslang_lib._WARM_INPUTS]               # once per process
    s = StageSource("fragment", (HERE / "vk.frag").read_text(), "main", "ps_3_0")
    d = Diagnostics()
    warm = glslang.compile_spirv_checked([s], d)
    process.clear_memo()
    monkeypatch.setenv(locate.GLSLANG_LIB_ENV, "none")
    cold = glslang.compile_spirv_checked([s], d)             # glslangValidator's, a process
    assert warm == cold and not d.items


# --- the OpenGL / ES checks (glsl330, essl300) in process --------------------------------------

GL = pytest.mark.tools("libfxcglslang", "glslangValidator")


@GL
@pytest.mark.parametrize("target", ["glsl330", "essl300"])
@pytest.mark.parametrize("sample", SAMPLES)
def test_every_sample_pass_passes_the_gl_check_in_process(sample, target, monkeypatch):
    passes = _gl(sample, target)
    assert passes, sample

    def check_all() -> list[object]:
        got = []
        for _, stages, file, files in passes:
            d = Diagnostics()
            linked = glslang.validate_stages(stages, d, target=target, file=file, files=files)
            alone = [glslang.validate(st, d, target=target, file=file, files=files)
                     for st in stages]
            got.append((linked, alone, d.render()))
        return got

    inproc, sub = _both(monkeypatch, check_all)
    assert inproc == sub
    assert all(linked and all(alone) and not text for linked, alone, text in inproc)


def _gl_stage(name: str, edits: tuple[tuple[str, str], ...] = (), line: int = 0) -> StageSource:
    code = (HERE / name).read_text()
    for old, new in edits:
        assert old in code
        code = code.replace(old, new)
    return StageSource("vertex" if name.endswith(".vert") else "fragment", code, "main",
                       "ps_3_0", {line: (FX, 34)} if line else {})


# (files, the edits of the last one, the emitted line mapped to .fx line 34 (0: none))
_GL_BROKEN: dict[str, tuple[tuple[str, ...], tuple[tuple[str, str], ...], int]] = {
    "undeclared": (("gl330.vert", "gl330.frag"), (("* Tint;", "* Tnt;"),), 7),
    "syntax": (("gl330.vert", "gl330.frag"), (("* Tint;", "* ;"),), 7),
    "type": (("gl330.vert", "gl330.frag"), (("* Tint;", "* true;"),), 7),
    "vertex alone": (("gl330.vert",), (("in_POSITION0;\n}", "in_POSITON0;\n}"),), 8),
    "es precision": (("gl330.vert", "es300.frag"), (("precision highp float;\n", ""),), 0),
    "es alone": (("es300.frag",), (("precision highp float;\n", ""),), 0),
    "link types": (("gl330.vert", "gl330.frag"), (("in vec2 v_TEXCOORD0;", "in vec3 v_TEXCOORD0;"),
                                                  ("v_TEXCOORD0)", "v_TEXCOORD0.xy)")), 0),
    "link missing": (("gl330.vert", "gl330.frag"), (("v_TEXCOORD0", "v_TEXCOORD1"),), 0),
    "no main": (("gl330.vert", "gl330.frag"), (("void main()", "void main2()"),), 0),
}


@GL
@pytest.mark.parametrize("case", sorted(_GL_BROKEN))
def test_a_gl_check_error_is_the_same_located_diagnostic(case, monkeypatch):
    names, edits, line = _GL_BROKEN[case]
    stages = [_gl_stage(n) for n in names[:-1]] + [_gl_stage(names[-1], edits, line)]
    target = "essl300" if names[-1].startswith("es") else "glsl330"

    def run() -> tuple[bool, str]:
        d = Diagnostics(files={FX: FX_TEXT})
        ok = glslang.validate_stages(stages, d, target=target, file=FX)
        return ok, d.render()

    inproc, sub = _both(monkeypatch, run)
    assert inproc == sub
    ok, text = inproc
    if case == "link missing":    # glslang's GL link does not ask that an input be written
        assert ok and not text
        return
    assert not ok and "error[E0703]: glslang" in text and "Traceback" not in text
    if line:
        assert text.splitlines()[0].startswith("effect.fx:34:")


_PP_WARNS = ("#version 330 core\n#extension GL_fxc_nothing : warn\nout vec4 o;\n"
             "void main() { o = vec4(1); }\n")


@GL
def test_what_the_preprocessor_says_in_process_is_what_a_process_says(monkeypatch):
    # The shim parses the source in one call, as glslangValidator does: a preprocessor
    # warning is said once, in the same words, and no process runs.
    s = StageSource("fragment", _PP_WARNS, "PS", "ps_2_0", line_map={2: (FX, 7)})
    _subprocess(monkeypatch, False)
    lib = glslang_lib.load()
    assert lib is not None and lib._parse is not None      # make setup links the shim in

    def run() -> list[tuple[str, str, str]]:
        d = Diagnostics()
        assert glslang.validate_stages([s], d, file=FX, warnings=True)
        return [(x.code, str(x.origin), x.message) for x in d.items]

    inproc, sub = _both(monkeypatch, run)
    assert inproc == sub and [x[:2] for x in inproc] == [("W0703", "effect.fx:7:1")]


@GL
def test_without_the_shim_what_the_preprocessor_says_is_said_by_a_process(monkeypatch):
    # A library linked before the shim: the C API preprocesses, then parses glslang's
    # preprocessed text, which would say a preprocessor warning twice: such code goes to the
    # process, whose words are reported.
    code = _PP_WARNS
    s = StageSource("fragment", code, "PS", "ps_2_0", line_map={2: (FX, 7)})
    _subprocess(monkeypatch, False)
    lib = glslang_lib.load()
    assert lib is not None
    monkeypatch.setattr(lib, "_parse", None)
    assert lib.check_gl({"fragment.frag": code}, link=False) is None
    before = process.LAUNCHES.get("glslangValidator", 0)
    d = Diagnostics()
    assert glslang.validate_stages([s], d, file=FX, warnings=True)
    assert process.LAUNCHES.get("glslangValidator", 0) == before + 1
    assert [(x.code, str(x.origin)) for x in d.items] == [("W0703", "effect.fx:7:1")]


@pytest.mark.tools("libfxcglslang")
@pytest.mark.parametrize("target", ["glsl330", "essl300"])
def test_gl_compile_of_bloom_runs_no_glslang_process(target, monkeypatch, tmp_path):
    from fxc.cli import main
    _subprocess(monkeypatch, False)
    before = dict(process.LAUNCHES)
    out = tmp_path / "o"
    assert main(["compile", str(ROOT / "samples" / "bloom.fx"), "--all", "-T", target,
                 "-o", str(out), "-q", "--no-cache"]) == 0
    assert process.LAUNCHES == before                   # no tool process of any kind
    assert len(list(out.glob("*.glsl"))) >= 8


@pytest.mark.tools("libfxcglslang")
def test_gl_warm_up_builds_once_per_glsl_and_checks_nothing_else(monkeypatch):
    _subprocess(monkeypatch, False)
    lib = glslang_lib.load()
    assert lib is not None
    calls: list[tuple[dict[str, str], bool]] = []
    real = glslang_lib.Library.check_gl

    def spy(self, inputs, *, link):  # type: ignore[no-untyped-def]
        calls.append((inputs, link))
        run = real(self, inputs, link=link)
        assert run is not None and run.returncode == 0 and not run.outputs
        return run
    monkeypatch.setattr(glslang_lib.Library, "check_gl", spy)
    monkeypatch.setattr(glslang_lib, "_WARM_STARTED", set())
    for glsl in ("glsl330", "glsl330", "essl300"):
        glslang_lib.warm_up(glsl, background=False)
    assert [sorted(i.values())[0].split("\n")[0] for i, _ in calls] == [
        "#version 330 core", "#version 300 es"]
    assert all(link for _, link in calls)


@pytest.mark.tools("libfxcglslang")
def test_gl_targets_are_checked_in_process_without_glslangvalidator(monkeypatch, tmp_path,
                                                                   capsys):
    from fxc.cli import main
    _subprocess(monkeypatch, False)
    monkeypatch.setenv("PATH", str(tmp_path))                 # no glslangValidator at all
    monkeypatch.setattr(locate, "EXTRA_DIRS", (str(tmp_path / "nothing"),))
    assert locate.find_tool("glslangValidator") is None
    for target in ("glsl330", "essl300"):
        assert main(["compile", str(ROOT / "samples" / "phong.fx"), "--all", "-T", target,
                     "-o", str(tmp_path / target), "--no-cache"]) == 0
        err = capsys.readouterr().err
        assert "W0701" not in err and "E0701" not in err, err      # checked, not skipped
    # and checked for real: a shader glslang refuses is refused without the tool
    d = Diagnostics(files={FX: FX_TEXT})
    broken = _gl_stage("gl330.frag", (("* Tint;", "* Tnt;"),), 7)
    assert not glslang.validate_stages([_gl_stage("gl330.vert"), broken], d, file=FX)
    assert d.render().startswith("effect.fx:34:1: error[E0703]: glslang: 'Tnt' : undeclared")
