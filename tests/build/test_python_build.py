"""The setuptools build step (fxc/build/pybuild.py): a tiny package lists .fx sources under
[tool.fxc] and ``pip wheel`` (offline: no index, no build isolation) puts the compiled
shaders in its wheel."""
from __future__ import annotations

import json
import posixpath
import subprocess
import sys
import zipfile

import pytest

PYPROJECT = """[build-system]
requires = ["setuptools>=70.1", "fxc"]
build-backend = "setuptools.build_meta"

[project]
name = "demo-shaders"
version = "0.1"

[tool.setuptools]
packages = ["demo"]

[tool.fxc]
sources = ["demo/shaders/*.fx"]
targets = ["glsl330", "spirv"]
output = "demo/compiled"
include-dirs = ["demo/shaders/include"]
defines = ["SCALE=2"]
"""
FX = """#include "tint.fxh"
float4 PS() : COLOR { return Tint * SCALE; }
technique Main { pass P { PixelShader = compile ps_2_0 PS(); } }
"""


def pip_wheel(project, out, quiet: str = "-q") -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation",
                           "--no-index", "--no-deps", quiet, "-w", str(out), str(project)],
                          capture_output=True, text=True, timeout=600, cwd=project)


def sources_in_wheel(z: zipfile.ZipFile, manifest: str) -> str:
    """Where a manifest's ``source`` points, as a name in the wheel (.. resolved)."""
    source = json.loads(z.read(manifest))["source"]
    return posixpath.normpath(posixpath.join(posixpath.dirname(manifest), source))


def test_the_wheel_ships_the_sources_its_manifests_name_without_a_warning(tmp_path):
    """A new-user trial: the wheel's manifests had "source":
    "../../../../../../demo/shaders/glow.fx", relative to the build tree (above site-packages
    once installed), and the build printed setuptools' "Package 'demo.shaders' is absent from
    the `packages` configuration" for the .fx files it shipped. The sources ship as package
    data, listed (the runtime can load them, the manifest names them), and the manifest's
    source is the shipped file's path relative to the manifest."""
    proj = make_project(tmp_path)
    r = pip_wheel(proj, tmp_path / "dist", quiet="-v")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "absent from the `packages`" not in r.stdout + r.stderr, r.stdout + r.stderr
    assert "would be ignored" not in r.stdout + r.stderr
    [whl] = list((tmp_path / "dist").glob("*.whl"))
    with zipfile.ZipFile(whl) as z:
        names = set(z.namelist())
        assert {"demo/shaders/glow.fx", "demo/shaders/include/tint.fxh"} <= names
        for target in ("glsl330", "spirv"):
            m = f"demo/compiled/{target}/glow/manifest.json"
            assert json.loads(z.read(m))["source"] == "../../../shaders/glow.fx"
            assert sources_in_wheel(z, m) == "demo/shaders/glow.fx"


def make_project(tmp_path, fx: str = FX):
    proj = tmp_path / "proj"
    (proj / "demo" / "shaders" / "include").mkdir(parents=True)
    (proj / "demo" / "__init__.py").write_text("")
    (proj / "demo" / "shaders" / "include" / "tint.fxh").write_text("float4 Tint;\n")
    (proj / "demo" / "shaders" / "glow.fx").write_text(fx)
    (proj / "pyproject.toml").write_text(PYPROJECT)
    return proj


def test_pip_wheel_contains_the_compiled_shaders(tmp_path):
    proj = make_project(tmp_path)
    r = pip_wheel(proj, tmp_path / "dist")
    assert r.returncode == 0, r.stdout + r.stderr
    [whl] = list((tmp_path / "dist").glob("demo_shaders-0.1-*.whl"))
    with zipfile.ZipFile(whl) as z:
        names = set(z.namelist())
        assert {"demo/compiled/glsl330/glow/Main.P.frag.glsl",
                "demo/compiled/spirv/glow/Main.P.frag.spv",
                "demo/compiled/spirv/glow/manifest.json"} <= names, sorted(names)
        assert z.read("demo/compiled/spirv/glow/Main.P.frag.spv")[:4] == b"\x03\x02\x23\x07"
        m = json.loads(z.read("demo/compiled/glsl330/glow/manifest.json"))
        assert m["programs"][0]["technique"] == "Main"
        assert "Main.P.frag.glsl" in m["files"]


def test_a_broken_effect_fails_the_build(tmp_path):
    proj = make_project(tmp_path, FX.replace("Tint * SCALE", "Tint * nope"))
    r = pip_wheel(proj, tmp_path / "dist")
    assert r.returncode != 0
    assert "error[E0" in r.stdout + r.stderr and "could not compile" in r.stdout + r.stderr
    assert not list((tmp_path / "dist").glob("*.whl"))
    # the diagnostic names the effect as the project spells it, not by its absolute path
    assert "demo/shaders/glow.fx:2:" in r.stderr + r.stdout
    assert f"{proj}/demo/shaders/glow.fx" not in r.stderr + r.stdout


def test_a_misspelt_key_is_an_error(tmp_path, monkeypatch):
    """`include_dirs = [...]` (for include-dirs) was ignored: the build then failed on a
    missing include, with the misspelling nowhere."""
    import pytest
    from fxc.build.pybuild import compile_sources
    proj = make_project(tmp_path)
    monkeypatch.chdir(proj)
    cfg = {"sources": ["demo/shaders/*.fx"], "output": "demo/compiled",
           "include_dirs": ["demo/shaders/include"]}
    with pytest.raises(RuntimeError, match=r"\[tool.fxc\] has no key 'include_dirs' "
                                           r"\(keys: .*\); did you mean 'include-dirs'\?"):
        compile_sources(str(proj), cfg, str(tmp_path / "lib"))
    assert not (tmp_path / "lib").exists()


def test_an_unknown_target_is_an_error_at_config_read(tmp_path, monkeypatch):
    """`targets = ["glsl330", "spriv"]` was caught only at spriv's compile, after glsl330's
    had run, and said "could not compile ... for spriv": the table's key and its choices
    were nowhere. Now the table is refused before any compile, the build (pip wheel) too."""
    from fxc.build.pybuild import compile_sources
    proj = make_project(tmp_path)
    monkeypatch.chdir(proj)
    cfg = {"sources": ["demo/shaders/*.fx"], "output": "demo/compiled",
           "targets": ["glsl330", "spriv"], "include-dirs": ["demo/shaders/include"],
           "defines": ["SCALE=2"]}
    with pytest.raises(RuntimeError, match=r"\[tool.fxc\] targets: 'spriv' is not a target "
                                           r"\(targets: glsl330, glsl450, essl300, spirv, wgsl, "
                                           r"msl\); did you mean 'spirv'\?"):
        compile_sources(str(proj), cfg, str(tmp_path / "lib"))
    assert not (tmp_path / "lib").exists()               # nothing was compiled
    (proj / "pyproject.toml").write_text(PYPROJECT.replace('"spirv"]', '"ps_3_0"]'))
    r = pip_wheel(proj, tmp_path / "dist")
    assert r.returncode != 0
    assert "[tool.fxc] targets: 'ps_3_0' is not a target (targets: glsl330," in r.stderr, \
        r.stdout + r.stderr
    assert "could not compile" not in r.stdout + r.stderr
    assert not list((tmp_path / "dist").glob("*.whl"))


def test_an_effect_renamed_or_a_target_dropped_leaves_no_stale_shaders_in_the_wheel(tmp_path):
    """pip builds in the project, and setuptools keeps build/lib between builds: the shaders
    of an effect renamed since (glow.fx -> shine.fx), and of a target no longer listed, were
    packed into the next wheel beside the new ones."""
    proj = make_project(tmp_path)
    assert pip_wheel(proj, tmp_path / "dist1").returncode == 0
    (proj / "demo" / "shaders" / "glow.fx").rename(proj / "demo" / "shaders" / "shine.fx")
    (proj / "pyproject.toml").write_text(PYPROJECT.replace('["glsl330", "spirv"]',
                                                           '["glsl330"]'))
    r = pip_wheel(proj, tmp_path / "dist2")
    assert r.returncode == 0, r.stdout + r.stderr
    [whl] = list((tmp_path / "dist2").glob("*.whl"))
    with zipfile.ZipFile(whl) as z:
        compiled = sorted(n for n in z.namelist() if n.startswith("demo/compiled/"))
    assert compiled == [f"demo/compiled/glsl330/shine/{n}" for n in
                        ("Main.P.frag.glsl", "Main.P.vert.glsl", "manifest.json")], compiled


def test_only_fxc_outputs_are_removed_as_stale(tmp_path, monkeypatch):
    """What the build folder holds beside fxc's effect folders (a file of the package's own, a
    folder without fxc's manifest) stays; an effect folder this build wrote is kept whole."""
    from fxc.build.pybuild import compile_sources
    proj = make_project(tmp_path)
    monkeypatch.chdir(proj)
    lib = tmp_path / "lib"
    cfg = {"sources": ["demo/shaders/*.fx"], "output": "demo/compiled",
           "include-dirs": ["demo/shaders/include"], "defines": ["SCALE=2"]}
    compile_sources(str(proj), cfg, str(lib))
    own = lib / "demo" / "compiled" / "glsl330" / "notes"
    own.mkdir()
    (own / "manifest.json").write_text('{"files": ["x.txt"]}')   # not fxc's: no generator
    (own / "x.txt").write_text("mine\n")
    (lib / "demo" / "compiled" / "README.txt").write_text("mine\n")
    old = lib / "demo" / "compiled" / "glsl330" / "old"
    old.mkdir()
    (old / "Main.P.frag.glsl").write_text("stale")
    (old / "extra.txt").write_text("not listed: kept")
    (old / "manifest.json").write_text('{"generator": "fxc", "files": ["Main.P.frag.glsl"]}')
    compile_sources(str(proj), cfg, str(lib))
    assert (own / "x.txt").read_text() == "mine\n" and (own / "manifest.json").is_file()
    assert (lib / "demo" / "compiled" / "README.txt").is_file()
    assert sorted(p.name for p in old.iterdir()) == ["extra.txt"]
    glow = lib / "demo" / "compiled" / "glsl330" / "glow"
    assert sorted(p.name for p in glow.iterdir()) == ["Main.P.frag.glsl", "Main.P.vert.glsl",
                                                      "manifest.json"]


def test_two_sources_of_one_name_are_an_error(tmp_path, monkeypatch):
    """Outputs are named by the effect's file name: shaders/a/glow.fx and shaders/b/glow.fx
    wrote one folder, the second compile silently replacing the first's shaders."""
    import pytest
    from fxc.build.pybuild import compile_sources
    proj = make_project(tmp_path)
    for sub in ("a", "b"):
        (proj / "demo" / "shaders" / sub).mkdir()
        (proj / "demo" / "shaders" / sub / "glow.fx").write_text(FX)
    monkeypatch.chdir(proj)
    cfg = {"sources": ["demo/shaders/**/*.fx"], "output": "demo/compiled",
           "include-dirs": ["demo/shaders/include"], "defines": ["SCALE=2"]}
    with pytest.raises(RuntimeError, match=r"\[tool.fxc\] sources: demo/shaders/a/glow.fx and "
                                           r"demo/shaders/b/glow.fx would both write "
                                           r"demo/compiled/<target>/glow"):
        compile_sources(str(proj), cfg, str(tmp_path / "lib"))
    assert not (tmp_path / "lib").exists()


def test_the_sdist_carries_the_effects_and_a_wheel_builds_from_it(tmp_path):
    """``python -m build`` (and pip installing an sdist) builds the wheel from the sdist, which
    held no .fx file: the build then failed, "sources: 'demo/shaders/*.fx' matches no file".
    The sdist lists every file the compile reads: the sources and each include they reach
    (not other files of the include folder)."""
    import tarfile
    proj = make_project(tmp_path)
    (proj / "demo" / "shaders" / "include" / "unused.fxh").write_text("float4 Unused;\n")
    r = subprocess.run([sys.executable, "-c", "import setuptools.build_meta as b; "
                        "print(b.build_sdist('sdist'))"], capture_output=True, text=True,
                       timeout=600, cwd=proj)
    assert r.returncode == 0, r.stdout + r.stderr
    [sdist] = list((proj / "sdist").glob("*.tar.gz"))
    with tarfile.open(sdist) as t:
        names = {n.split("/", 1)[1] for n in t.getnames() if "/" in n}
    assert {"demo/shaders/glow.fx", "demo/shaders/include/tint.fxh"} <= names, sorted(names)
    assert "demo/shaders/include/unused.fxh" not in names
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-build-isolation",
                        "--no-index", "--no-deps", "-q", "-w", str(tmp_path / "dist"),
                        str(sdist)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    [whl] = list((tmp_path / "dist").glob("*.whl"))
    with zipfile.ZipFile(whl) as z:
        assert "demo/compiled/spirv/glow/manifest.json" in z.namelist()


def pip_install_editable(project, prefix, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                           "--no-index", "--no-deps", "-q", "--prefix", str(prefix), *extra,
                           "-e", str(project)], capture_output=True, text=True, timeout=600,
                          cwd=project)


_READ_BACK = """import importlib.resources, site, sys
site.addsitedir(sys.argv[1])              # the prefix's site-packages, its .pth files too
import demo
c = importlib.resources.files("demo") / "compiled"
print((c / "spirv" / "glow" / "Main.P.frag.spv").read_bytes()[:4].hex())
print((c / "glsl330" / "glow" / "manifest.json").read_text())
"""


@pytest.mark.parametrize("mode", ["lenient", "strict"])
def test_an_editable_install_gets_the_compiled_shaders(tmp_path, mode):
    """`pip install -e` ran no compile (setuptools builds an editable wheel into a folder it
    drops, and lists only what build_py maps): the package had no shaders. As setuptools'
    contract for build steps asks (setuptools/command/build.py SubCommand: files that sit
    beside the modules are made in place in editable mode, and get_output_mapping names
    them), they are compiled into the project's package folder: the lenient install imports
    the package from there, the strict one links each file."""
    import sysconfig
    proj = make_project(tmp_path)
    prefix = tmp_path / "prefix"
    extra = ["--config-settings", "editable_mode=strict"] if mode == "strict" else []
    r = pip_install_editable(proj, prefix, *extra)
    assert r.returncode == 0, r.stdout + r.stderr
    site_dir = sysconfig.get_path("purelib", vars={"base": str(prefix),
                                                   "platbase": str(prefix)})
    r = subprocess.run([sys.executable, "-c", _READ_BACK, site_dir], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    head, manifest = r.stdout.split("\n", 1)
    assert head == "03022307"
    assert json.loads(manifest)["programs"][0]["technique"] == "Main"
    assert (proj / "demo" / "compiled" / "glsl330" / "glow" / "Main.P.frag.glsl").is_file()


def test_a_broken_effect_fails_an_editable_install(tmp_path):
    """setuptools runs a customised build_py of an editable install inside `except Exception`
    and turns its failure into a warning: a broken effect installed 'successfully'."""
    proj = make_project(tmp_path, FX.replace("Tint * SCALE", "Tint * nope"))
    r = pip_install_editable(proj, tmp_path / "prefix")
    assert r.returncode != 0
    assert "demo/shaders/glow.fx:2:" in r.stdout + r.stderr
    assert "could not compile demo/shaders/glow.fx for glsl330" in r.stdout + r.stderr


def test_in_place_follows_the_package_dir():
    """In an editable install the shaders go where the package's own files are: a src layout
    or a package-dir entry moves ``output`` with its package."""
    from fxc.build.pybuild import in_place
    src_layout = {"": "src", "demo": "src/demo", "demo.sub": "src/demo/sub"}.__getitem__
    assert in_place(src_layout, ["demo", "demo.sub"], "demo/compiled") == "src/demo/compiled"
    assert in_place(src_layout, ["demo", "demo.sub"], "demo/sub/gl") == "src/demo/sub/gl"
    assert in_place(src_layout, ["demo"], "shaders") == "src/shaders"      # no package
    moved = {"": "", "demo": "lib/demo"}.__getitem__
    assert in_place(moved, ["demo"], "demo/compiled") == "lib/demo/compiled"


def make_src_layout(tmp_path, output: str):
    """make_project's package in a src layout (src/demo, [tool.setuptools] package-dir)."""
    proj = make_project(tmp_path)
    (proj / "src").mkdir()
    (proj / "demo").rename(proj / "src" / "demo")
    (proj / "pyproject.toml").write_text(
        PYPROJECT.replace('packages = ["demo"]', 'packages = ["demo"]\npackage-dir = {"" = "src"}')
        .replace('"demo/shaders', '"src/demo/shaders')
        .replace('output = "demo/compiled"', f'output = "{output}"'))
    return proj


def test_a_src_layout_output_spelled_from_the_project_is_an_error(tmp_path):
    """With sources = ["src/demo/shaders/*.fx"] (project paths) a src layout user wrote
    output = "src/demo/compiled" (a project path too) and got a wheel with the shaders at
    src/demo/compiled/..., a top-level 'src' folder in site-packages, none in the package:
    output is the folder in the wheel, and the error gives that spelling."""
    proj = make_src_layout(tmp_path, "src/demo/compiled")
    r = pip_wheel(proj, tmp_path / "dist")
    assert r.returncode != 0, r.stdout + r.stderr
    assert "[tool.fxc] output 'src/demo/compiled' is the project's folder of package 'demo'" \
           in r.stdout + r.stderr, r.stdout + r.stderr
    assert "output = \"demo/compiled\"" in r.stdout + r.stderr
    assert not list((tmp_path / "dist").glob("*.whl"))
    # spelled as the folder in the wheel, it builds, the shaders in the package
    (proj / "pyproject.toml").write_text((proj / "pyproject.toml").read_text()
                                         .replace('"src/demo/compiled"', '"demo/compiled"'))
    r = pip_wheel(proj, tmp_path / "dist")
    assert r.returncode == 0, r.stdout + r.stderr
    [whl] = list((tmp_path / "dist").glob("*.whl"))
    with zipfile.ZipFile(whl) as z:
        names = z.namelist()
        source = sources_in_wheel(z, "demo/compiled/spirv/glow/manifest.json")
    assert source == "demo/shaders/glow.fx" and source in names    # src/demo/shaders/glow.fx
    assert "demo/compiled/spirv/glow/manifest.json" in names
    assert not [n for n in names if n.startswith("src/")], names


def test_misplaced_output_names_the_wheel_folder():
    from fxc.build.pybuild import misplaced_output
    src_layout = {"": "src", "demo": "src/demo", "demo.sub": "src/demo/sub"}.__getitem__
    pkgs = ["demo", "demo.sub"]
    assert misplaced_output(src_layout, pkgs, "src/demo/compiled") == ("demo", "demo/compiled")
    assert misplaced_output(src_layout, pkgs, "src/demo/sub/gl") == ("demo.sub", "demo/sub/gl")
    assert misplaced_output(src_layout, pkgs, "src/demo") == ("demo", "demo")
    assert misplaced_output(src_layout, pkgs, "demo/compiled") is None
    assert misplaced_output(src_layout, pkgs, "src/demox/compiled") is None
    flat = {"": "", "demo": "demo"}.__getitem__
    assert misplaced_output(flat, ["demo"], "demo/compiled") is None


def test_options_pass_more_of_fxc_compiles_options(tmp_path, monkeypatch):
    """[tool.fxc] options: -W makes a warning fail the build (it was not sayable: no key), /Zpr
    packs matrices row_major (a float4x3 takes 4 registers); an option that says what is
    written where is refused, naming it."""
    import json

    import pytest
    from fxc.build.pybuild import compile_sources
    proj = make_project(tmp_path)
    monkeypatch.chdir(proj)
    cfg = {"sources": ["demo/shaders/*.fx"], "output": "demo/compiled",
           "include-dirs": ["demo/shaders/include"], "defines": ["SCALE=2"]}
    (proj / "demo" / "shaders" / "m.fx").write_text(
        "float4x3 M;\nfloat4 PS(float4 p : TEXCOORD0) : COLOR { return float4(mul(p, M), 1); }\n"
        "technique Main { pass P { PixelShader = compile ps_3_0 PS(); } }\n")

    def registers(lib):
        [prog] = json.loads((lib / "demo" / "compiled" / "glsl330" / "m" / "manifest.json")
                            .read_text())["programs"]
        return {u["parameter"]: u["d3d"]["registers"] for u in prog["uniforms"]}["M"]
    compile_sources(str(proj), cfg, str(tmp_path / "col"))
    compile_sources(str(proj), {**cfg, "options": ["/Zpr"]}, str(tmp_path / "row"))
    assert registers(tmp_path / "col")[1] == 3 and registers(tmp_path / "row")[1] == 4
    (proj / "demo" / "shaders" / "w.fx").write_text(
        "float4 PS() : COLOR { float3 c = float4(1, 1, 1, 1); return float4(c, 1); }\n"
        "technique Main { pass P { PixelShader = compile ps_3_0 PS(); } }\n")
    compile_sources(str(proj), cfg, str(tmp_path / "warn"))        # a warning: built
    with pytest.raises(RuntimeError, match="fxc could not compile demo/shaders/w.fx"):
        compile_sources(str(proj), {**cfg, "options": ["-W"]}, str(tmp_path / "werror"))
    (proj / "o.rsp").write_text("-o elsewhere\n")
    for bad in (["-o", "x"], ["/Fodir"], ["--all"], ["-T", "spirv"], ["--target=spirv"],
                ["-Tspirv"], ["-oDIR"], ["--out=x"], ["--lis=x"], ["-j4"], ["@o.rsp"],
                ["other.fx"], ["--", "other.fx"], ["--no-such"]):
        with pytest.raises(RuntimeError, match=r"\[tool.fxc\] options"):
            compile_sources(str(proj), {**cfg, "options": bad}, str(tmp_path / "bad"))
    assert not (tmp_path / "bad").exists() and not (proj / "elsewhere").exists()
    # a value that looks like an fxc.exe option is a value
    (proj / "Fonts").mkdir()
    compile_sources(str(proj), {**cfg, "options": ["--allow-path", str(proj / "Fonts")]},
                    str(tmp_path / "ok"))
