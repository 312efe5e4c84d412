"""``fxc compile`` as a build system drives it: depfiles, batches, outputs a build can trust,
fxc.exe spellings, the cache in the CLI."""
from __future__ import annotations

import json
import os
import signal

import pytest

from fxc.build import batch as B
from fxc.build import outputs
from fxc.build.depfile import depfile_rules, escape
from fxc.cli import main
from runcli import break_compiles

INC = "float4 Tint;\nfloat4 shade() { return Tint; }\n"
FX = """#include "lib/light.fxh"
float4x4 WVP;
float4 VS(float4 p : POSITION) : POSITION { return mul(p, WVP); }
float4 PS() : COLOR { return shade(); }
technique A { pass P0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""


@pytest.fixture
def proj(tmp_path):
    (tmp_path / "lib").mkdir()
    (tmp_path / "lib" / "light.fxh").write_text(INC)
    (tmp_path / "e.fx").write_text(FX)
    return tmp_path


def parse_depfile(text: str) -> tuple[list[str], list[str]]:
    """The first rule of a depfile: (targets, prerequisites), unescaped as Make reads them."""
    rule = text.split("\n\n")[0].replace("\\\n", " ")
    head, _, deps = rule.partition(": ")
    return head.split(), deps.split()


# --- depfiles -------------------------------------------------------------------------------

def test_depfile_lists_the_effect_and_every_include(proj, monkeypatch):
    monkeypatch.chdir(proj)
    assert main(["compile", "e.fx", "--all", "-o", "out", "-MD", "-MF", "out.d", "-q"]) == 0
    targets, deps = parse_depfile((proj / "out.d").read_text())
    assert targets == [os.path.join("out", "manifest.json")]
    # what the compile read, then the folder's shader files (a deleted one rebuilds)
    outs = [os.path.join("out", f) for f in json.loads((proj / "out" / "manifest.json")
                                                        .read_text())["files"]]
    assert deps[2:] == outs and len(outs) == 2
    assert deps[:2] == ["e.fx", os.path.join(".", "lib", "light.fxh")] or \
        [os.path.normpath(d) for d in deps[:2]] == ["e.fx", os.path.join("lib", "light.fxh")]
    # -MP style: every dependency has an empty rule (a deleted include is no build error)
    assert f"\n\n{deps[1]}:" in (proj / "out.d").read_text()
    # --depfile is the same; -MD alone names the depfile after the output
    assert main(["compile", "e.fx", "--all", "-o", "o2", "--depfile", "o2.d", "-q"]) == 0
    assert parse_depfile((proj / "o2.d").read_text())[1] == \
        deps[:2] + [o.replace("out", "o2", 1) for o in outs]
    assert main(["compile", "e.fx", "--all", "-o", "o3", "-MD", "-q"]) == 0
    assert parse_depfile((proj / "o3" / "manifest.d").read_text())[1] == \
        deps[:2] + [o.replace("out", "o3", 1) for o in outs]


def test_minus_md_in_a_batch_writes_each_effect_its_own_depfile(proj, monkeypatch):
    """``fxc compile a.fx b.fx -o out -MD`` wrote one depfile, named after the first effect's
    folder (out/a/manifest.d), holding every effect's rule: b's dependencies sat in a's
    depfile, and out/b/manifest.d, where -MD names it for b alone, was missing."""
    monkeypatch.chdir(proj)
    (proj / "f.fx").write_text(FX.replace('#include "lib/light.fxh"\n',
                                          "float4 shade() { return 1; }\n"))
    assert main(["compile", "e.fx", "f.fx", "--all", "-o", "out", "-MD", "-q"]) == 0
    for name, reads in (("e", ["e.fx", os.path.join(".", "lib", "light.fxh")]),
                        ("f", ["f.fx"])):
        text = (proj / "out" / name / "manifest.d").read_text()
        targets, deps = parse_depfile(text)
        assert targets == [os.path.join("out", name, "manifest.json")]
        assert text.count("manifest.json:") == 1, text
        files = json.loads((proj / "out" / name / "manifest.json").read_text())["files"]
        assert [os.path.normpath(d) for d in deps] == \
            [os.path.normpath(r) for r in reads] + [os.path.join("out", name, f) for f in files]


def test_depfile_escaping_make_and_ninja_read():
    assert escape("a b#c$d") == "a\\ b\\#c$$d"
    assert escape("dir\\ x") == "dir\\\\\\ x"         # a backslash before a space is doubled
    with pytest.raises(ValueError):
        escape("bad\nname")
    text = depfile_rules([(["out/m.json"], ["e.fx", "i.fxh", "e.fx"])])
    assert text == "out/m.json: \\\n  e.fx \\\n  i.fxh\n\ne.fx:\n\ni.fxh:\n"


# --- outputs a build can trust --------------------------------------------------------------

def test_unchanged_outputs_are_not_rewritten_and_stale_ones_are_removed(proj):
    out = proj / "out"
    assert main(["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q"]) == 0
    frag = out / "A.P0.frag.glsl"
    before = (out / "manifest.json").read_bytes()
    for f in (frag, out / "manifest.json"):
        os.utime(f, ns=(1_000_000_000, 1_000_000_000))
    (out / "mine.txt").write_text("not fxc's")
    assert main(["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q"]) == 0
    assert frag.stat().st_mtime_ns == 1_000_000_000          # same bytes: not touched
    # the manifest is the folder's stamp (what a Make rule targets): same bytes, new mtime
    assert (out / "manifest.json").stat().st_mtime_ns > 1_000_000_000
    assert (out / "manifest.json").read_bytes() == before
    # rename the pass: its old outputs go, files fxc never wrote stay
    (proj / "e.fx").write_text(FX.replace("pass P0", "pass Renamed"))
    assert main(["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q"]) == 0
    assert sorted(os.listdir(out)) == ["A.Renamed.frag.glsl", "A.Renamed.vert.glsl",
                                       "manifest.json", "mine.txt"]
    assert json.loads((out / "manifest.json").read_text())["files"] == [
        "A.Renamed.vert.glsl", "A.Renamed.frag.glsl"]


@pytest.mark.parametrize("cached", [False, True])
def test_a_compile_that_changes_no_file_leaves_its_folders_mtime(proj, cached):
    """The folder is a Meson custom_target's output (README, "In a build"), restatted: the
    output-folder check made and removed a probe file in it at every compile, so the folder
    was new after each one and everything depending on it ran again. -o FILE's folder too."""
    cache = ["--cache-dir", str(proj / "cache")] if cached else ["--no-cache"]
    out = proj / "out"
    argv = [["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q", *cache],
            ["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0", "-o",
             str(proj / "one" / "ps.glsl"), "-q", *cache]]
    (proj / "one").mkdir()
    for args in argv:
        assert main(args) == 0
    for folder in (out, proj / "one"):
        os.utime(folder, ns=(1_000_000_000, 1_000_000_000))
    for args in argv:
        assert main(args) == 0
    assert out.stat().st_mtime_ns == (proj / "one").stat().st_mtime_ns == 1_000_000_000


def test_stale_removal_touches_only_plain_names_the_manifest_lists(proj):
    """A previous manifest that lists names outside the folder (or isn't fxc's) removes
    nothing there: the compile's own path (writer.write) deletes only plain names it lists."""
    out = proj / "out"
    out.mkdir()
    (proj / "keep").write_text("x")
    (out / "old.glsl").write_text("x")
    (out / "mine.glsl").write_text("x")
    listed = ["old.glsl", "../keep", str(proj / "keep"), "A.P0.frag.glsl", "manifest.json"]
    assert outputs.listed_outputs(json.dumps({"generator": "fxc", "files": listed}).encode()) \
        == ["old.glsl", "A.P0.frag.glsl"]
    (out / "manifest.json").write_text(json.dumps({"generator": "fxc", "files": listed}))
    assert main(["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q"]) == 0
    assert sorted(os.listdir(out)) == ["A.P0.frag.glsl", "A.P0.vert.glsl", "manifest.json",
                                       "mine.glsl"]
    assert (proj / "keep").exists()
    (out / "manifest.json").write_text(json.dumps({"files": ["mine.glsl"]}))   # not ours
    (out / "A.P0.frag.glsl").write_text("edited")
    assert main(["compile", str(proj / "e.fx"), "--all", "-o", str(out), "-q"]) == 0
    assert (out / "mine.glsl").exists()
    assert outputs.listed_outputs(None) == [] and outputs.listed_outputs(b"\xff{") == []


def test_output_is_byte_identical_whatever_the_cwd_or_path_spelling(proj, monkeypatch):
    monkeypatch.chdir(proj)
    assert main(["compile", "e.fx", "-T", "spirv", "--all", "-o", "a", "-q", "--no-cache"]) == 0
    monkeypatch.chdir(proj / "lib")
    assert main(["compile", "../lib/../e.fx", "-T", "spirv", "--all", "-o",
                 str(proj / "b") + "/", "-q", "--no-cache"]) == 0
    for name in sorted(os.listdir(proj / "a")):
        assert (proj / "a" / name).read_bytes() == (proj / "b" / name).read_bytes(), name
    assert json.loads((proj / "a" / "manifest.json").read_text())["source"] == "../e.fx"


def test_minus_o_file_for_one_product(proj):
    out = proj / "ps.spv"
    assert main(["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0", "--lang", "spirv",
                 "-o", str(out), "-q"]) == 0
    assert out.read_bytes()[:4] == b"\x03\x02\x23\x07" and not (proj / "manifest.json").exists()
    # a folder that exists, or a trailing slash, stays a folder
    assert main(["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0",
                 "-o", str(proj / "d") + "/", "-q"]) == 0
    assert sorted(os.listdir(proj / "d")) == ["PS.frag.glsl", "manifest.json"]


@pytest.mark.parametrize("cached", [False, True])
@pytest.mark.parametrize("option", ["-o", "--Fh", "-MF"])
def test_an_output_never_overwrites_a_file_the_compile_read(proj, monkeypatch, capsys,
                                                            option, cached):
    """``fxc compile e.fx -E PS -T ps_3_0 -o e.fx`` replaced the effect with its own GLSL
    (gcc: "input file is the same as output file"); an include (-o lib/light.fxh), a header
    and a depfile too. The input fails (exit 1, E0507 naming the path) and the file stays."""
    monkeypatch.chdir(proj)
    cache = ["--cache-dir", str(proj / "cache")] if cached else ["--no-cache"]
    if cached:
        assert main(["compile", "e.fx", "-E", "PS", "-T", "ps_3_0", "-o", "ps.glsl", "-q",
                     *cache]) == 0
    for victim in ("e.fx", os.path.join(".", "lib", "..", "lib", "light.fxh")):
        before = {p: (proj / p).read_bytes() for p in ("e.fx", "lib/light.fxh")}
        extra = ["-MD", "-o", "ps.glsl"] if option == "-MF" else []
        code = main(["compile", "e.fx", "-E", "PS", "-T", "ps_3_0", option, victim, "-q",
                     *extra, *cache])
        err = capsys.readouterr().err
        assert code == 1, err
        assert f"error[E0507]: cannot write {'depfile ' if option == '-MF' else ''}" \
               f"'{victim}': it is a file this command read" in err
        assert {p: (proj / p).read_bytes() for p in before} == before


@pytest.mark.parametrize("option", ["-o", "--Fo", "--Fh", "-MF", "--depfile"])
def test_an_empty_output_path_is_refused(proj, monkeypatch, capsys, option):
    """``-o $(OUT)`` with OUT unset: ``-o ''`` wrote the shaders and a manifest into the
    current folder (and removed there what an earlier manifest listed); ``--depfile ''``
    wrote no depfile and said nothing."""
    monkeypatch.chdir(proj)
    before = sorted(os.listdir(proj))
    single = ["-E", "PS", "-T", "ps_3_0"] if option in ("--Fo", "--Fh") else ["--all"]
    extra = ["-MD", "-o", "out"] if option == "-MF" else \
        ["-o", "out"] if option == "--depfile" else []
    assert main(["compile", "e.fx", *single, option, "", *extra, "-q"]) == 1
    assert f"error[E0507]: {option} '' names no file" in capsys.readouterr().err
    assert sorted(os.listdir(proj)) == before


def test_one_file_options_on_many_products_are_refused(proj, capsys):
    assert main(["compile", str(proj / "e.fx"), "--all", "--Fh", str(proj / "x.h")]) == 1
    assert "error[E0509]" in capsys.readouterr().err
    assert main(["compile", str(proj / "e.fx"), "--all", "--lang", "spirv"]) == 1
    assert "error[E0509]" in capsys.readouterr().err


# --- fxc.exe spellings ----------------------------------------------------------------------

@pytest.mark.parametrize("argv", [
    ["/T", "ps_3_0", "/E", "PS", "/Fo", "{out}"],
    ["/Tps_3_0", "/EPS", "/Fo{out}", "/nologo", "/O3"],
    ["-T", "ps_3_0", "-E", "PS", "-Fo", "{out}", "-nologo", "/O0"],
])
def test_fxc_exe_spellings(proj, argv):
    out = proj / "ps.glsl"
    args = [a.replace("{out}", str(out)) for a in argv]
    assert main(["compile", *args, str(proj / "e.fx")]) == 0
    assert out.read_text().startswith("#version 330 core") and "PS()" in out.read_text()


MAIN_FX = "float4 main(float2 uv : TEXCOORD0) : COLOR { return float4(uv, 0, 1); }\n"


def test_fxc_exe_profile_without_entry_compiles_main(proj, capsys):
    """fxc.exe: "/E <name>: If no entry point is given, main is considered to be the shader
    entry name" (learn.microsoft.com, dx-graphics-tools-fxc-syntax). `fxc /T ps_3_0 x.fx` was
    E0707 "unknown target 'ps_3_0' ... a profile like ps_3_0 goes with -E"."""
    fx = proj / "m.fx"
    fx.write_text(MAIN_FX)
    named, implied = proj / "named.glsl", proj / "implied.glsl"
    assert main(["compile", "/T", "ps_3_0", "/E", "main", "/Fo", str(named), str(fx)]) == 0
    assert main(["compile", "/T", "ps_3_0", "/Fo", str(implied), str(fx)]) == 0
    assert implied.read_bytes() == named.read_bytes()
    assert "// fxc: main (ps_3_0), fragment stage" in implied.read_text()
    capsys.readouterr()
    assert main(["/Tps_3_0", str(fx)]) == 0                    # no command, code printed
    assert "// fxc: main (ps_3_0), fragment stage" in capsys.readouterr().out
    spv = proj / "ps.spv"
    assert main(["compile", "-T", "ps_3_0", "--lang", "spirv", "-o", str(spv), "-q",
                 str(fx)]) == 0
    assert spv.read_bytes()[:4] == b"\x03\x02\x23\x07"


def test_fxc_exe_profile_without_entry_on_an_effect_without_main(proj, capsys):
    """The implied main is missing: located at the effect (file:line:col, caret), saying
    why main and what the effect defines; nothing written."""
    out = proj / "ps.glsl"
    fx = proj / "e.fx"
    assert main(["compile", "/T", "ps_3_0", "/Fo", str(out), str(fx)]) == 1
    err = capsys.readouterr().err
    assert f"{fx}:1:1: error[E0503]: no function 'main', the entry point when /E is not " \
        "given (as fxc.exe's): name one with /E (functions: shade, VS, PS)\n" in err, err
    assert ' 1 | #include "lib/light.fxh"\n   | ^\n' in err, err
    assert "Traceback" not in err and not out.exists()


def test_fxc_exe_defines_includes_header_and_zi_note(proj, capsys):
    (proj / "inc2").mkdir()
    (proj / "inc2" / "c.fxh").write_text("float4 C() { return VALUE; }\n")
    (proj / "d.fx").write_text('#include "c.fxh"\nfloat4 PS() : COLOR { return C() * SCALE; }\n')
    header = proj / "ps.h"
    assert main(["compile", "/T", "ps_3_0", "/E", "PS", "/DVALUE=0.5", "/D", "SCALE=2",
                 "/I", str(proj / "inc2"), "/Fh", str(header), "/Vn", "g_ps", "/Zi",
                 "--lang", "spirv", str(proj / "d.fx")]) == 0
    err = capsys.readouterr().err
    assert "note: /Zi (debug information) is ignored" in err
    text = header.read_text()
    assert "const uint32_t g_ps[] = {" in text and "0x07230203" in text
    words = [int(w, 16) for w in text.split("{", 1)[1].split("}", 1)[0].replace(",", " ").split()]
    spv = b"".join(w.to_bytes(4, "little") for w in words)
    from fxc.back.tools.spirv import interface
    assert interface(spv).stage == "fragment"
    # default variable name g_<entry> (fxc.exe's), text output as NUL-terminated bytes
    assert main(["compile", "/T", "ps_3_0", "/E", "PS", "/DVALUE=1", "/DSCALE=1",
                 "/I", str(proj / "inc2"), "/Fh", str(header), str(proj / "d.fx")]) == 0
    text = header.read_text()
    assert "const unsigned char g_PS[] = {" in text
    body = bytes(int(b, 16) for b in
                 text.split("{", 1)[1].split("}", 1)[0].replace(",", " ").split())
    assert body.endswith(b"\0") and body[:-1].decode().startswith("#version 330 core")


def test_a_path_that_looks_like_an_option_stays_a_path(tmp_path, monkeypatch):
    from fxc.cli.fxcexe import translate
    odd = tmp_path / "Data"
    odd.write_text("")
    assert translate([str(odd)])[0] == [str(odd)]
    assert translate(["/DFOO=1", "/Fo", "x.bin", "-MD"])[0] == ["-D", "FOO=1", "--Fo", "x.bin",
                                                               "-MD"]


def test_the_value_of_our_own_option_is_never_read_as_an_fxc_exe_option(proj, monkeypatch,
                                                                        capsys):
    """``-o /out`` (a container's top-level folder, not made yet) was "unrecognized fxc.exe
    option '/out'": the value was translated on its own, as if it stood alone."""
    from fxc.cli.fxcexe import translate
    line = ["-o", "/out", "-I", "/include", "--cache-dir", "/cache", "-MF", "/deps",
            "--allow-path", "/assets", "x.fx"]
    assert translate(line) == (line, [], [], [])
    # an fxc.exe option after ours is still that option: ours is then left without its value
    assert translate(["-o", "/E", "PS", "x.fx"])[0] == ["-o", "-E", "PS", "x.fx"]
    monkeypatch.chdir(proj)
    top = "/" + proj.name + "-not-made"      # one component, like /out: no such folder
    assert not os.path.exists(top)
    assert main(["compile", "e.fx", "--all", "-I", top, "-o", "out", "-q"]) == 0
    assert (proj / "out" / "manifest.json").is_file()
    with pytest.raises(SystemExit) as exit_:
        main(["compile", "-T", "/E", "PS", "e.fx"])
    assert exit_.value.code == 2
    assert "argument -T/--target: expected one argument" in capsys.readouterr().err


def test_entry_works_with_every_target(proj):
    for lang, head in (("glsl450", b"#version 450"), ("essl300", b"#version 300 es"),
                       ("spirv", b"\x03\x02\x23\x07"), ("wgsl", b""), ("msl", b"")):
        if lang in ("wgsl", "msl"):
            from fxc.back.tools.locate import find_tool
            tool = "naga" if lang == "wgsl" else "spirv-cross"
            if find_tool(tool) is None and not os.environ.get("CI"):
                continue
        out = proj / f"ps.{lang}"
        assert main(["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0", "--lang", lang,
                     "-o", str(out), "-q"]) == 0, lang
        assert out.read_bytes().startswith(head), lang
        assert b"fxc_default_vs" not in out.read_bytes()


# --- batches --------------------------------------------------------------------------------

def test_batch_of_files_and_folders_with_failures(proj, capsys):
    (proj / "more").mkdir()
    (proj / "more" / "sub").mkdir()
    (proj / "more" / "one.fx").write_text(FX.replace('#include "lib/light.fxh"',
                                                     "float4 Tint;\nfloat4 shade() { return Tint; }"))
    (proj / "more" / "sub" / "two.fx").write_text((proj / "more" / "one.fx").read_text())
    (proj / "more" / "bad.fx").write_text("float4 PS() : COLOR { return nope; }\n"
                                          "technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    out = proj / "out"
    assert main(["compile", str(proj / "e.fx"), str(proj / "more"), "-o", str(out)]) == 1
    cap = capsys.readouterr()
    assert "bad.fx:1:" in cap.err and "error[E" in cap.err          # located
    assert "FAILED" in cap.err
    # the summary names the failed input in full (the table's column cut it to 'bad…')
    assert f"3 of 4 effects compiled, 1 failed: {proj / 'more' / 'bad.fx'}\n" in cap.err
    row = [x for x in cap.err.splitlines() if "FAILED" in x]
    assert len(row) == 1 and "/more/bad.fx " in row[0]        # its row ends in the name
    assert sorted(os.listdir(out)) == ["e", "one", "sub"]
    assert os.listdir(out / "sub") == ["two"]
    assert (out / "sub" / "two" / "manifest.json").exists()
    assert cap.out == ""                                            # no listing in a batch
    assert main(["compile", str(proj / "e.fx"), str(proj / "more" / "one.fx"), "-o", str(out),
                 "-q"]) == 0
    assert capsys.readouterr().err == ""                            # -q: silence


def test_the_summary_keeps_paths_whole_on_an_80_column_terminal(proj, monkeypatch, capsys):
    """The effect column folded a long path mid-name over several lines ('water_surfa' /
    'ce.fx'): a path too long for its column is cut at the left, at a folder, so each row is
    one line ending in the whole file name; the last line names the failed input in full."""
    deep = proj / "a_rather_long_folder_of_shaders" / "with_another_level_of_nesting"
    deep.mkdir(parents=True)
    (deep / "water_surface_effect.fx").write_text(FX.replace('#include "lib/light.fxh"',
                                                             "float4 Tint;\nfloat4 shade() "
                                                             "{ return Tint; }"))
    (deep / "broken_sky_effect.fx").write_text("float4 PS() : COLOR { return nope; }\n")
    monkeypatch.setenv("COLUMNS", "80")             # a log's width, as on a terminal
    assert main(["compile", str(deep / "water_surface_effect.fx"),
                 str(deep / "broken_sky_effect.fx"), "-o", str(proj / "out")]) == 1
    err = capsys.readouterr().err
    table = err[err.index("┏"):err.index("┘") + 1].splitlines()
    assert max(len(line) for line in table) <= 80, table
    rows = table[table.index(next(x for x in table if x.startswith("┡"))) + 1:-1]
    assert len(rows) == 2, table                    # one line per effect
    assert "/water_surface_effect.fx " in rows[0] and "FAILED" in rows[1], rows
    cell = rows[1].split("│")[1].strip()
    assert cell.startswith("…/") and cell.endswith("/broken_sky_effect.fx"), rows
    assert f"1 failed: {deep / 'broken_sky_effect.fx'}\n" in err


def test_two_inputs_writing_one_folder_is_refused(proj, capsys):
    (proj / "x").mkdir()
    (proj / "x" / "e.fx").write_text(FX)
    assert main(["compile", str(proj / "e.fx"), str(proj / "x" / "e.fx"), "-o",
                 str(proj / "o")]) == 1
    assert "error[E0508]" in capsys.readouterr().err and not (proj / "o" / "e").exists()


def test_one_effect_named_twice_is_compiled_once(proj, monkeypatch, capsys):
    """A folder and a file in it (``fxc compile fx/ fx/e.fx``), or one file spelled twice, was
    E0508 "'e.fx' and 'e.fx' would both write 'o/e': compile them separately"."""
    monkeypatch.chdir(proj)
    assert main(["compile", ".", "e.fx", "./e.fx", "--all", "-o", "o"]) == 0, \
        capsys.readouterr().err
    err = capsys.readouterr().err
    assert "fxc compile: 1 of 1 effects compiled" in err, err
    assert (proj / "o" / "e" / "manifest.json").is_file()


def test_parallel_batch_survives_a_worker_killed_by_a_signal(proj, monkeypatch, capsys):
    """-j 2: the worker compiling crash.fx dies of SIGSEGV; that input is reported as such and
    every other input is compiled."""
    for n in ("a", "b", "crash", "c"):
        (proj / f"{n}.fx").write_text(FX)
    real = B.compile_one

    def crashing(path, opts):
        if path.endswith("crash.fx"):
            import faulthandler
            faulthandler.disable()          # pytest's would print the child's stack
            os.kill(os.getpid(), signal.SIGSEGV)
        return real(path, opts)

    monkeypatch.setattr(B, "compile_one", crashing)
    inputs = [str(proj / f"{n}.fx") for n in ("a", "b", "crash", "c")]
    assert main(["compile", *inputs, "-o", str(proj / "out"), "-j", "2"]) == 1
    err = capsys.readouterr().err
    assert "crash.fx: error[E0000]: the compiler process was killed by SIGSEGV" in err
    assert sorted(os.listdir(proj / "out")) == ["a", "b", "c"]
    assert "3 of 4 effects compiled, 1 failed" in err


def test_an_internal_error_fails_one_input_not_the_batch(proj, monkeypatch, capsys):
    (proj / "f.fx").write_text(FX)
    break_compiles(monkeypatch, "f.fx", "boom")
    assert main(["compile", str(proj / "f.fx"), str(proj / "e.fx"), "-o", str(proj / "o")]) == 1
    err = capsys.readouterr().err
    assert "f.fx: error[E0000]: internal compiler error: RuntimeError: boom" in err
    assert (proj / "o" / "e" / "manifest.json").exists()


# --- fxc.exe habits that must fail clearly --------------------------------------------------

@pytest.mark.parametrize("profile, says", [
    ("ps_9_9", "it is not a shader profile; vertex: vs_1_1"),
    ("px_3_0", "it is not a shader profile"),
    ("cs_5_0", "fxc compiles vertex and pixel shaders only"),
    ("gs_4_0", "fxc compiles vertex and pixel shaders only"),
    ("fx_2_0", "effect profile"),
])
def test_a_bad_entry_profile_is_e0315_before_any_output(proj, capsys, profile, says):
    out = proj / "ps.glsl"
    assert main(["compile", "/T", profile, "/E", "PS", "/Fo", str(out), str(proj / "e.fx")]) == 1
    err = capsys.readouterr().err
    assert "error[E0315]" in err and f"'{profile}'" in err and says in err, err
    assert not out.exists()


def test_real_profiles_beyond_x_y_compile_with_entry(proj):
    """ps_2_a, ps_2_b and the level_9 profiles are d3dcompiler's; -T took only vs|ps_N_N."""
    for profile in ("ps_2_a", "ps_2_b", "ps_4_0_level_9_3"):
        out = proj / f"{profile}.glsl"
        assert main(["compile", "-T", profile, "-E", "PS", "-o", str(out), "-q",
                     str(proj / "e.fx")]) == 0, profile
        assert f"// fxc: PS ({profile}), fragment stage" in out.read_text()


def test_fx_profile_without_entry_says_how_to_compile_an_effect(proj, capsys):
    assert main(["compile", "/T", "fx_2_0", str(proj / "e.fx")]) == 1
    err = capsys.readouterr().err
    assert "error[E0707]" in err and "effect profile" in err and "--all" in err


def test_an_fxc_exe_option_fxc_does_not_take_is_named(proj, capsys):
    """/Fx used to be taken for an input, and argparse blamed the effect path instead."""
    with pytest.raises(SystemExit) as exit_:
        main(["compile", "/Fx", "/Qfoo", "/T", "ps_3_0", "/E", "PS", str(proj / "e.fx")])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "unrecognized fxc.exe option '/Fx' (fxc writes no hex listing; /Fc " in err
    assert "'/Qfoo'" in err and "e.fx" not in err
    from fxc.cli.fxcexe import translate
    # a path is never an option: it has a '.' or a second '/', or it exists
    assert translate(["/abs/dir/x.fx", "/x.fx"]) == (["/abs/dir/x.fx", "/x.fx"], [], [], [])


def test_minus_o_with_a_shader_file_name_on_a_whole_effect_is_refused(proj, capsys):
    """glslangValidator's habit: -o e.spv made a folder 'e.spv/' of .spv files."""
    for name in ("e.spv", "e.glsl", "out.h"):
        out = proj / name
        assert main(["compile", str(proj / "e.fx"), "-T", "spirv", "-o", str(out)]) == 1
        err = capsys.readouterr().err
        assert "error[E0509]" in err and f"-o '{out}' names a file" in err and "-E ENTRY" in err
        assert not out.exists()
    # an existing folder of that name is the user's choice; -E writes the one file
    (proj / "x.spv").mkdir()
    assert main(["compile", str(proj / "e.fx"), "-T", "spirv", "-o", str(proj / "x.spv"),
                 "-q"]) == 0
    assert (proj / "x.spv" / "manifest.json").exists()
    assert main(["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0", "--lang", "spirv",
                 "-o", str(proj / "ps.spv"), "-q"]) == 0
    assert (proj / "ps.spv").is_file()


def test_glslang_spelling_of_the_header_variable(proj):
    header = proj / "ps.h"
    assert main(["compile", str(proj / "e.fx"), "-E", "PS", "-T", "ps_3_0", "--Fh", str(header),
                 "--vn", "g_glslang_style", "-q"]) == 0
    assert "const unsigned char g_glslang_style[] = {" in header.read_text()


def test_two_headers_of_one_build_include_in_one_c_file(proj, tmp_path):
    """A build's headers are compiled into one program: each array is fxc.exe's g_<entry>
    unless /Vn names it, so headers whose entry points differ include side by side, and /Vn
    parts the ones that share an entry point (PS as GLSL and as SPIR-V, fxc.exe's default
    entry main of a vertex and a pixel shader), as with fxc.exe. Compiled with the system's
    C compiler (-Wall -Werror), the arrays and their _size read back as the outputs."""
    import subprocess

    import needs
    (proj / "m.fx").write_text("float4 K;\nfloat4 main(float4 p : POSITION) : POSITION "
                               "{ return p + K; }\n")
    (proj / "n.fx").write_text("float4 K;\nfloat4 main() : COLOR { return K; }\n")
    lines = {"ps_glsl.h": ["e.fx", "/T", "ps_3_0", "/E", "PS"],
             "ps_spv.h": ["e.fx", "/T", "ps_3_0", "/E", "PS", "--lang", "spirv",
                          "/Vn", "g_ps_spv"],
             "vs_main.h": ["m.fx", "/T", "vs_3_0", "/Vn", "g_vs_main"],
             "ps_main.h": ["n.fx", "/T", "ps_3_0"]}
    for header, line in lines.items():
        assert main([*line[1:], "/Fh", str(proj / header), "/Fo", str(proj / (header + ".out")),
                     str(proj / line[0]), "-q"]) == 0, header
    names = ["g_PS", "g_ps_spv", "g_vs_main", "g_main"]
    (proj / "use.c").write_text(
        "#include <stdio.h>\n#include <string.h>\n"
        + "".join(f'#include "{h}"\n' for h in lines)
        + "int main(void) {\n"
        + "".join(f'    fwrite({n}, 1, {n}_size, stdout); fputs("\\n--\\n", stdout);\n'
                  if n != "g_ps_spv" else
                  f'    fwrite({n}, 4, {n}_size / 4, stdout); fputs("\\n--\\n", stdout);\n'
                  for n in names)
        + "    return 0;\n}\n")
    cc = needs.on_path("cc")
    r = subprocess.run([cc, "-std=c99", "-Wall", "-Werror", "-o", str(tmp_path / "use"),
                        str(proj / "use.c")], capture_output=True, text=True, timeout=120,
                       cwd=proj)
    assert r.returncode == 0, r.stderr
    got = subprocess.run([str(tmp_path / "use")], capture_output=True, timeout=60,
                         check=True).stdout.split(b"\n--\n")
    assert got[:4] == [(proj / (h + ".out")).read_bytes() for h in lines]


def test_fxc_exe_command_lines_need_no_compile_command(proj, capsys):
    """fxc.exe has no commands: `fxc /T ps_3_0 /E PS /Fo ps.glsl e.fx` was 'invalid choice'."""
    for lead in (["/T", "ps_3_0"], ["-T", "ps_3_0"], ["/nologo", "/Tps_3_0"]):
        out = proj / "ps.glsl"
        assert main([*lead, "/E", "PS", "/Fo", str(out), str(proj / "e.fx")]) == 0, lead
        assert out.read_text().startswith("#version 330 core")
        out.unlink()
    with pytest.raises(SystemExit) as exit_:
        main(["/?"])                                    # fxc.exe's help: compile's
    assert exit_.value.code == 0 and "usage: fxc compile" in capsys.readouterr().out
    # the top level keeps its own options, and a first argument that exists is no option
    with pytest.raises(SystemExit) as exit_:
        main(["--version"])
    assert exit_.value.code == 0 and capsys.readouterr().out.startswith("fxc ")
    from fxc.cli import _fxc_exe_first
    assert not _fxc_exe_first(str(proj / "e.fx")) and not _fxc_exe_first("-h")


def test_a_batch_depfile_lists_only_what_each_compile_read(proj, monkeypatch):
    # one rule per effect: what its compile read, then its folder's shader files (a deleted
    # one reruns the batch: tests/build/test_batch_depfile.py); the -MP empty rules come once
    # each, after every rule (Ninja refuses a new dependency after them)
    monkeypatch.chdir(proj)
    (proj / "f.fx").write_text(FX)
    assert main(["compile", "e.fx", "f.fx", "--all", "-o", "out", "--depfile", "b.d", "-q"]) == 0
    rules = [parse_depfile(r) for r in (proj / "b.d").read_text().split("\n\n")]
    assert [t for t, _ in rules[:2]] == [[os.path.join("out", n, "manifest.json")] for n in "ef"]
    for (_, deps), name in zip(rules, ("e", "f")):
        shaders = [os.path.join("out", name, f"A.P0.{s}.glsl") for s in ("vert", "frag")]
        assert deps[0] == name + ".fx" and deps[-2:] == shaders, deps
        assert all(d.endswith("light.fxh") for d in deps[1:-2]), deps
    listed = list(dict.fromkeys(d for _, deps in rules[:2] for d in deps))
    assert rules[2:] == [([d + ":"], []) for d in listed]
