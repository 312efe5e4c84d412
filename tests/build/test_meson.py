"""The README's Meson block with real meson and ninja: configure, build, rebuild exactly the
effects whose include changed, rebuild a deleted shader file's effect only, install the folders;
and the one-file form (-E, -o @OUTPUT@) of the README's prose."""
from __future__ import annotations

import json
import os
import re
import subprocess
from pathlib import Path

import needs
from test_cmake import ALONE, USES, fxc_executable, ninja
from test_cmake import COMMON as CMAKE_COMMON

# test_cmake's effects, their macro the README block's -D QUALITY=2
COMMON, USES, ALONE = (t.replace("SCALE", "QUALITY") for t in (CMAKE_COMMON, USES, ALONE))
BOTH = {(fx, t) for fx in ("water", "sky") for t in ("glsl330", "spirv")}


def readme_meson() -> str:
    text = (Path(__file__).parents[2] / "README.md").read_text()
    return re.search(r"```meson\n(.*?)```", text, re.S).group(1)


def setup(proj: Path) -> Path:
    """``meson setup build --native-file fxc.ini``, fxc named in the native file (the README's
    way to use an fxc that is not on PATH)."""
    (proj / "fxc.ini").write_text(f"[binaries]\nfxc = '{fxc_executable()}'\n")
    build = proj / "build"
    r = subprocess.run([needs.on_path("meson"), "setup", "build", "--native-file", "fxc.ini"],
                       cwd=proj, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    return build


def compiled(log: str) -> set[tuple[str, str]]:
    """(effect, target) of every fxc compile ninja ran."""
    return {(m.group(1), m.group(2))
            for m in re.finditer(r" compile \.\./fx/(\w+)\.fx --all -T (\w+)", log)}


def test_the_readme_meson_block(tmp_path):
    (tmp_path / "fx" / "include").mkdir(parents=True)
    common = tmp_path / "fx" / "include" / "common.fxh"
    common.write_text(COMMON)
    (tmp_path / "fx" / "include" / "other.fxh").write_text("static const float K = 0.5;\n")
    (tmp_path / "fx" / "water.fx").write_text(USES)
    (tmp_path / "fx" / "sky.fx").write_text(ALONE)
    (tmp_path / "meson.build").write_text(readme_meson())
    build = setup(tmp_path)
    assert compiled(ninja(build)) == BOTH
    m = json.loads((build / "water-spirv" / "manifest.json").read_text())
    assert m["files"] == ["T.P.vert.spv", "T.P.frag.spv"] and m["target"] == "spirv"
    assert (build / "water-spirv" / "T.P.frag.spv").read_bytes()[:4] == b"\x03\x02\x23\x07"
    assert (build / "sky-glsl330" / "T.P.frag.glsl").read_text().startswith("#version 330 core")
    assert "no work to do" in ninja(build)

    # an include changes: exactly the effects that include it, for both targets
    common.write_text(COMMON.replace("* QUALITY", "* QUALITY * 0.5"))
    assert compiled(ninja(build)) == {("water", "glsl330"), ("water", "spirv")}
    assert "no work to do" in ninja(build)
    # touched without a change: the same compiles run; no file and no folder changes (the
    # folder is the target's output, and Meson's rule restats it)
    folder = build / "water-glsl330"
    before = (folder.stat().st_mtime_ns, (folder / "T.P.frag.glsl").stat().st_mtime_ns)
    os.utime(common)
    assert compiled(ninja(build)) == {("water", "glsl330"), ("water", "spirv")}
    assert (folder.stat().st_mtime_ns, (folder / "T.P.frag.glsl").stat().st_mtime_ns) == before
    assert "no work to do" in ninja(build)
    os.utime(tmp_path / "fx" / "include" / "other.fxh")
    assert compiled(ninja(build)) == {("sky", "glsl330"), ("sky", "spirv")}

    # a deleted shader file is made again, by its own command only
    lost = build / "sky-spirv" / "T.P.frag.spv"
    good = lost.read_bytes()
    lost.unlink()
    assert compiled(ninja(build)) == {("sky", "spirv")}
    assert lost.read_bytes() == good
    assert "no work to do" in ninja(build)

    # installed as folders, every file the manifest lists and the manifest
    r = subprocess.run([needs.on_path("meson"), "install", "-C", str(build), "--no-rebuild",
                        "--destdir", str(tmp_path / "dest")], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    shaders = next((tmp_path / "dest").rglob("shaders"))
    assert shaders.relative_to(tmp_path / "dest").parts[-3:] == ("share", "game", "shaders")
    for fx, t in BOTH:
        got = sorted(p.name for p in (shaders / f"{fx}-{t}").iterdir())
        listed = json.loads((build / f"{fx}-{t}" / "manifest.json").read_text())["files"]
        assert got == sorted([*listed, "manifest.json"])


ONE_FILE = """project('game', meson_version: '>=1.0')
fxc = find_program('fxc')
custom_target(input: 'fx/water.fx', output: 'water.ps.spv', depfile: 'water.ps.spv.d',
command: [fxc, 'compile', '@INPUT@', '-T', 'ps_3_0', '-E', 'PS', '--lang', 'spirv', '-o',
'@OUTPUT@', '-MD', '-MF', '@DEPFILE@', '-q'], build_by_default: true)
custom_target(input: 'fx/water.fx', output: 'water_ps.h', depfile: 'water_ps.h.d',
command: [fxc, 'compile', '@INPUT@', '-T', 'ps_3_0', '-E', 'PS', '--lang', 'spirv', '--Fh',
'@OUTPUT@', '-MD', '-MF', '@DEPFILE@', '-q'], build_by_default: true)
"""


def test_one_entry_point_as_one_file(tmp_path):
    """The README's -E form (its words, in a meson.build): one file, rebuilt when its include
    changes, its mtime kept when the bytes are the same; and --Fh @OUTPUT@, a C header."""
    readme = " ".join((Path(__file__).parents[2] / "README.md").read_text().split())
    call = " ".join(ONE_FILE.split("\n")[2:5]).replace(", build_by_default: true)", ")")
    assert f"`{call}`" in readme
    (tmp_path / "fx").mkdir()
    common = tmp_path / "fx" / "common.fxh"
    common.write_text(COMMON.replace("QUALITY", "2"))
    (tmp_path / "fx" / "water.fx").write_text(USES)
    (tmp_path / "meson.build").write_text(ONE_FILE)
    build = setup(tmp_path)
    assert ninja(build).count("compile ../fx/water.fx -T ps_3_0 -E PS") == 2
    out = build / "water.ps.spv"
    assert out.read_bytes()[:4] == b"\x03\x02\x23\x07"
    assert "const uint32_t g_PS[] = {" in (build / "water_ps.h").read_text()
    assert "no work to do" in ninja(build)
    before = out.stat().st_mtime_ns
    os.utime(common)
    assert "compile ../fx/water.fx" in ninja(build)
    assert out.stat().st_mtime_ns == before
    assert "no work to do" in ninja(build)
