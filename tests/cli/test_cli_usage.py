"""The product as a newcomer uses it: the CLI on good and bad input, the README's Python API.

Each test pins a bug found by trying the product (QA): bad input gets a clear E-code message,
exit 1, no traceback and no file left behind; outputs are ordinary files; the runtime keeps
rendering correctly when its process holds another GL context.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

import numpy as np
import pytest

from fxc.cli import main as fxc_main
from fxc.diagnostics import FxcError
from runcli import fxc as run_cli

ROOT = Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "samples"

CONSTANT_FX = """
float4x4 matWVP : WorldViewProjection;
float4 tint = {0.25, 0.5, 0.75, 1.0};
float4 VS(float4 p : POSITION) : POSITION { return mul(p, matWVP); }
float4 PS() : COLOR { return tint; }
technique Main { pass p0 { VertexShader = compile vs_2_0 VS(); PixelShader = compile ps_2_0 PS(); } }
"""



@pytest.fixture
def constant_fx(tmp_path: Path) -> Path:
    p = tmp_path / "constant.fx"
    p.write_text(CONSTANT_FX)
    return p


def assert_clean_error(rc: int, err: str, code: str) -> None:
    assert rc == 1, err
    assert f"error[{code}]" in err, err
    assert "Traceback" not in err and "internal error" not in err, err


# --- the GL context ------------------------------------------------------------------------

def test_render_is_right_after_another_context_is_made(constant_fx: Path) -> None:
    """A second moderngl context in the process (a test helper, a host app) used to receive
    the runtime's raw GL calls: the next render came back black. Expected: the constant
    colour 'tint' at the sphere's centre (8-bit frame buffer: 1/255 tolerance)."""
    import moderngl

    from fxc.runtime import Runtime
    rt = Runtime()
    fx = rt.load(constant_fx)
    before = fx.technique("Main").render(size=(16, 16))
    other = moderngl.create_standalone_context(backend="egl")
    try:
        after = fx.technique("Main").render(size=(16, 16))
        # ... and the host's context is current again afterwards: its own clear lands in its
        # own framebuffer (1, 0, 0, 1), not in the runtime's context.
        fbo = other.framebuffer(color_attachments=[other.texture((2, 2), 4, dtype="f4")])
        fbo.use()
        fbo.clear(1.0, 0.0, 0.0, 1.0)
        host = np.frombuffer(fbo.read(components=4, dtype="f4"), np.float32).reshape(2, 2, 4)
    finally:
        other.release()
    assert np.array_equal(host, np.tile([1.0, 0.0, 0.0, 1.0], (2, 2, 1)))
    want = np.array([0.25, 0.5, 0.75, 1.0])
    assert np.allclose(before[8, 8], want, atol=1 / 255)
    assert np.allclose(after[8, 8], want, atol=1 / 255)
    assert np.array_equal(before, after)


# --- writing images ------------------------------------------------------------------------

def _only(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir())


def test_unknown_image_extension_is_refused_before_rendering(tmp_path: Path, constant_fx: Path) -> None:
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.xyz", "--size", "8x8")
    assert_clean_error(rc, err, "E0616")
    assert "'.xyz'" in err and ".fxc-" not in err       # names the user's file, not a temp file
    assert _only(tmp_path) == ["constant.fx"]


@pytest.mark.parametrize("where", ["under_a_file", "a_folder"])
def test_unwritable_output_is_an_error_not_a_crash(tmp_path: Path, constant_fx: Path,
                                                   where: str) -> None:
    (tmp_path / "afile").write_text("x")
    (tmp_path / "adir").mkdir()
    out = tmp_path / ("afile/x.png" if where == "under_a_file" else "adir")
    rc, stdout, err = run_cli("render", constant_fx, "-o", out, "--size", "8x8")
    assert_clean_error(rc, err, "E0616")
    assert "wrote" not in stdout                          # checked before rendering
    assert _only(tmp_path) == ["adir", "afile", "constant.fx"]
    assert _only(tmp_path / "adir") == []


def test_write_image_errors_leave_nothing(tmp_path: Path) -> None:
    from fxc.runtime.textures import write_image
    (tmp_path / "afile").write_text("x")
    with pytest.raises(FxcError) as e:
        write_image(str(tmp_path / "afile" / "x.png"), np.zeros((2, 2, 4), np.float32))
    assert "E0616" in str(e.value)
    with pytest.raises(FxcError):
        write_image(str(tmp_path / "x.nope"), np.zeros((2, 2, 4), np.float32))
    assert _only(tmp_path) == ["afile"]


def test_images_are_ordinary_files(tmp_path: Path) -> None:
    """mkstemp makes 0600 files: an image written for others (a build, a web page) could not
    be read by them. Expected: 0666 & ~umask."""
    from fxc.runtime.textures import write_image
    old = os.umask(0o022)
    try:
        write_image(str(tmp_path / "x.png"), np.ones((2, 2, 4), np.float32))
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "x.png").stat().st_mode) == 0o644


# --- command-line mistakes -----------------------------------------------------------------

def test_unknown_technique_names_the_ones_there_are(tmp_path: Path, constant_fx: Path) -> None:
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.png", "--technique", "Nope")
    assert_clean_error(rc, err, "E0612")
    assert "techniques: Main" in err
    assert ":1:1:" not in err          # a command-line mistake has no place in the file


def test_unknown_parameter_names_the_ones_there_are(tmp_path: Path, constant_fx: Path) -> None:
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.png", "--set", "nope=1")
    assert_clean_error(rc, err, "E0614")
    assert "'nope'" in err and "tint" in err and ":1:1:" not in err


def test_unknown_texture_name_is_an_error(tmp_path: Path, constant_fx: Path) -> None:
    """--texture with a name no effect has used to be ignored silently."""
    img = tmp_path / "t.png"
    from fxc.runtime.textures import write_image
    write_image(str(img), np.ones((2, 2, 4), np.float32))
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.png", "--texture", f"foo={img}")
    assert_clean_error(rc, err, "E0604")
    assert "'foo'" in err
    assert not (tmp_path / "x.png").exists()


def test_frames_zero_is_refused(tmp_path: Path, constant_fx: Path) -> None:
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.png", "--frames", "0")
    assert_clean_error(rc, err, "E0605")


@pytest.mark.parametrize("size", ["0x0", "abc", "10x", "99999x2"])
def test_bad_size(tmp_path: Path, constant_fx: Path, size: str) -> None:
    rc, _, err = run_cli("render", constant_fx, "-o", tmp_path / "x.png", "--size", size)
    assert_clean_error(rc, err, "E0605")


def test_demo_of_a_missing_folder(tmp_path: Path) -> None:
    rc, _, err = run_cli("demo", tmp_path / "nope", "-o", tmp_path / "out")
    assert_clean_error(rc, err, "E0613")
    assert not (tmp_path / "out").exists()


def test_demo_into_an_unwritable_place_fails_before_rendering(tmp_path: Path) -> None:
    (tmp_path / "afile").write_text("x")
    rc, stdout, err = run_cli("demo", SAMPLES, "-o", tmp_path / "afile")
    assert_clean_error(rc, err, "E0616")
    assert "rendered" not in stdout


# --- fxc info --registers ------------------------------------------------------------------

def test_register_map_says_which_stage(capsys: pytest.CaptureFixture[str]) -> None:
    """D3D9 vertex and pixel shaders have separate constant files: bloom's BrightPass has
    ViewportPixelSize in vs c0 and BloomThreshold in ps c0; without a stage column the map
    read as two parameters in one register."""
    rc = fxc_main(["info", str(SAMPLES / "bloom.fx"), "--registers"])
    out = capsys.readouterr().out
    assert rc == 0
    rows = [[c.strip() for c in line.split("│")[1:-1]] for line in out.splitlines()
            if line.startswith("│") and "Bloom/BrightPass" in line]
    got = {(r[1], r[2], r[4]) for r in rows if len(r) == 5}
    assert ("ps", "BloomThreshold", "c0") in got
    assert ("vs", "ViewportPixelSize", "c0") in got


# --- README -------------------------------------------------------------------------------

def test_readme_python_example_runs_verbatim(monkeypatch: pytest.MonkeyPatch) -> None:
    """The README's Python block, run from the repository root as written; the sphere's centre
    must be the lit material colour (red dominant), the corner the clear colour (0)."""
    text = (ROOT / "README.md").read_text()
    block = text.split("```python\n", 1)[1].split("```", 1)[0]
    monkeypatch.chdir(ROOT)
    scope: dict = {}
    exec(compile(block, "README.md", "exec"), scope)
    image = scope["image"]
    assert image.shape == (256, 256, 4) and image.dtype == np.float32
    centre = image[128, 128]
    assert centre[0] > 2 * centre[1] and centre[3] == 1.0
    assert np.all(image[0, 0] == 0)
    assert scope["program"].fragment.code.startswith("#version 330")


# --- inputs that are not effects -----------------------------------------------------------

@pytest.mark.parametrize("command", ["check", "info", "render"])
def test_a_scene_file_given_to_check_is_named_as_such(tmp_path: Path, command: str) -> None:
    if command == "render":
        # render takes scenes; the binary case is the one to test there
        png = SAMPLES / "textures" / "test_image.png"
        rc, _, err = run_cli("render", png, "-o", tmp_path / "x.png")
        assert_clean_error(rc, err, "E0001")
        assert "not a text file" in err and "\\udc" not in err
        return
    rc, _, err = run_cli(command, SAMPLES / "phong.toml")
    assert_clean_error(rc, err, "E0001")
    assert "scene file" in err and "fxc render" in err
    assert "#Per" not in err                    # not read as preprocessor lines


def test_binary_and_utf16_inputs(tmp_path: Path) -> None:
    garbage = tmp_path / "g.fx"
    garbage.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR" + bytes(range(256)))
    rc, _, err = run_cli("check", garbage)
    assert_clean_error(rc, err, "E0001")
    assert "binary" in err and "\\udc" not in err
    u16 = tmp_path / "u.fx"
    u16.write_bytes("float4 PS() : COLOR { return 1; }\n".encode("utf-16"))
    rc, _, err = run_cli("check", u16)
    assert_clean_error(rc, err, "E0001")
    assert "UTF-16" in err


def test_latin1_comments_are_still_read(tmp_path: Path) -> None:
    """Legacy effects carry ANSI (cp1252) comments: they must not be taken for binary."""
    p = tmp_path / "l.fx"
    p.write_bytes(b"// ilumina\xe7\xe3o\nfloat4 PS() : COLOR { return 1; }\n"
                  b"technique T { pass P { PixelShader = compile ps_2_0 PS(); } }\n")
    rc, out, err = run_cli("check", p)
    assert rc == 0, err
    assert "ok (1 technique," in out


# --- scene files ---------------------------------------------------------------------------

def _scene(tmp_path: Path, body: str) -> Path:
    p = tmp_path / "s.toml"
    p.write_text(body + f'\n[[objects]]\nmesh = "cube"\neffect = "{SAMPLES / "phong.fx"}"\n')
    return p


@pytest.mark.parametrize("body, line, words", [
    ("[output]\nsize = [0, -1]", 2, "1..16384"),          # was ZeroDivisionError
    ('[camera]\nfov_y = "wide"', 2, "between 0 and 180"),  # was ValueError
    ("[camera]\nnear = 5.0\nfar = 1.0", 3, "> near"),
    ("lights = 3", 1, "array of tables"),                   # was AttributeError
])
def test_bad_scene_values_are_located(tmp_path: Path, body: str, line: int, words: str) -> None:
    p = _scene(tmp_path, body)
    rc, _, err = run_cli("render", p, "-o", tmp_path / "x.png")
    assert_clean_error(rc, err, "E0613")
    assert f"s.toml:{line}:" in err and words in err


def test_scene_error_points_at_the_right_object(tmp_path: Path) -> None:
    fx = SAMPLES / "phong.fx"
    p = tmp_path / "s.toml"
    p.write_text(f'[[objects]]\nmesh = "cube"\neffect = "{fx}"\nrotate = [1, 2, 3]\n'
                 f'[[objects]]\nmesh = "cube"\neffect = "{fx}"\nrotate = [1, 2]\n')
    rc, _, err = run_cli("render", p, "-o", tmp_path / "x.png")
    assert_clean_error(rc, err, "E0613")
    assert "s.toml:8:1:" in err and "objects[1].rotate" in err


def test_input_image_for_an_object_effect_is_an_error(tmp_path: Path, constant_fx: Path) -> None:
    """--input on an effect that draws meshes used to be dropped without a word."""
    rc, _, err = run_cli("render", constant_fx, "--input", SAMPLES / "textures" / "checker.png",
                         "-o", tmp_path / "x.png")
    assert_clean_error(rc, err, "E0604")
    assert "post-process" in err and not (tmp_path / "x.png").exists()


# --- fxc conformance -----------------------------------------------------------------------

def test_conformance_on_nothing_to_run_is_an_error(tmp_path: Path) -> None:
    """An empty folder or a non-shader_test file used to report '0 tests' and exit 0."""
    (tmp_path / "empty").mkdir()
    rc, _, err = run_cli("conformance", tmp_path / "empty")
    assert rc == 2 and "no .shader_test files" in err
    (tmp_path / "blank.shader_test").write_text("")
    rc, out, _ = run_cli("conformance", tmp_path / "blank.shader_test")
    assert rc == 1 and "not a shader_test file" in out


def test_conformance_unknown_shader_model(tmp_path: Path) -> None:
    rc, _, err = run_cli("conformance", "--sm", "9", ROOT / "tests" / "conformance")
    assert rc == 2 and "unknown shader model '9'" in err


# --- legacy (Windows-authored) content -----------------------------------------------------

def test_resource_name_with_windows_separators_and_case(tmp_path: Path) -> None:
    """'Textures\\\\Checker.PNG' written on Windows names textures/checker.png here: every
    path component is matched ignoring case, not only the file name."""
    from fxc.limits import resolve_resource as resolve
    (tmp_path / "textures").mkdir()
    (tmp_path / "textures" / "checker.png").write_bytes(b"x")
    got = resolve("Textures\\Checker.PNG", str(tmp_path))
    assert got is not None and os.path.samefile(got, tmp_path / "textures" / "checker.png")
    assert resolve("Textures\\Nope.png", str(tmp_path)) is None
    assert resolve("Nope\\Checker.png", str(tmp_path / "nowhere")) is None


# --- samples show what samples/README.md says ----------------------------------------------

@pytest.mark.parametrize("variant, freq", [("f1", 1), ("f5", 5), ("f15", 15)])
def test_squarewave_sample_shows_freq_periods(variant: str, freq: int) -> None:
    """Figure 13 shows 1, 5, 15, 30 periods; the scene's plane (scale 1.5) overflowed the view
    and showed 4.1 of 5. Expected: 2*freq black/white runs along the middle row, white at the
    left edge (u = 0: step(fmod(0, 1), 0.5) = 1), no background column at either edge."""
    from fxc.runtime import Runtime
    img = Runtime().render_scene(str(SAMPLES / "squarewave.toml"), size=(128, 128),
                                 variant=variant)
    row = img[64, :, 0] > 0.5
    assert 1 + np.count_nonzero(np.diff(row)) == 2 * freq
    assert row[0] and np.all(img[:, 0, :3] == 1.0)
    edge = img[:, -1, :3]
    assert np.all((edge == 0.0) | (edge == 1.0))           # plane, not the 0.2/0.25 clear


def test_readme_error_example_is_what_fxc_prints(tmp_path: Path) -> None:
    """The README's 'Errors look like this' block, reproduced: line 12 is `float4 x = foo(a`."""
    text = (ROOT / "README.md").read_text()
    block = text.split("Errors look like this", 1)[1].split("\n\n", 2)[1]
    want = "\n".join(line[4:] for line in block.splitlines())
    src = "".join(f"// line {i}\n" for i in range(1, 12)) + "    float4 x = foo(a\n    float y;\n"
    (tmp_path / "effect.fx").write_text(src)
    cwd = os.getcwd()
    os.chdir(tmp_path)
    try:
        rc, _, err = run_cli("check", "effect.fx")
    finally:
        os.chdir(cwd)
    assert rc == 1
    assert err.strip() == want.strip()
