"""The CMake module (fxc/build/cmake/FxcEffects.cmake) with real cmake and ninja: configure,
build, touch an include and check that exactly the effects that include it rebuild."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import needs

from fxc.build import cmake_dir

COMMON = "float4 Tint;\nfloat4 tinted(float4 c) { return c * Tint * SCALE; }\n"
USES = """#include "common.fxh"
float4 PS() : COLOR { return tinted(float4(1, 0.5, 0.25, 1)); }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
"""
ALONE = """#include "other.fxh"
float4 PS() : COLOR { return K * SCALE; }
technique T { pass P { PixelShader = compile ps_2_0 PS(); } }
"""




def fxc_executable() -> str:
    exe = os.path.join(os.path.dirname(sys.executable), "fxc")
    assert os.path.exists(exe), exe
    return exe


def ninja(build, *args: str) -> str:
    r = subprocess.run([needs.on_path("ninja"), "-C", str(build), "-v", *args], capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return r.stdout


def compiled(log: str) -> set[tuple[str, str]]:
    """(effect file name, target) of every fxc command ninja ran."""
    return {(os.path.basename(m.group(1)), m.group(2))
            for m in re.finditer(r"compile (\S+\.fx) -T (\w+)", log)}


def test_fxc_add_effects_with_cmake_and_ninja(tmp_path, capsys):
    from fxc.cli import main
    assert main(["--cmake-dir"]) == 0
    assert capsys.readouterr().out.strip() == cmake_dir()
    assert os.path.isfile(os.path.join(cmake_dir(), "FxcEffects.cmake"))
    src = tmp_path / "src"
    (src / "fx" / "include").mkdir(parents=True)
    (src / "fx" / "include" / "common.fxh").write_text(COMMON)
    (src / "fx" / "include" / "other.fxh").write_text("static const float K = 0.5;\n")
    (src / "fx" / "a.fx").write_text(USES)
    (src / "fx" / "b.fx").write_text(USES.replace("0.25", "0.75"))
    (src / "fx" / "c.fx").write_text(ALONE)
    (src / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.20)
project(demo NONE)
list(APPEND CMAKE_MODULE_PATH "{cmake_dir()}")
include(FxcEffects)
fxc_add_effects(TARGET shaders
                SOURCES fx/a.fx fx/b.fx fx/c.fx
                TARGETS glsl330 spirv
                OUTPUT_DIR ${{CMAKE_BINARY_DIR}}/shaders
                INCLUDE_DIRS fx/include
                DEFINES SCALE=2)
""")
    build = tmp_path / "build"
    r = subprocess.run([needs.on_path("cmake"), "-S", str(src), "-B", str(build), "-G", "Ninja",
                        f"-DFXC_EXECUTABLE={fxc_executable()}"], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    everything = {(f, t) for f in ("a.fx", "b.fx", "c.fx") for t in ("glsl330", "spirv")}
    assert compiled(ninja(build)) == everything
    shaders = build / "shaders"
    m = json.loads((shaders / "spirv" / "a" / "manifest.json").read_text())
    assert m["files"] == ["T.P.vert.spv", "T.P.frag.spv"] and m["target"] == "spirv"
    assert (shaders / "spirv" / "a" / "T.P.frag.spv").read_bytes()[:4] == b"\x03\x02\x23\x07"
    glsl = (shaders / "glsl330" / "c" / "T.P.frag.glsl").read_text()
    assert glsl.startswith("#version 330 core")
    assert "no work to do" in ninja(build)
    # an include changes: exactly the effects that include it, for every target
    common = src / "fx" / "include" / "common.fxh"
    common.write_text(COMMON.replace("* SCALE", "* SCALE * 0.5"))
    assert compiled(ninja(build)) == {(f, t) for f in ("a.fx", "b.fx")
                                      for t in ("glsl330", "spirv")}
    assert "no work to do" in ninja(build)
    # touched without a change: the same effects run, their outputs keep their bytes
    before = (shaders / "glsl330" / "a" / "T.P.frag.glsl").stat().st_mtime_ns
    os.utime(common)
    assert compiled(ninja(build)) == {(f, t) for f in ("a.fx", "b.fx")
                                      for t in ("glsl330", "spirv")}
    assert (shaders / "glsl330" / "a" / "T.P.frag.glsl").stat().st_mtime_ns == before
    # the other include rebuilds only c.fx
    os.utime(src / "fx" / "include" / "other.fxh")
    assert compiled(ninja(build)) == {("c.fx", "glsl330"), ("c.fx", "spirv")}
    # a deleted shader file is made again, by its own command only (it was "no work to do")
    lost = shaders / "spirv" / "b" / "T.P.frag.spv"
    good = lost.read_bytes()
    lost.unlink()
    assert compiled(ninja(build)) == {("b.fx", "spirv")}
    assert lost.read_bytes() == good
    assert "no work to do" in ninja(build)


def readme_cmake() -> str:
    text = (Path(__file__).parents[2] / "README.md").read_text()
    return re.search(r"```cmake\n(.*?)```", text, re.S).group(1)


def test_the_readme_cmake_lines_as_written(tmp_path):
    """The README's CMakeLists lines as written: with fxc on PATH they configure (without
    CMake's "No project() command is present" warning and its C/C++ compiler checks: the
    block had no project() line, so a copy needed a C compiler) and build its two effects;
    without fxc, configure stops naming FXC_EXECUTABLE (it used to fail later, 'include could
    not find requested file: FxcEffects', with the real cause nowhere)."""
    cmake, ninja_exe = needs.on_path("cmake"), needs.on_path("ninja")
    (tmp_path / "fx" / "include").mkdir(parents=True)
    (tmp_path / "fx" / "include" / "common.fxh").write_text(COMMON.replace("SCALE", "QUALITY"))
    for name in ("water", "sky"):
        (tmp_path / "fx" / f"{name}.fx").write_text(USES)
    (tmp_path / "CMakeLists.txt").write_text(readme_cmake())
    tools_only = os.pathsep.join({os.path.dirname(cmake), os.path.dirname(ninja_exe)})
    if shutil.which("fxc", path=tools_only) is None:
        r = subprocess.run([cmake, "-S", str(tmp_path), "-B", str(tmp_path / "nofxc"), "-G",
                            "Ninja"], capture_output=True, text=True, timeout=600,
                           env={**os.environ, "PATH": tools_only})
        assert r.returncode != 0 and "FXC_EXECUTABLE" in r.stderr, r.stderr
        assert "FxcEffects" not in r.stderr, r.stderr
    path = os.path.dirname(fxc_executable()) + os.pathsep + tools_only
    build = tmp_path / "build"
    r = subprocess.run([cmake, "-S", str(tmp_path), "-B", str(build), "-G", "Ninja"],
                       capture_output=True, text=True, timeout=600,
                       env={**os.environ, "PATH": path})
    assert r.returncode == 0, r.stdout + r.stderr
    assert "project()" not in r.stderr and "C compiler" not in r.stdout, r.stdout + r.stderr
    r = subprocess.run([ninja_exe, "-C", str(build), "-v"], capture_output=True, text=True,
                       timeout=600, env={**os.environ, "PATH": path})
    assert r.returncode == 0, r.stdout + r.stderr
    assert compiled(r.stdout) == {(f, t) for f in ("water.fx", "sky.fx")
                                  for t in ("glsl330", "spirv")}
    frag = build / "shaders" / "glsl330" / "water" / "T.P.frag.glsl"
    assert frag.read_text().startswith("#version 330 core")


def test_two_sources_of_one_name_are_refused_at_configure(tmp_path):
    """fx/a/sky.fx and fx/b/sky.fx would write one output folder: CMake's own error named
    only '.../sky/manifest.json.rule'."""
    for sub in ("a", "b"):
        (tmp_path / "fx" / sub).mkdir(parents=True)
        (tmp_path / "fx" / sub / "sky.fx").write_text(ALONE.replace('#include "other.fxh"\n',
                                                                    "float K;\n"))
    (tmp_path / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.20)
project(t NONE)
list(APPEND CMAKE_MODULE_PATH "{cmake_dir()}")
include(FxcEffects)
fxc_add_effects(TARGET shaders SOURCES fx/a/sky.fx fx/b/sky.fx DEFINES SCALE=1)
""")
    r = subprocess.run([needs.on_path("cmake"), "-S", str(tmp_path), "-B", str(tmp_path / "build"),
                        "-G", "Ninja", f"-DFXC_EXECUTABLE={fxc_executable()}"],
                       capture_output=True, text=True, timeout=600)
    err = " ".join(r.stderr.split())
    assert r.returncode != 0 and "fx/a/sky.fx and fx/b/sky.fx would both write" in err, err
    assert ".rule" not in err


def test_fxc_add_effects_server_compiles_through_the_warm_server(tmp_path):
    """SERVER: the build starts a server (in this test's FXC_SERVER_DIR) and every compile
    command is served by it (the server's own count), with the bytes of a build without it."""
    from fxc.cli.server import ask
    src = tmp_path / "src"
    (src / "fx" / "include").mkdir(parents=True)
    (src / "fx" / "include" / "common.fxh").write_text(COMMON)
    (src / "fx" / "a.fx").write_text(USES)
    (src / "fx" / "b.fx").write_text(USES.replace("0.25", "0.75"))
    lists = f"""cmake_minimum_required(VERSION 3.20)
project(demo NONE)
list(APPEND CMAKE_MODULE_PATH "{cmake_dir()}")
include(FxcEffects)
fxc_add_effects(TARGET shaders SOURCES fx/a.fx fx/b.fx TARGETS glsl330 spirv
                OUTPUT_DIR ${{CMAKE_BINARY_DIR}}/shaders INCLUDE_DIRS fx/include
                DEFINES SCALE=2 @SERVER@)
"""
    folder = Path(__import__("tempfile").mkdtemp(prefix="fxcs-", dir="/tmp"))
    env = dict(os.environ, FXC_SERVER_DIR=str(folder))
    env.pop("FXC_NO_SERVER", None)
    trees = []
    try:
        for server in ("", "SERVER"):
            (src / "CMakeLists.txt").write_text(lists.replace("@SERVER@", server))
            build = tmp_path / f"build{server}"
            r = subprocess.run([needs.on_path("cmake"), "-S", str(src), "-B", str(build), "-G",
                                "Ninja", f"-DFXC_EXECUTABLE={fxc_executable()}"],
                               capture_output=True, text=True, timeout=600, env=env)
            assert r.returncode == 0, r.stdout + r.stderr
            r = subprocess.run([needs.on_path("ninja"), "-C", str(build), "-v"],
                               capture_output=True, text=True, timeout=600, env=env)
            assert r.returncode == 0, r.stdout + r.stderr
            assert len(compiled(r.stdout)) == 4
            socks = [n for n in os.listdir(folder) if n.endswith(".sock")]
            if server:
                assert len(socks) == 1, socks
                st = ask(str(folder / socks[0]), "status")
                assert st is not None and st["served"] == 4, st
            else:
                assert socks == []          # nothing starts a server without SERVER
            # the depfiles name the build folder itself
            trees.append({str(p.relative_to(build)):
                          p.read_bytes().replace(str(build).encode(), b"BUILD")
                          for p in sorted((build / "shaders").rglob("*")) if p.is_file()})
        assert trees[0] == trees[1] and len(trees[0]) == 16      # 4 x (2 stages, manifest, .d)
    finally:
        subprocess.run([sys.executable, "-m", "fxc", "server", "stop", "--all", "-q"], env=env,
                       timeout=120)
        shutil.rmtree(folder, ignore_errors=True)


def _project(src: Path, targets: str, sources: str = "fx/a.fx fx/b.fx") -> None:
    if not (src / "fx").exists():                  # a second call changes only the lists
        (src / "fx" / "include").mkdir(parents=True)
        (src / "fx" / "include" / "common.fxh").write_text(COMMON)
        (src / "fx" / "a.fx").write_text(USES)
        (src / "fx" / "b.fx").write_text(USES.replace("0.25", "0.75"))
    (src / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.20)
project(demo NONE)
list(APPEND CMAKE_MODULE_PATH "{cmake_dir()}")
include(FxcEffects)
fxc_add_effects(TARGET shaders SOURCES {sources} TARGETS {targets}
                OUTPUT_DIR ${{CMAKE_BINARY_DIR}}/shaders INCLUDE_DIRS fx/include
                DEFINES SCALE=2)
""")


def _configure(src: Path, build: Path, fxc: str) -> None:
    r = subprocess.run([needs.on_path("cmake"), "-S", str(src), "-B", str(build), "-G", "Ninja",
                        f"-DFXC_EXECUTABLE={fxc}"], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr


CONSOLE_SCRIPT = """#!{python}
import sys
from fxc.cli import run
if __name__ == '__main__':
    sys.exit(run())
"""


@pytest.mark.parametrize("kind", ["console script", "native client"])
def test_a_reinstalled_fxc_reruns_every_compile(tmp_path, kind):
    """The compile commands depend on the fxc executable: a reinstall or upgrade rewrites it
    (pip writes its console script again; `make setup` then builds the native client again),
    and ninja reruns every compile (cheap: the cache and unchanged bytes), where it said "no
    work to do" with the old fxc's outputs. Both kinds of .venv/bin/fxc, copied."""
    exe = tmp_path / "bin" / "fxc"
    exe.parent.mkdir()
    if kind == "native client":
        if open(fxc_executable(), "rb").read(4) != b"\x7fELF":
            needs.missing("the native client (.venv/bin/fxc built by make setup)")
        shutil.copy2(fxc_executable(), exe)
    else:
        exe.write_text(CONSOLE_SCRIPT.format(python=sys.executable))
        exe.chmod(0o755)
    old = exe.stat().st_mtime_ns - 100 * 10**9        # installed a while ago
    os.utime(exe, ns=(old, old))
    src, build = tmp_path / "src", tmp_path / "build"
    _project(src, "glsl330 spirv")
    _configure(src, build, str(exe))
    everything = {(f, t) for f in ("a.fx", "b.fx") for t in ("glsl330", "spirv")}
    assert compiled(ninja(build)) == everything
    assert "no work to do" in ninja(build)
    frag = build / "shaders" / "spirv" / "a" / "T.P.frag.spv"
    before = frag.stat().st_mtime_ns
    os.utime(exe)                                        # reinstalled now
    assert compiled(ninja(build)) == everything
    assert frag.stat().st_mtime_ns == before             # same bytes: not rewritten
    assert "no work to do" in ninja(build)


def test_a_target_dropped_from_targets_leaves_no_outputs(tmp_path):
    """TARGETS glsl330 spirv -> glsl330 left shaders/spirv/ with every effect's shaders, its
    manifest and its depfile: the next configure removes what fxc's manifests say it wrote
    there (and the depfiles the module named), never another file, and a folder only when
    that emptied it. An effect dropped from SOURCES goes the same way."""
    src, build = tmp_path / "src", tmp_path / "build"
    _project(src, "glsl330 spirv")
    _configure(src, build, fxc_executable())
    ninja(build)
    shaders = build / "shaders"
    mine = shaders / "spirv" / "a" / "notes.txt"              # the user's file
    mine.write_text("mine")
    written = {p.relative_to(shaders).as_posix() for p in shaders.rglob("*") if p.is_file()}
    assert {"spirv/a/T.P.frag.spv", "spirv/a.d", "spirv/b/manifest.json"} <= written
    _project(src, "glsl330")
    assert compiled(ninja(build)) == set()                # ninja runs cmake again itself
    left = {p.relative_to(shaders).as_posix() for p in shaders.rglob("*")}
    assert {x for x in left if x.startswith("spirv")} == {"spirv", "spirv/a",
                                                          "spirv/a/notes.txt"}, left
    assert {x for x in written if x.startswith("glsl330")} <= left
    assert "no work to do" in ninja(build)
    _project(src, "glsl330", sources="fx/a.fx")
    ninja(build)
    left = {p.relative_to(shaders).as_posix() for p in shaders.rglob("*")}
    assert not {x for x in left if x.startswith("glsl330/b")}, left
    assert (shaders / "glsl330" / "a" / "T.P.frag.glsl").exists() and mine.exists()


def _lists(src: Path, calls: str, subdir: str = "") -> None:
    (src / "CMakeLists.txt").write_text(f"""cmake_minimum_required(VERSION 3.20)
project(demo NONE)
list(APPEND CMAKE_MODULE_PATH "{cmake_dir()}")
include(FxcEffects)
{calls}
{subdir}
""")


def _files(root: Path) -> set[str]:
    return {p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()}


def test_a_removed_or_renamed_fxc_add_effects_call_leaves_no_outputs(tmp_path):
    """Outputs were removed for a target or source dropped from one call (its own record,
    a cache variable per TARGET), but a whole call removed, or its TARGET renamed (the
    default OUTPUT_DIR follows it), had no next call to compare: its shaders, manifests and
    depfiles stayed. The record is now the build's, every call's, compared at the end of
    the configure: exactly what fxc's manifests list goes (and the depfiles), then the
    folders that emptied, the OUTPUT_DIR too (build/first/ was left empty), a file of the
    user's stays, in any directory; and the record of the module before (one cache variable
    per TARGET) is read once."""
    src, build = tmp_path / "src", tmp_path / "build"
    _project(src, "glsl330")                            # the effects and includes
    (src / "sub").mkdir()
    (src / "sub" / "CMakeLists.txt").write_text(
        "fxc_add_effects(TARGET subfx SOURCES ../fx/b.fx TARGETS glsl330 "
        "INCLUDE_DIRS ../fx/include DEFINES SCALE=2)\n")
    common = "SOURCES fx/a.fx TARGETS glsl330 INCLUDE_DIRS fx/include DEFINES SCALE=2"
    _lists(src, f"fxc_add_effects(TARGET first {common})\n"
                f"fxc_add_effects(TARGET second SOURCES fx/b.fx TARGETS spirv "
                f"INCLUDE_DIRS fx/include DEFINES SCALE=2)", "add_subdirectory(sub)")
    _configure(src, build, fxc_executable())
    assert compiled(ninja(build)) == {("a.fx", "glsl330"), ("b.fx", "spirv"),
                                      ("b.fx", "glsl330")}
    second = build / "second"
    assert {"spirv/b/manifest.json", "spirv/b/T.P.frag.spv", "spirv/b.d"} <= _files(second)
    (second / "spirv" / "b" / "notes.txt").write_text("mine")
    sub = build / "sub" / "subfx"
    assert "glsl330/b/manifest.json" in _files(sub)
    first = _files(build / "first")
    # the second call removed, the first's TARGET renamed, the subdirectory dropped
    _lists(src, f"fxc_add_effects(TARGET renamed {common})")
    assert compiled(ninja(build)) == {("a.fx", "glsl330")}     # ninja reran cmake itself
    assert _files(second) == {"spirv/b/notes.txt"}
    assert not (build / "first").exists()       # the emptied OUTPUT_DIR too, not only its files
    assert _files(build / "renamed") == first
    assert not sub.exists() and (build / "sub").is_dir()   # CMake's folder of sub/ stays
    assert "no work to do" in ninja(build)
    # the record of the module before: FXC_EFFECTS_OUTPUT_DIRS_<TARGET>, read and dropped
    old = build / "old" / "glsl330" / "a"
    old.mkdir(parents=True)
    (old / "T.P.frag.glsl").write_text("stale")
    (old / "manifest.json").write_text('{"generator": "fxc", "files": ["T.P.frag.glsl"]}')
    r = subprocess.run([needs.on_path("cmake"), f"-DFXC_EFFECTS_OUTPUT_DIRS_old:INTERNAL={old}",
                        str(build)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert not (build / "old").exists() and _files(build / "renamed") == first
    assert "FXC_EFFECTS_OUTPUT_DIRS_old" not in (build / "CMakeCache.txt").read_text()


def test_an_unknown_target_is_refused_at_configure_time(tmp_path):
    """`TARGETS glsl330 spriv` configured, then failed only at ninja time (E0707, after
    glsl330's compiles ran). The configure now stops, naming the call, the name and fxc's own
    targets (FxcEffects.cmake asks `fxc --targets`, so the list is not copied into it), in
    the wording of pybuild's config read; nothing is generated."""
    from fxc.back.targets import TARGETS
    src, build = tmp_path / "src", tmp_path / "build"
    _project(src, "glsl330 spriv")
    r = subprocess.run([needs.on_path("cmake"), "-S", str(src), "-B", str(build), "-G", "Ninja",
                        f"-DFXC_EXECUTABLE={fxc_executable()}"], capture_output=True, text=True,
                       timeout=600)
    said = " ".join(r.stderr.split())
    assert r.returncode != 0 and not (build / "build.ninja").exists(), r.stdout + r.stderr
    assert (f"fxc_add_effects(shaders): TARGETS: 'spriv' is not a target (targets: "
            f"{', '.join(TARGETS)}); did you mean 'spirv'?") in said, r.stderr
    _project(src, "glsl330 spirv")                  # the names fxc takes configure
    _configure(src, build, fxc_executable())
