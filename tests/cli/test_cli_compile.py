"""``fxc compile``: files per pass and stage plus manifest.json, written atomically; -E mode."""
from __future__ import annotations

import json
import os

from fxc.cli import main

FX = """float4x4 WVP; float4 Tint;
float4 VS(float4 p : POSITION) : POSITION { return mul(p, WVP); }
float4 PS() : COLOR { return Tint; }
float4 PS2() : COLOR { return 1; }
technique A { pass P0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); }
              pass P1 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS2(); } }
technique B { pass P { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS2(); } }
"""


def test_compile_all_writes_files_and_manifest(tmp_path):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    out = tmp_path / "out"
    assert main(["compile", str(src), "--all", "-o", str(out)]) == 0
    names = sorted(os.listdir(out))
    assert names == ["A.P0.frag.glsl", "A.P0.vert.glsl", "A.P1.frag.glsl", "A.P1.vert.glsl",
                     "B.P.frag.glsl", "B.P.vert.glsl", "manifest.json"]
    manifest = json.loads((out / "manifest.json").read_text())
    programs = manifest["programs"]
    assert [(m["technique"], m["pass"]) for m in programs] == [("A", "P0"), ("A", "P1"), ("B", "P")]
    assert [u["parameter"] for u in programs[1]["uniforms"]] == ["WVP"]        # DCE per pass
    assert programs[0]["stages"]["fragment"]["file"] == "A.P0.frag.glsl"
    assert sorted(manifest["files"]) == names[:-1]


def test_compile_one_technique_to_stdout(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-t", "B"]) == 0
    out = capsys.readouterr().out
    assert "// ---- B.P.vert.glsl" in out and "#version 330 core" in out and "A.P0" not in out


def test_compile_entry_with_profile(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-E", "PS", "-T", "ps_3_0"]) == 0
    out = capsys.readouterr().out
    # one function, one stage: no default vertex shader nobody asked for
    assert "vec4 PS()" in out and "default vertex shader" not in out and "PS.frag.glsl" in out


def test_unknown_technique_is_a_diagnostic(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-t", "Nope"]) == 1
    assert "error[E0502]: no technique 'Nope' (have: A, B)" in capsys.readouterr().err


# --- round 2: output files, output folders, odd input, GLSL validation ----------------------

def test_output_files_get_the_usual_mode_not_mkstemps_0600(tmp_path):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    out = tmp_path / "out"
    old = os.umask(0o022)
    try:
        assert main(["compile", str(src), "-t", "B", "-T", "spirv", "-o", str(out)]) == 0
        assert main(["compile", str(src), "-t", "B", "-o", str(tmp_path / "g")]) == 0
        os.umask(0o027)
        assert main(["compile", str(src), "-t", "B", "-o", str(tmp_path / "h")]) == 0
    finally:
        os.umask(old)
    for name in ("B.P.vert.spv", "B.P.frag.spv", "manifest.json"):
        assert (out / name).stat().st_mode & 0o777 == 0o644, name
    assert (tmp_path / "g" / "B.P.frag.glsl").stat().st_mode & 0o777 == 0o644
    assert (tmp_path / "h" / "B.P.frag.glsl").stat().st_mode & 0o777 == 0o640   # umask honoured
    assert not [p for p in out.iterdir() if p.name.startswith(".fxc-")]


def test_unusable_output_folder_is_a_diagnostic_before_any_work(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX + "float4 Broken() : COLOR { return nope; }\n"
                   "technique C { pass P { PixelShader = compile ps_2_0 Broken(); } }\n")
    afile = tmp_path / "afile"
    afile.write_text("x")
    for out in (afile / "spv", afile, tmp_path / "afile" / "deeper" / "still"):
        assert main(["compile", str(src), "--all", "-T", "spirv", "-o", str(out)]) == 1
        err = capsys.readouterr().err
        # The folder is refused first: the effect's own error (E0401) is never reached.
        assert "error[E0507]" in err and str(afile) in err and "E0401" not in err, err
        assert "internal error" not in err
    assert afile.read_text() == "x"
    if os.geteuid() == 0 or os.path.isdir("/proc/self"):
        assert main(["compile", str(src), "--all", "-o", "/proc/fxc-test-out"]) == 1
        err = capsys.readouterr().err
        assert "error[E0507]" in err and "internal error" not in err, err


def test_effect_without_techniques_says_so(tmp_path, capsys):
    empty = tmp_path / "empty.fx"
    empty.write_text("")
    assert main(["compile", str(empty), "--all"]) == 1
    cap = capsys.readouterr()
    assert "error[E0502]" in cap.err and "no technique to compile" in cap.err
    assert cap.out == ""
    only_functions = tmp_path / "lib.fx"
    only_functions.write_text("float4 PS() : COLOR { return 1; }\n")
    assert main(["compile", str(only_functions), "-t", "Nope"]) == 1
    assert "no technique to compile" in capsys.readouterr().err


def test_an_effect_without_techniques_is_located_at_its_top(tmp_path, capsys):
    """E0502 (no technique) had `location: null` in --diagnostics-format json, where the
    effect's other whole-file errors (E0503's missing main) are at 1:1: a tool reading the
    JSON could not tell which file of a batch it was. It is at the file's 1:1 in both
    formats, one input or a folder's."""
    (tmp_path / "batch").mkdir()
    lib = tmp_path / "batch" / "lib.fx"
    lib.write_text("float4 PS() : COLOR { return 1; }\n")
    assert main(["compile", str(tmp_path / "batch"), "-T", "glsl330", "-o",
                 str(tmp_path / "out"), "--diagnostics-format", "json"]) == 1
    [d] = json.loads(capsys.readouterr().err)
    assert d["code"] == "E0502"
    assert d["location"] == {"file": str(lib), "line": 1, "column": 1}
    assert main(["compile", str(lib), "-T", "glsl330", "-o", str(tmp_path / "o2")]) == 1
    assert capsys.readouterr().err.startswith(f"{lib}:1:1: error[E0502]: ")


def test_unknown_technique_lists_the_ones_that_exist(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "-t", "B", "-t", "Nope", "-o", str(tmp_path / "o")]) == 1
    assert "no technique 'Nope' (have: A, B)" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_input_that_is_not_an_effect_gets_one_clear_error(tmp_path, capsys):
    toml = tmp_path / "scene.toml"
    toml.write_text('[effect]\nfile = "x.fx"\n')
    binary = tmp_path / "image.fx"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR")
    utf16 = tmp_path / "u16.fx"
    utf16.write_bytes(FX.encode("utf-16"))
    for path, words in ((toml, "scene file"), (binary, "binary"), (utf16, "UTF-16")):
        assert main(["compile", str(path), "--all"]) == 1
        err = capsys.readouterr().err
        assert err.count("error[") == 1 and "error[E0001]" in err and words in err, err


def test_glsl_targets_are_validated_and_errors_map_to_the_fx_line(tmp_path, capsys,
                                                                  monkeypatch):
    """A fake glslangValidator that rejects the fragment line reading Tint: the error must be
    reported at the .fx line and column of Tint (line 3), as a back-end error."""
    src = tmp_path / "e.fx"
    src.write_text(FX)
    fake = tmp_path / "glslangValidator"
    for target in ("glsl330", "essl300", "glsl450"):
        monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(tmp_path / "missing"))
        out = tmp_path / target
        assert main(["compile", str(src), "-t", "A", "-T", target, "-o", str(out)]) == 0
        assert "warning[W0701]" in capsys.readouterr().err      # unchecked, but written
        frag = (out / "A.P0.frag.glsl").read_text().splitlines()
        n = next(i for i, ln in enumerate(frag, 1) if "return Tint" in ln)
        fake.write_text("#!/bin/sh\necho fragment.frag\n"
                        f"echo \"ERROR: 0:{n}: 'Tint' : rejected by the test\"\nexit 2\n")
        fake.chmod(0o755)
        monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(fake))
        assert main(["compile", str(src), "-t", "A", "-T", target]) == 1, target
        err = capsys.readouterr().err
        assert f"{src}:3:30: error[E0703]: glslang: 'Tint' : rejected by the test" in err, err
        assert "back-end error" in err


def test_real_glslang_accepts_what_compile_writes(tmp_path, capsys):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    for target in ("glsl330", "essl300", "glsl450"):
        assert main(["compile", str(src), "--all", "-T", target]) == 0, target
        cap = capsys.readouterr()
        assert "warning[" not in cap.err and "error[" not in cap.err, cap.err


def test_entry_mode_is_validated_too_and_skips_cleanly_without_glslang(tmp_path, capsys,
                                                                      monkeypatch):
    src = tmp_path / "e.fx"
    src.write_text(FX)
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(tmp_path / "missing"))
    assert main(["compile", str(src), "-E", "PS", "-T", "ps_3_0"]) == 0
    cap = capsys.readouterr()
    assert "warning[W0701]" in cap.err and "vec4 PS()" in cap.out
    fake = tmp_path / "glslangValidator"
    fake.write_text("#!/bin/sh\necho fragment.frag\necho \"ERROR: 0:1: '' : rejected\"\nexit 2\n")
    fake.chmod(0o755)
    monkeypatch.setenv("FXC_GLSLANGVALIDATOR", str(fake))
    assert main(["compile", str(src), "-E", "PS", "-T", "ps_3_0"]) == 1
    err = capsys.readouterr().err
    assert "error[E0703]" in err and "internal error" not in err, err


def test_a_profile_for_the_techniques_is_an_unknown_target(tmp_path, capsys):
    """-T ps_3_0 alone compiles main (fxc.exe's default: tests/build/test_build_cli.py); with
    --all or -t the effect's techniques are asked for, and a profile is no target."""
    src = tmp_path / "e.fx"
    src.write_text(FX)
    for asked in (["--all"], ["-t", "T"]):
        assert main(["compile", str(src), "-T", "ps_3_0", *asked]) == 1
        err = capsys.readouterr().err
        assert "error[E0707]: unknown target 'ps_3_0'" in err and "-E" in err


ASM_FX = """float4 Blue() : COLOR { return float4(0, 0, 1, 1); }
technique AsmShaders { pass P0 { PixelShader = asm { ps_1_1
    mov r0, v0
}; } }
technique B { pass P { PixelShader = compile ps_2_0 Blue(); } }
"""


def test_compiling_an_asm_technique_says_so_once_per_stage(tmp_path, capsys):
    # `fxc compile -t AsmShaders` printed W0580 (from loading) and E0501 (from compiling)
    # at the same spot: the error, the one that decides the exit status, is the one kept.
    src = tmp_path / "asm.fx"
    src.write_text(ASM_FX)
    assert main(["compile", str(src), "-t", "AsmShaders"]) == 1
    err = capsys.readouterr().err
    assert "W0580" not in err
    assert err.count("error[E0501]") == 1
    assert f"{src}:2:48: error[E0501]: asm shaders are not compiled by fxc (write the stage " \
           "in HLSL)" in err


SCOPED_FX = """#pragma no_such_pragma
float4 Blue() : COLOR { return float4(0, 0, 1, 1); }
float Helper(float4 v) { float x = v; return x; }
float4 OnlyA() : COLOR { return Helper(float4(1, 2, 3, 4)); }
float4 Shared() : COLOR { float y = float4(1, 1, 1, 1); return y; }
float4 Nobody() : COLOR { float z = float4(2, 2, 2, 2); return z; }
technique AsmShaders { pass P0 { PixelShader = asm { ps_1_1
    mov r0, v0
}; } }
technique A { pass P { PixelShader = compile ps_2_0 OnlyA(); } }
technique B { pass P { PixelShader = compile ps_2_0 Blue(); } }
technique C { pass P { PixelShader = compile ps_2_0 Shared(); } }
technique D { pass P { PixelShader = compile ps_2_0 Shared(); } }
"""


def test_compile_t_says_what_the_compiled_techniques_reach(tmp_path, capsys):
    # `fxc compile -t B` printed the asm technique's W0580 and the W0401 of functions only
    # techniques A and C call (fxc.exe compiles only what its entry points reach and says
    # nothing of the rest). The effect's own warnings (the pragma) and those of code no
    # technique calls stay; --all says everything.
    src = tmp_path / "scoped.fx"
    src.write_text(SCOPED_FX)
    pragma, asm = f"{src}:1:9: warning[W0102]", f"{src}:7:48: warning[W0580]"
    helper, shared = f"{src}:3:36: warning[W0401]", f"{src}:5:37: warning[W0401]"
    nobody = f"{src}:6:37: warning[W0401]"
    every = [pragma, helper, shared, nobody, asm]
    for args, said in ((["--all"], every), (["-t", "B"], [pragma, nobody]),
                       (["-t", "A"], [pragma, helper, nobody]),
                       (["-t", "C"], [pragma, shared, nobody]),
                       (["-t", "B", "-t", "D"], [pragma, shared, nobody])):
        out = tmp_path / "-".join(args)
        assert main(["compile", str(src), *args, "-o", str(out), "--no-cache"]) == 0
        err = capsys.readouterr().err
        lines = [line.split(": ", 2)[0] + ": " + line.split(": ", 2)[1]
                 for line in err.splitlines() if "warning[" in line]
        assert lines == said, (args, err)
