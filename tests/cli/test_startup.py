"""What ``fxc compile`` does before it answers, counted (never timed): the modules a process
imports and the glslangValidator processes it starts (issue 12's start-up goals).

Each case runs the command in a fresh interpreter and lists ``sys.modules`` at the end, so an
eager import anywhere on the path (a module-level ``import numpy``, a table that reads
``np.sin`` at import) fails here by name.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import stat
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
PHONG = str(ROOT / "samples" / "phong.fx")
BLOOM = str(ROOT / "samples" / "bloom.fx")
MULTITEXTURE = str(ROOT / "samples" / "multitexture.fx")

# Never needed to compile: the runtime's and the terminal's libraries, the worker machinery.
NEVER = {"numpy", "moderngl", "glcontext", "OpenImageIO", "rich", "multiprocessing",
         "concurrent.futures.process", "fxc.runtime", "fxc.analysis"}
# The standard library a cache hit's own modules do without (issue 12: a hit <= 80 ms, where
# `python -c pass` is ~16 ms): dataclasses (with inspect, ast, dis, tokenize: the modules a
# hit imports declare plain records, fxc/record.py), typing (TYPE_CHECKING = False, annotations
# as strings), hashlib (OpenSSL; the hit hashes with CPython's own SHA-256, fxc/cache.py),
# argparse with gettext and locale (the common compile lines: fxc/cli/quick.py), json (cache
# headers are marshalled; the manifest's programs are kept as JSON text), and so re and enum
# (regular expressions compiled when first used; Severity is a plain class).
NOT_IMPORTED_BY_A_HIT = {"dataclasses", "inspect", "typing", "hashlib", "_hashlib", "ast",
                         "argparse", "gettext", "locale", "json", "re", "enum", "importlib",
                         "collections", "functools", "warnings"}
# Not needed to answer from the cache (direct mode, fxc/build/direct.py): the compiler, the
# preprocessor included, and libraries only a miss or a terminal needs.
NOT_ON_A_HIT = NEVER | {"lark", "fxc.front", "fxc.sema", "fxc.effect", "fxc.ir", "fxc.back.glsl.writer",
                        "fxc.back.targets", "fxc.plain", "threading", "tempfile", "pickle",
                        "shutil", "pathlib", "subprocess", "base64", "ctypes",
                        "fxc.back.tools.glslang_lib", "fxc.source"} | NOT_IMPORTED_BY_A_HIT

# (json imported after the command: a hit imports none)
_PROBE = ("import sys\n"
          "from fxc.cli import main\n"
          "rc = main(sys.argv[1:])\n"
          "modules = sorted(sys.modules)\n"
          "import json\n"
          "print(json.dumps({'rc': rc, 'modules': modules}))\n")


def _modules(args: list[str], env: dict[str, str]) -> set[str]:
    r = subprocess.run([sys.executable, "-c", _PROBE, *args], env=env, capture_output=True,
                       text=True, timeout=300)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rc"] == 0, r.stderr
    return set(out["modules"])


def _loaded(modules: set[str], names: set[str]) -> list[str]:
    return sorted(m for m in modules if m in names or any(m.startswith(n + ".") for n in names))


@pytest.fixture
def env(tmp_path: pathlib.Path) -> dict[str, str]:
    return dict(os.environ, FXC_CACHE_DIR=str(tmp_path / "cache"))


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("target", ["glsl330", "spirv"])
def test_a_compile_imports_no_numpy_runtime_or_terminal_library(tmp_path, env, target):
    mods = _modules(["compile", PHONG, "--all", "-T", target, "-o", str(tmp_path / "o"), "-q",
                     "--no-cache"], env)
    assert "fxc.sema.check" in mods and "fxc.back.glsl.writer" in mods      # it did compile
    assert _loaded(mods, NEVER) == []


# Not needed once the parser's table is in the cache folder (fxc/front/lalr.py): lark (and
# what it imports), importlib.resources (the grammar is read as a plain file).
MAX_MODULES_COMPILE = 225     # a glsl330 compile with the parser table cached (216 now)
MAX_MODULES_HIT = 65          # a cache hit (60 at the last measurement; 114 before issue 12's start-up work)
NOT_WITH_A_TABLE = {"lark", "importlib.resources", "pickle", "logging", "fxc.front.lexer_lark"}
# Not needed by a cold compile with glslang in process either: hashlib (OpenSSL; the parser
# table, the dataclass code cache and the tool memo hash with CPython's _blake2), a thread
# pool (concurrent.futures, with logging: glslang in process runs one call at a time),
# importlib.util (lark's version is found by the path finder), inspect with ast, dis and
# tokenize (dataclasses's inspect is imported when read, fxc/codecache.py).
NOT_IN_A_COLD_COMPILE = {"hashlib", "_hashlib", "concurrent.futures", "logging", "queue",
                         "importlib.util", "inspect", "ast", "dis", "tokenize"}
# Not needed by a GLSL compile of an effect that parses: SPIR-V's tools (fxc/back/targets.py
# imports them for the SPIR-V targets) and the syntax errors' reporting (fxc/front/parse.py,
# at the first error).
NOT_IN_A_GLSL_COMPILE = {"fxc.back.tools.spirv", "fxc.back.tools.naga",
                         "fxc.back.tools.spirv_cross", "fxc.front.syntax_errors"}


@pytest.mark.tools("glslangValidator")
def test_a_compile_with_the_parser_table_cached_imports_no_lark(tmp_path, env):
    args = ["compile", PHONG, "--all", "-T", "glsl330", "-o", str(tmp_path / "o"), "-q",
            "--no-cache"]
    first = _modules(args, env)                    # a fresh cache folder: lark builds the table
    assert "lark" in first and list((tmp_path / "cache").glob("parser-*.marshal"))
    again = _modules(args, env)
    assert "fxc.front.lalr" in again and "fxc.sema.check" in again
    assert _loaded(again, NOT_WITH_A_TABLE) == []
    assert _loaded(again, NOT_IN_A_COLD_COMPILE) == []
    assert _loaded(again, NOT_IN_A_GLSL_COMPILE) == []
    # The whole count (216 modules at the last measurement, 264 with lark; `python -c pass`
    # has ~30): a new eager import on this path shows up here by number.
    assert len(again) <= MAX_MODULES_COMPILE, len(again)
    # a syntax error is reported from the table too
    bad = tmp_path / "bad.fx"
    bad.write_text("float4 x = ;\n")
    r = subprocess.run([sys.executable, "-c", _PROBE, "check", str(bad)], env=env,
                       capture_output=True, text=True, timeout=300)
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["rc"] == 1 and "E0204" in r.stderr
    assert _loaded(set(out["modules"]), NOT_WITH_A_TABLE) == []


@pytest.mark.tools("glslangValidator")
def test_a_cache_hit_answers_without_the_compiler(tmp_path, env):
    args = ["compile", PHONG, "--all", "-T", "spirv", "-o", str(tmp_path / "o"), "-q"]
    first = _modules(args, env)
    assert "fxc.sema.check" in first                                   # the miss compiled
    hit = _modules(args, env)
    assert "fxc.cache" in hit and "fxc.build.direct" in hit             # the key was made
    assert _loaded(hit, NOT_IMPORTED_BY_A_HIT) == []
    assert _loaded(hit, NOT_ON_A_HIT) == []
    assert len(hit) <= MAX_MODULES_HIT, len(hit)
    assert (tmp_path / "o" / "manifest.json").is_file()


@pytest.mark.tools("glslangValidator")
def test_a_cache_hit_of_a_compile_with_warnings_replays_them_without_the_compiler(tmp_path, env):
    """multitexture.fx gives two W0401 warnings: the hit prints exactly what the compile
    printed (direct mode records it, fxc/build/direct.py) and imports no preprocessor."""
    args = ["-c", _PROBE, "compile", MULTITEXTURE, "--all", "-T", "spirv", "-o",
            str(tmp_path / "o"), "-q"]
    runs = [subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True,
                           timeout=300) for _ in range(2)]
    first, hit = (json.loads(r.stdout.strip().splitlines()[-1]) for r in runs)
    assert first["rc"] == hit["rc"] == 0
    assert runs[0].stderr.count("warning[W0401]") == 2 and " | " in runs[0].stderr
    assert runs[1].stderr == runs[0].stderr
    assert "fxc.sema.check" in first["modules"]
    mods = set(hit["modules"])
    assert "fxc.build.direct" in mods
    assert _loaded(mods, NOT_ON_A_HIT) == []
    assert len(mods) <= MAX_MODULES_HIT, len(mods)


@pytest.mark.tools("glslangValidator")
def test_check_and_a_batch_need_no_numpy_either(tmp_path, env):
    assert _loaded(_modules(["check", PHONG], env), NEVER) == []
    mods = _modules(["compile", PHONG, BLOOM, "--all", "-o", str(tmp_path / "b"), "-q",
                     "--no-cache"], env)
    assert _loaded(mods, NEVER) == []


def _counting_glslang(tmp_path: pathlib.Path) -> tuple[pathlib.Path, pathlib.Path]:
    import shutil
    real = shutil.which("glslangValidator")
    assert real is not None
    log = tmp_path / "launches.log"
    shim = tmp_path / "glslangValidator"
    shim.write_text(f"#!/bin/sh\necho launch >> '{log}'\nexec '{real}' \"$@\"\n")
    shim.chmod(shim.stat().st_mode | stat.S_IEXEC)
    return shim, log


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("target", ["glsl330", "spirv"])
def test_one_glslang_process_per_pass_and_none_on_a_hit(tmp_path, env, target):
    shim, log = _counting_glslang(tmp_path)
    env = dict(env, FXC_GLSLANGVALIDATOR=str(shim))     # named: this one runs, as a process
    out = tmp_path / "o"
    args = ["compile", BLOOM, "--all", "-T", target, "-o", str(out), "-q"]
    _modules(args, env)
    passes = len(json.loads((out / "manifest.json").read_text())["programs"])
    assert passes >= 3
    assert log.read_text().count("launch") == passes   # both stages in one run, each pass once
    log.unlink()
    _modules(args, env)
    assert not log.exists()                              # a hit runs no tool


@pytest.mark.tools("glslangValidator", "libfxcglslang")
def test_spirv_with_glslang_in_process_starts_no_glslang_process(tmp_path, env):
    """The counting glslangValidator first on PATH (found as any glslangValidator is): with the
    library (fxc/back/tools/glslang_lib.py) a whole-process spirv compile of every pass of
    bloom.fx starts none, and ``FXC_GLSLANG_LIB=none`` brings back one per pass."""
    shim, log = _counting_glslang(tmp_path)
    env = {k: v for k, v in env.items() if k not in ("FXC_GLSLANGVALIDATOR", "FXC_GLSLANG_LIB")}
    env["PATH"] = f"{shim.parent}{os.pathsep}{env.get('PATH', '')}"
    out = tmp_path / "o"
    args = ["compile", BLOOM, "--all", "-T", "spirv", "-o", str(out), "-q", "--no-cache"]
    mods = _modules(args, env)
    assert "fxc.back.tools.glslang_lib" in mods
    # (the first run built the parser table through lark, which imports hashlib, logging...)
    assert _loaded(_modules(args, env), NOT_IN_A_COLD_COMPILE) == []
    assert len(list(out.glob("*.spv"))) >= 6 and not log.exists()
    _modules(args, dict(env, FXC_GLSLANG_LIB="none"))
    passes = len(json.loads((out / "manifest.json").read_text())["programs"])
    assert log.read_text().count("launch") == passes


def _sub(ap: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    action = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("command", sorted(__import__("fxc.cli").cli.COMMAND_MODULES))
def test_a_command_builds_only_its_own_parser_with_the_same_options(command, monkeypatch):
    from fxc.cli import COMMAND_MODULES, build_parser
    monkeypatch.setenv("COLUMNS", "100")
    full, one = _sub(build_parser()), _sub(build_parser(command))
    assert list(one) == [command]                        # the work: one parser, not all
    assert sorted(full) == sorted(COMMAND_MODULES) and len(full) >= 9
    assert one[command].format_help() == full[command].format_help()


# Counts the process's calls of the compile() builtin, then runs the command.
_COMPILES = ("import builtins, json, sys\n"
             "calls = []\n"
             "real = builtins.compile\n"
             "def counting(source, *args, **kwargs):\n"
             "    calls.append(str(source)[:80])\n"
             "    return real(source, *args, **kwargs)\n"
             "builtins.compile = counting\n"
             "from fxc.cli import main\n"
             "rc = main(sys.argv[1:])\n"
             "print(json.dumps({'rc': rc, 'calls': calls}))\n")


@pytest.mark.tools("glslangValidator")
@pytest.mark.parametrize("target", ["glsl330", "spirv"])
def test_a_cold_compile_compiles_no_python(tmp_path, env, target):
    """With the code cache filled (the first run), a cold compile calls compile() nowhere: a
    process's first compile() builds the types of CPython's ast module, ~9 M instructions of a
    cold compile's ~450 M (callgrind). typing calls it for every string it makes a ForwardRef
    of: write a type alias's forward reference unquoted (``Callable[[int], Origin | None]``,
    with ``Origin`` defined above it) and a NamedTuple in the functional form, whose field
    types are objects, since the class form's annotations are strings under ``from
    __future__ import annotations``."""
    args = ["compile", BLOOM, "--all", "-T", target, "-o", str(tmp_path / "o"), "-q", "--no-cache"]
    for _ in range(2):
        r = subprocess.run([sys.executable, "-c", _COMPILES, *args], env=env,
                           capture_output=True, text=True, timeout=300)
        out = json.loads(r.stdout.strip().splitlines()[-1])
        assert out["rc"] == 0, r.stderr
    assert out["calls"] == []
