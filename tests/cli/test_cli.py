"""fxc/cli.py: dispatch, help, and the error paths every command shares."""
from __future__ import annotations

import subprocess
import sys

import pytest

from fxc import cli

FXC = [sys.executable, "-m", "fxc"]


def test_every_command_has_a_module_with_run():
    for command in cli.COMMAND_MODULES:
        assert callable(cli._command_module(command).run), command


def test_help_lists_examples_and_version(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["--help"])
    assert e.value.code == 0
    out = capsys.readouterr().out
    assert "fxc compile effect.fx -E PS -T ps_3_0" in out
    with pytest.raises(SystemExit):
        cli.main(["--version"])
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("fxc ")
    from fxc.back.tools.glslang import backend
    assert out[1] == f"SPIR-V: {backend()}"      # which glslang runs (glslang_lib or processes)


def test_every_option_of_render_and_demo_is_explained(capsys):
    for command in ("render", "demo"):
        with pytest.raises(SystemExit):
            cli.main([command, "--help"])
        out = capsys.readouterr().out
        options = out.split("options:", 1)[1]
        # Each option line carries help text on its own line or the next one.
        for line in options.splitlines():
            if line.strip().startswith("--") and line.strip().count(" ") == 0:
                raise AssertionError(f"{command}: option without help: {line.strip()}")


def test_negative_size_is_reported_as_a_bad_size_not_an_unknown_option(capsys):
    assert cli._size_values(["render", "x.fx", "--size", "-5x10"]) == ["render", "x.fx", "--size=-5x10"]
    assert cli.main(["render", "samples/phong.fx", "-o", "/tmp/never.png", "--size", "-5x10"]) == 1
    err = capsys.readouterr().err
    assert "--size '-5x10'" in err and "Traceback" not in err


def test_internal_errors_are_labelled_and_never_a_traceback(monkeypatch, capsys):
    class Boom:
        @staticmethod
        def run(args):
            raise ZeroDivisionError("boom")
    monkeypatch.setattr(cli, "_command_module", lambda command: Boom)
    assert cli.main(["check", "x.fx"]) == 3
    err = capsys.readouterr().err
    assert "internal error: ZeroDivisionError: boom" in err and "Traceback" not in err


def test_closed_pipe_is_not_an_error(tmp_path):
    # `fxc info --json ... | head -1`: the reader leaves early; fxc must exit 0 quietly. The
    # output must be larger than a pipe's buffer (64 KiB) for the write to fail.
    big = tmp_path / "big.fx"
    big.write_text("".join(f'float p{i} < string UIName = "parameter {i}"; > = {i};\n'
                           for i in range(3000)))
    p = subprocess.Popen(FXC + ["info", "--json", str(big)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE)
    assert p.stdout is not None
    p.stdout.readline()
    p.stdout.close()
    err = p.stderr.read().decode() if p.stderr else ""
    assert p.wait(timeout=60) == 0
    assert "internal error" not in err and "Traceback" not in err


def test_check_reports_errors_that_only_lowering_finds(tmp_path, capsys):
    # ddx needs ps_3_0 (E0506 is raised while lowering the pass, not by the checker).
    fx = tmp_path / "ddx.fx"
    fx.write_text("float4 main(float2 uv : TEXCOORD0) : COLOR { return ddx(uv).xyxy; }\n"
                  "technique T { pass P { PixelShader = compile ps_2_0 main(); } }\n")
    assert cli.main(["check", str(fx)]) == 1
    err = capsys.readouterr().err
    assert f"{fx}:1:53: error[E0506]" in err and "ps_2_0" in err


def test_an_error_in_a_shared_function_is_reported_once(tmp_path, capsys):
    fx = tmp_path / "shared.fx"
    fx.write_text("float4 f(float2 uv) { return ddx(uv).xyxy; }\n"
                  "float4 main(float2 uv : TEXCOORD0) : COLOR { return f(uv); }\n"
                  "technique A { pass P { PixelShader = compile ps_2_0 main(); } }\n"
                  "technique B { pass P { PixelShader = compile ps_2_0 main(); } }\n")
    assert cli.main(["check", str(fx)]) == 1
    assert capsys.readouterr().err.count("error[E0506]") == 1
