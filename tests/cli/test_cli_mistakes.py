"""Command-line mistakes of fxc.exe and glslangValidator users, each found by trying the
product as one: the error names the command's own usage and the option, never the top level's.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from fxc.cli import main

PS_FX = """float4 main(float2 uv : TEXCOORD0) : COLOR0 { return float4(uv, 0, 1); }
technique T { pass P { PixelShader = compile ps_3_0 main(); } }
"""


@pytest.fixture
def fx(tmp_path: Path) -> Path:
    p = tmp_path / "e.fx"
    p.write_text(PS_FX)
    return p


@pytest.mark.parametrize("argv, command", [
    (["compile", "{fx}", "--bogus"], "compile"),
    (["/T", "ps_3_0", "/E", "main", "/Q", "{fx}"], "compile"),     # an fxc.exe option
    (["check", "--bogus", "{fx}"], "check"),
    (["render", "{fx}", "-o", "x.png", "--nope"], "render"),
])
def test_an_unknown_option_prints_the_commands_usage(fx: Path, capsys: pytest.CaptureFixture[str],
                                                     argv: list[str], command: str) -> None:
    """`fxc compile e.fx --bogus` printed 'usage: fxc [-h] [--version] [--cmake-dir] COMMAND
    ...': argparse hands a subcommand's unknown arguments to the top-level parser."""
    with pytest.raises(SystemExit) as exit_:
        main([a.format(fx=fx) for a in argv])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: fxc {command} "), err
    assert f"fxc {command}: error: unrecognized" in err, err
    assert "COMMAND ..." not in err


def test_fo_naming_an_existing_folder_is_refused(fx: Path, tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """fxc.exe's /Fo is the object file: `/Fo outdir` with an `outdir/` folder wrote
    outdir/main.frag.glsl + manifest.json and exited 0, so a build expecting the file 'outdir'
    found a folder. -o DIR keeps writing into the folder (tests/build/test_build_cli.py)."""
    (tmp_path / "outdir").mkdir()
    for fo in ([str(tmp_path / "outdir")], [str(tmp_path / "newdir") + "/"]):
        assert main(["/T", "ps_3_0", "/E", "main", "/Fo", *fo, str(fx)]) == 1
        err = capsys.readouterr().err
        assert "error[E0509]" in err and "/Fo names the output file of -E" in err, err
    assert list((tmp_path / "outdir").iterdir()) == [] and not (tmp_path / "newdir").exists()
    assert main(["/T", "ps_3_0", "/E", "main", f"/Fo{tmp_path / 'ps.glsl'}", str(fx)]) == 0
    assert (tmp_path / "ps.glsl").read_text().startswith("#version 330 core")
    assert main(["/T", "ps_3_0", "/E", "main", "/Fo", "a.glsl", "-o", "b.glsl", str(fx)]) == 1
    assert "error[E0509]" in capsys.readouterr().err
    # -o DIR with -E still writes into the folder (the existing test's intent)
    assert main(["compile", str(fx), "-E", "main", "-T", "ps_3_0", "-o",
                 str(tmp_path / "outdir"), "-q"]) == 0
    assert sorted(p.name for p in (tmp_path / "outdir").iterdir()) == [
        "main.frag.glsl", "manifest.json"]


def test_a_misspelt_entry_names_the_file_and_the_nearest_function(
        fx: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`fxc /T ps_3_0 /E mian e.fx` said only "fxc: error[E0503]: shader entry point 'mian' is
    not defined": no file, and nothing about what is there."""
    assert main(["/T", "ps_3_0", "/E", "mian", str(fx)]) == 1
    err = capsys.readouterr().err
    assert f"error[E0503]: shader entry point 'mian' is not defined in {fx} (functions: main)" \
        "; did you mean 'main'?" in err, err


def test_entry_without_a_profile_asks_for_one(fx: Path,
                                               capsys: pytest.CaptureFixture[str]) -> None:
    """`fxc /E main e.fx` (no /T) blamed a profile nobody typed: "... not 'glsl330'"."""
    assert main(["/E", "main", str(fx)]) == 1
    err = capsys.readouterr().err
    assert "error[E0505]: -E main needs its shader profile: add -T ps_3_0" in err, err
    assert "glsl330" not in err


@pytest.mark.parametrize("jobs", ["0", "-1"])
def test_jobs_below_one_are_refused(fx: Path, tmp_path: Path, jobs: str,
                                    capsys: pytest.CaptureFixture[str]) -> None:
    """`-j 0` and `-j -1` were taken as -j 1 in silence (a build's `-j $(N)` with N unset)."""
    assert main(["compile", str(fx), "-j", jobs, "-o", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err
    assert f"error[E0511]: -j {jobs}: -j N compiles N inputs at once, N >= 1" in err, err
    assert not (tmp_path / "out").exists()            # refused before any work


def test_glslang_validator_spellings_say_what_fxc_calls_them(
        fx: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """`fxc -V -S frag -e main -o x.spv e.fx` (glslangValidator's habit) got only
    'unrecognized arguments: -V -S -e main ...'."""
    with pytest.raises(SystemExit):
        main(["-V", "-S", "frag", "-e", "main", "-o", "x.spv", str(fx)])
    err = capsys.readouterr().err
    assert err.startswith("usage: fxc compile ")
    assert "-V -> --lang spirv" in err and "-S -> -T vs_3_0|ps_3_0" in err
    assert "-e -> -E ENTRY" in err


def test_check_takes_several_files(fx: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    """`fxc check *.fx` was "unrecognized arguments: b.fx": check took one file. Each file is
    reported; the status is 1 when any failed."""
    bad = tmp_path / "bad.fx"
    bad.write_text("float4 main() : COLOR0 { return nope; }\n")
    assert main(["check", str(fx), str(fx)]) == 0
    out = capsys.readouterr().out
    assert out.count(f"{fx}: ok (1 technique, 1 pass, 0 warnings)") == 2
    assert main(["check", str(bad), str(fx)]) == 1
    captured = capsys.readouterr()
    assert f"{bad}:1:33: error[E0401]: undeclared identifier 'nope'" in captured.err
    assert f"{fx}: ok" in captured.out


@pytest.mark.parametrize("argv, message", [
    (["/T", "/E", "main", "{fx}"], "/T needs a profile or target (/T ps_3_0): '/E' is the next option"),
    (["/E", "main", "/T", "{fx}"], "/T needs a profile or target (/T ps_3_0): '{fx}' is a file"),
    (["/T", "ps_3_0", "{fx}", "/E"], "/E needs an entry point (/E main): it is the last argument"),
    (["/T", "ps_3_0", "/E", "/Fo", "x.bin", "{fx}"],
     "/E needs an entry point (/E main): '/Fo' is the next option"),
    (["/T", "ps_3_0", "/E", "main", "{fx}", "/Fo"],
     "/Fo needs an output file (/Fo ps.bin): it is the last argument"),
    # the output file left out: /Fo took the effect, then "arguments are required:
    # FILE_OR_DIR" named neither (and with a second input, the effect was overwritten)
    (["/T", "ps_3_0", "/E", "main", "/Fo", "{fx}"],
     "/Fo needs an output file (/Fo ps.bin): '{fx}' is an effect"),
    (["/T", "ps_3_0", "/E", "main", "/Fh", "{fx}"],
     "/Fh needs a header file (/Fh ps.h): '{fx}' is an effect"),
])
def test_an_fxc_exe_option_without_its_value_is_named(fx: Path, capsys: pytest.CaptureFixture[str],
                                                       argv: list[str], message: str) -> None:
    """`fxc /T /E main x.fx` said "unknown target '/E'" (exit 1): the missing /T value swallowed
    /E; `/E main /T x.fx` took the effect for the profile, then said the input was missing."""
    with pytest.raises(SystemExit) as exit_:
        main([a.format(fx=fx) for a in argv])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: fxc compile ")
    assert err.rstrip().endswith("fxc compile: error: " + message.format(fx=fx)), err


def test_an_fxc_exe_option_value_that_looks_like_a_path_is_still_a_value(
        fx: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    # /Fo's value is a file (existing or not) and /I's a folder: only a missing value is refused
    monkeypatch.chdir(tmp_path)
    (tmp_path / "inc").mkdir()
    (tmp_path / "ps.glsl").write_text("old")
    rc = main(["/T", "ps_3_0", "/E", "main", "/I", "inc", "/Fo", "ps.glsl", str(fx)])
    assert rc == 0, capsys.readouterr().err
    assert "void main()" in (tmp_path / "ps.glsl").read_text()


@pytest.mark.parametrize("argv, message", [
    (["chek", "{fx}"], "fxc: error: unknown command 'chek'; did you mean 'check'? (commands: "),
    (["{fx}"], "fxc: error: '{fx}' is a file, not a command: 'fxc check {fx}' checks it"),
    (["scene.toml"], "fxc: error: 'scene.toml' is a scene file, not a command: render it with "
                     "'fxc render scene.toml -o out.png'"),
])
def test_a_first_argument_that_is_no_command(fx: Path, capsys: pytest.CaptureFixture[str],
                                             argv: list[str], message: str) -> None:
    """`fxc chek x.fx` and `fxc x.fx` (glslangValidator validates `glslangValidator x.frag`)
    got argparse's "invalid choice: 'x.fx' (choose from ...)"."""
    with pytest.raises(SystemExit) as exit_:
        main([a.format(fx=fx) for a in argv])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: fxc ") and message.format(fx=fx) in err, err


def test_fxc_exe_options_after_the_file_imply_compile(fx: Path, tmp_path: Path) -> None:
    out = tmp_path / "ps.glsl"
    assert main([str(fx), "/T", "ps_3_0", "/E", "main", "/Fo", str(out)]) == 0
    assert out.read_text().startswith("#version 330")


@pytest.mark.parametrize("argv", [["-h"], ["--version"], ["check", "-h"]])
def test_a_reader_that_leaves_early_is_no_traceback(argv: list[str]) -> None:
    """`fxc --version | head -0`: argparse's own printing met a closed pipe and Python printed
    a BrokenPipeError traceback."""
    import subprocess
    import sys
    p = subprocess.Popen([sys.executable, "-m", "fxc", *argv], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    assert p.stdout is not None and p.stderr is not None
    p.stdout.close()                 # before the interpreter has started: its first write fails
    err = p.stderr.read().decode()
    p.wait(timeout=60)
    assert "Traceback" not in err and "BrokenPipe" not in err, err


@pytest.mark.parametrize("argv, says", [
    (["/Fo", "{d}/ps.spv"], "--lang spirv"),                      # GLSL text into ps.spv
    (["-o", "{d}/ps.wgsl"], "--lang wgsl"),
    (["-o", "{d}/ps.metal"], "--lang msl"),
    (["--lang", "spirv", "-o", "{d}/ps.glsl"], "--lang glsl330"),  # SPIR-V bytes into ps.glsl
    (["--lang", "msl", "/Fo", "{d}/ps.frag.spv"], "--lang spirv"),
])
def test_an_output_file_named_for_another_language_is_refused(
        fx: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
        says: str) -> None:
    """`fxc /T ps_3_0 /E main /Fo ps.spv x.fx` wrote GLSL text into ps.spv and exited 0 (the
    output language is --lang's, glsl330 by default, whatever the file is called): the build
    succeeded and the Vulkan loader refused the file at run time. The name's language and the
    one written must agree, and the error says which --lang the name asks for."""
    d = tmp_path / "out"
    d.mkdir()
    rc = main(["/T", "ps_3_0", "/E", "main", *[a.format(d=d) for a in argv], str(fx)])
    err = capsys.readouterr().err
    assert rc == 1 and "error[E0512]" in err and says in err, err
    assert list(d.iterdir()) == []


@pytest.mark.parametrize("argv", [
    ["/Fo", "{d}/ps.spv", "--lang", "spirv"], ["-o", "{d}/ps.frag", "--lang", "essl300"],
    ["-o", "{d}/ps.glsl"], ["/Fo", "{d}/ps.bin"], ["/Fo", "{d}/ps.cso", "--lang", "spirv"],
    ["-o", "{d}/ps.frag.wgsl", "--lang", "wgsl"], ["-o", "{d}/ps"],
])
def test_an_output_file_named_for_its_language_or_for_none_is_written(
        fx: Path, tmp_path: Path, argv: list[str]) -> None:
    d = tmp_path / "out"
    d.mkdir()
    assert main(["/T", "ps_3_0", "/E", "main", *[a.format(d=d) for a in argv], str(fx)]) == 0
    assert len(list(d.iterdir())) == 1


def test_the_compile_help_names_every_fxc_exe_option_it_takes(
        capsys: pytest.CaptureFixture[str]) -> None:
    """`fxc compile --help` listed '/T /E /Fo /Fh /Vn /D /I /WX /nologo /O0-3 (/Gec and /Zi
    with a note)': /P, /Zpr, /Zpc, @FILE and twelve of the noted options were taken but not
    named, so a user reading the help rewrote a working fxc.exe line."""
    from fxc.cli.fxcexe import NOTED
    with pytest.raises(SystemExit):
        main(["compile", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    for option in ["/P", "/Fc", "/Zpr", "/Zpc", "/WX", "@FILE", *("/" + n for n in NOTED)]:
        assert option in help_text, option


def test_the_compile_help_says_glsl450_is_vulkan_glsl(capsys: pytest.CaptureFixture[str]) -> None:
    """`-T glsl450` reads as OpenGL 4.5's GLSL, but it is Vulkan's (separate texture2D and
    sampler, set/binding layouts: fxc/back/targets.py): an OpenGL 4.5 compiler refuses it
    ("syntax error, unexpected IDENTIFIER" at `uniform texture2D`), and neither the help nor
    the README said so."""
    with pytest.raises(SystemExit):
        main(["compile", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "glsl450: Vulkan GLSL" in help_text, help_text
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    assert "`glsl450` (Vulkan-flavoured GLSL 4.50" in " ".join(readme.split())
