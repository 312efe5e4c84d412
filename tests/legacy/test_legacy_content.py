"""Effects written the way FX Composer / NVIDIA Shader Library / DirectX SDK files were written
(tests/fx/legacy/*.fx, our own text in those idioms) through check, info, compile and render.

Every effect must check clean, compile every pass to GLSL 330 and SPIR-V, and render; for six
of them the rendered pixels are compared with a numpy computation of what the HLSL gives (flat
or analytic colours at chosen pixels; tolerance: one 8-bit step plus float rounding, 1.5/255).

Regressions covered here:
- ``VertexShader = (vsArray[iIndex]);`` (a DirectX SDK idiom) compiled the pass with fxc's
  default pass-through vertex shader: lowering followed only ``VertexShader = (vs)`` and lost
  shader-array elements. It now follows the same rules as the Effect model (the index folds
  from constants and parameter defaults; D3DX would re-pick at run time when a uniform int
  changes, fxc picks once from the parameter's default, as ``fxc info`` reports).
- a ``textureCUBE`` given a 6x1 PNG strip (no cube metadata in PNG) was uploaded as a 2D
  texture and bound to a ``samplerCube`` unit (black in GL); a declared cube now splits
  6x1 / 1x6 / 3x2 images into faces, and a non-cube image for a cube is an E0604 error.
- ps_2_0 passes with more than 32 texture fetches (a 64-tap unrolled loop) compiled; D3D
  rejects them (X5609). Now E0506 at the fetch the loop repeats; the count is a lower bound
  (merged identical fetches, loop-invariant fetches once) so valid content is never rejected.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import OpenImageIO as oiio

from fxc.diagnostics import Diagnostic
from runcli import fxc

ROOT = Path(__file__).resolve().parents[2]
LEGACY = ROOT / "tests" / "fx" / "legacy"
EFFECTS = ["plastic", "shadow", "glow", "dxsdk", "dx10", "odd", "oldstyle", "loopcount", "post_halfres"]
TOL = 1.5 / 255.0
# -Z face of the test cube map: the centre of the default sphere reflects the view ray back
# towards a camera looking down +Z, so it samples this face (D3D cube face order +X-X+Y-Y+Z-Z).
FACES = [(0.1, 0, 0), (0, 0.1, 0.1), (0, 0.1, 0), (0.1, 0, 0.1), (0, 0, 0.1), (0.4, 0.4, 0.0)]


def read(path: Path) -> np.ndarray:
    buf = oiio.ImageBuf(str(path))
    px = buf.get_pixels(oiio.FLOAT)
    assert px is not None, oiio.geterror()
    return np.asarray(px)


@pytest.fixture(scope="module")
def cube_strip(tmp_path_factory: pytest.TempPathFactory) -> Path:
    a = np.zeros((8, 48, 3), np.float32)
    for i, c in enumerate(FACES):
        a[:, i * 8:(i + 1) * 8] = c
    path = tmp_path_factory.mktemp("cube") / "env6x1.png"
    buf = oiio.ImageBuf(oiio.ImageSpec(48, 8, 3, oiio.UINT8))
    buf.set_pixels(oiio.ROI(), a)
    assert buf.write(str(path)), oiio.geterror()
    return path


def render(tmp_path: Path, name: str, *extra: str) -> np.ndarray:
    out = tmp_path / f"{name}.png"
    rc, _, err = fxc("render", str(LEGACY / f"{name}.fx"), "-o", str(out), "--size", "64x64",
                     *extra)
    assert rc == 0, err
    return read(out)


def info(name: str) -> dict:
    rc, out, err = fxc("info", str(LEGACY / f"{name}.fx"), "--json")
    assert rc == 0, err
    return json.loads(out)


# ---- every effect: check, compile ------------------------------------------------------------

# The warnings each effect must give (and no others).
# glow.fx names default_reflection.dds, which is not shipped (its tests give --texture): check
# says render would need it (W0314).
EXPECTED_WARNINGS = {"dxsdk": ["W0302"], "glow": ["W0314"]}


@pytest.mark.parametrize("name", EFFECTS)
def test_checks_clean(name: str) -> None:
    rc, out, err = fxc("check", str(LEGACY / f"{name}.fx"), "--diagnostics-format", "json")
    assert rc == 0, err
    codes = [d["code"] for d in json.loads(err)] if err.strip() else []
    assert codes == EXPECTED_WARNINGS.get(name, []), err
    assert f"{len(codes)} warning{'' if len(codes) == 1 else 's'})" in out


def test_shader_array_index_from_parameter_warns() -> None:
    # D3DX re-picks vsArray[iIndex] at every BeginPass; fxc picks once and says so
    rc, _, err = fxc("check", str(LEGACY / "dxsdk.fx"))
    assert rc == 0 and "warning[W0302]" in err and "'iIndex'" in err and "element 0" in err
    assert "dxsdk.fx:84:33" in err


@pytest.mark.parametrize("target", ["glsl330", "spirv"])
@pytest.mark.parametrize("name", EFFECTS)
def test_compiles_every_pass(name: str, target: str, tmp_path: Path) -> None:
    rc, _, err = fxc("compile", str(LEGACY / f"{name}.fx"), "--all", "-T", target,
                     "-o", str(tmp_path))
    assert rc == 0, err
    d = info(name)
    npasses = sum(len(t["passes"]) for t in d["techniques"])
    ext = ".spv" if target == "spirv" else ".glsl"
    files = [p for p in tmp_path.iterdir() if p.name.endswith(ext)]
    assert len(files) == 2 * npasses, sorted(p.name for p in tmp_path.iterdir())


# ---- the effect model ------------------------------------------------------------------------

def test_info_plastic_nvidia_idioms() -> None:
    d = info("plastic")
    params = {p["name"]: p for p in d["parameters"]}
    assert params["Lamp0Pos"]["initial"] == [-0.5, 2.0, 1.25]
    ann = {a["name"]: a["value"] for a in params["Lamp0Pos"]["annotations"]}
    assert ann == {"Object": "PointLight0", "UIName": "Lamp 0 Position", "Space": "World"}
    assert params["WorldITXf"]["semantic"].lower() == "worldinversetranspose"
    vs = d["techniques"][0]["passes"][0]["shaders"]["vertex"]
    # uniform arguments bound by name, in order
    assert vs["entry"] == "std_VS" and vs["args"] == ["WorldITXf", "WorldXf", "ViewIXf",
                                                      "WvpXf", "Lamp0Pos"]


def test_info_shadow_targets() -> None:
    d = info("shadow")
    tex = {t["name"]: t for t in d["textures"]}
    assert tex["ShadMap"]["format"] == "R32F" and tex["ShadMap"]["dimensions"] == [64, 64]
    assert tex["ShadMap"]["render_target"] and tex["ShadDepthTarget"]["depth_target"]
    assert [t["name"] for t in d["techniques"]] == ["Shadowed", "Unshadowed"]


def test_info_glow_include_and_cube() -> None:
    d = info("glow")
    tex = {t["name"]: t for t in d["textures"]}
    assert tex["SceneTexture"]["viewport_ratio"] == [1.0, 1.0]        # from the .fxh macro
    assert tex["SceneTexture"]["location"]["file"].endswith("Quad.fxh")
    assert tex["EnvTexture"]["resource_type"] == "CUBE"
    smp = {s["name"]: s for s in d["samplers"]}
    assert smp["EnvSampler"]["type"] == "samplerCUBE"


def test_info_dxsdk_arrays_shared_half_border() -> None:
    d = info("dxsdk")
    params = {p["name"]: p for p in d["parameters"]}
    assert params["g_mWorldViewProjection"]["storage"] == ["shared"]
    assert params["g_vTint"]["type"] == "half4"
    smp = {s["name"]: s for s in d["samplers"]}
    assert smp["MeshTextureSampler"]["states"]["BorderColor"] == 0xFFFF0000
    vs = [t["passes"][0]["shaders"]["vertex"] for t in d["techniques"]]
    # vsArray[iIndex] with iIndex's default 0 picks element 0; vsArray[1] element 1
    assert [v["args"] for v in vs] == [["1"], ["2"]]


def test_info_odd_syntax() -> None:
    d = info("odd")
    params = {p["name"]: p for p in d["parameters"]}
    assert params["FlatColor"]["initial"] == pytest.approx([0.2, 0.4, 0.6])   # #if >= 180 branch
    assert params["ParamID"]["type"] == "string"
    smp = {s["name"]: s for s in d["samplers"]}
    assert smp["s"]["texture"] == "tex"                        # Texture = (tex);
    states = {s["name"].lower(): s["value"] for s in d["techniques"][0]["passes"][0]["states"]}
    assert str(states["zenable"]).lower() in ("false", "0")


# ---- pixels ----------------------------------------------------------------------------------

def test_render_shadow_reads_r32f_target(tmp_path: Path) -> None:
    img = render(tmp_path, "shadow")
    lit = np.array([1.0, 0.5, 0.25]) * 0.25          # LitColor * the DepthScale stored in ShadMap
    assert np.abs(img[32, 32, :3] - lit).max() <= TOL
    assert np.abs(img[0, 0, :3]).max() <= TOL         # ClearColor outside the sphere
    img = render(tmp_path, "shadow", "--technique", "Unshadowed")
    assert np.abs(img[32, 32, :3] - [1.0, 0.5, 0.25]).max() <= TOL


def test_render_glow_cube_strip(tmp_path: Path, cube_strip: Path) -> None:
    img = render(tmp_path, "glow", "--texture", f"EnvTexture={cube_strip}")
    want = np.array(FACES[5]) * 1.5                   # -Z face times (1 + Glowness)
    assert np.abs(img[32, 32, :3] - want).max() <= TOL
    assert np.abs(img[0, 0, :3]).max() <= TOL


def test_render_glow_cube_needs_cube_image(tmp_path: Path) -> None:
    flat = tmp_path / "flat.png"
    buf = oiio.ImageBuf(oiio.ImageSpec(8, 8, 3, oiio.UINT8))
    assert buf.write(str(flat))
    rc, _, err = fxc("render", str(LEGACY / "glow.fx"), "-o", str(tmp_path / "x.png"),
                     "--size", "16x16", "--texture", f"EnvTexture={flat}")
    assert rc != 0 and "E0604" in err and "cube" in err and "Traceback" not in err


@pytest.mark.parametrize("tech,diffuse", [
    ("RenderSceneWithTexture1Light", np.array([0.25, 0.5, 0.75])),        # nNumLights == 1
    ("RenderSceneWithTexture2Light", 1.0 - np.array([0.25, 0.5, 0.75])),  # 1 - material
])
def test_render_dxsdk_shader_array(tmp_path: Path, tech: str, diffuse: np.ndarray) -> None:
    img = render(tmp_path, "dxsdk", "--technique", tech)
    want = diffuse * np.array([1.0, 0.5, 0.25])       # * g_vTint
    assert np.abs(img[32, 32, :3] - want).max() <= TOL


def test_render_dx10_cbuffers(tmp_path: Path) -> None:
    img = render(tmp_path, "dx10", "--texture", f"g_txDiffuse={LEGACY / 'include' / 'white.png'}")
    want = np.array([0.5, 0.25, 1.0]) * 0.5           # g_vColor * g_fScale
    assert np.abs(img[32, 32, :3] - want).max() <= TOL


def test_render_odd_script_picks_simple(tmp_path: Path) -> None:
    img = render(tmp_path, "odd")                     # Technique=Technique?Simple:Textured
    assert np.abs(img[32, 32, :3] - [0.2, 0.4, 0.6]).max() <= TOL


def test_render_oldstyle_out_params_blend(tmp_path: Path) -> None:
    # out-parameter entry points, [unroll]/[branch], clip(), SrcAlpha blending with alpha 1:
    # vColor * (0.25 + 0.5 + 0.25) * fAmount over the clear colour
    img = render(tmp_path, "oldstyle")
    assert np.abs(img[32, 32, :3] - [0.8, 0.6, 0.4]).max() <= TOL
    img = render(tmp_path, "oldstyle", "--set", "bUseWeights=false")    # the else branch: black
    assert np.abs(img[32, 32, :3]).max() <= TOL and img[0, 0, :3].max() > 0.1


@pytest.mark.parametrize("n", [3, 1])
def test_render_loopbycount_additive(tmp_path: Path, n: int) -> None:
    # LoopByCount=nPasses repeats Pass=Accum; One/One blending, no culling and no depth test, so
    # the sphere's centre pixel gets its front and its back face each pass: 2 * n * colour
    img = render(tmp_path, "loopcount", "--set", f"nPasses={n}")
    want = np.minimum(2 * n * np.array([0.125, 0.0625, 0.25]), 1.0)
    assert np.abs(img[32, 32, :3] - want).max() <= TOL
    assert np.abs(img[0, 0, :3]).max() <= TOL                     # ClearColor


def test_render_post_halfres_viewport_ratio(tmp_path: Path) -> None:
    # D3D9: pixel i of a W-wide target samples the quad at u = i/W; Quad.fxh adds
    # QuadTexOffset / VIEWPORTPIXELSIZE (the 8x8 frame's, also in the 4x4 half pass).
    # Down (4x4): u = i/4 + 0.5/8 -> scene texel 2i (point). Up (8x8): u = (x+0.5)/8 -> half x//2.
    y, x = np.mgrid[0:8, 0:8]
    src = np.stack([x / 7.0, y / 7.0, (x * y % 3) / 2.0], -1).astype(np.float32)
    path = tmp_path / "in8.png"
    buf = oiio.ImageBuf(oiio.ImageSpec(8, 8, 3, oiio.UINT8))
    buf.set_pixels(oiio.ROI(), src)
    assert buf.write(str(path))
    src = read(path)[..., :3]                                   # the 8-bit values stored
    out = tmp_path / "out.png"
    rc, _, err = fxc("render", str(LEGACY / "post_halfres.fx"), "--input", str(path),
                     "-o", str(out))
    assert rc == 0, err
    img = read(out)
    want = 1.0 - np.repeat(np.repeat(src[0::2, 0::2], 2, 0), 2, 1)
    assert img.shape[:2] == (8, 8)
    assert np.abs(img[..., :3] - want).max() <= TOL


def test_render_plastic_is_lit(tmp_path: Path) -> None:
    img = render(tmp_path, "plastic")
    centre = img[32, 32, :3]
    # grey plastic (SurfaceColor white, white lamp): equal channels, between ambient and 1 + Ks
    assert np.ptp(centre) <= TOL and 0.07 < centre[0] <= 1.0
    # the lamp is up and to the left: the upper-left of the sphere is brighter than lower-right
    assert img[22, 26, 0] > img[42, 38, 0]


# ---- lowering follows shader variables and arrays like the Effect model ---------------------

SHADER_REFS = """
float4 c = float4(1, 0, 0, 1);
int pick = 1;
float4 VS(float4 p : POSITION, uniform float k) : POSITION { return p * k; }
float4 PS() : COLOR { return c; }
VertexShader arr[3] = { compile vs_2_0 VS(1), compile vs_2_0 VS(2), compile vs_2_0 VS(3) };
VertexShader one = compile vs_3_0 VS(4);
VertexShader alias = one;
technique A { pass p { VertexShader = (arr[pick]); PixelShader = compile ps_2_0 PS(); } }
technique B { pass p { VertexShader = arr[2]; PixelShader = compile ps_2_0 PS(); } }
technique C { pass p { VertexShader = (alias); PixelShader = compile ps_2_0 PS(); } }
technique10 D { pass p { SetVertexShader(CompileShader(vs_4_0, VS(5)));
                         SetPixelShader(CompileShader(ps_4_0, PS())); } }
"""


@pytest.mark.parametrize("tech,profile,k", [("A", "vs_2_0", "2.0"), ("B", "vs_2_0", "3.0"),
                                            ("C", "vs_3_0", "4.0"), ("D", "vs_4_0", "5.0")])
def test_lowering_resolves_shader_references(tech: str, profile: str, k: str) -> None:
    import fxc
    effect = fxc.load(SHADER_REFS, path="refs.fx")
    prog = effect.compile(tech, "p")
    assert prog.vertex is not None and prog.vertex.entry == "VS"      # not the default VS
    assert prog.vertex.profile == profile
    assert k in prog.vertex.code                                     # the bound uniform arg


# ---- ps_2_0's 32 texture instruction slots --------------------------------------------------

PS20_TAPS = """
texture t;
sampler2D s = sampler_state { Texture = <t>; };
float4 tap(float2 uv, float k) { return tex2D(s, uv + k * 0.01); }
float4 main(float2 uv : TEXCOORD0) : COLOR
{
    float4 acc = tex2D(s, uv) + tex2D(s, uv);          // identical fetches: merged, one slot
    for (int i = 0; i < TAPS; i++)
        acc += tap(uv, i);
    for (int j = 0; j < 100; j++)
        acc += tex2D(s, uv * 0.5);                    // does not depend on j: one slot
    return acc;
}
technique T { pass { PixelShader = compile PROFILE main(); } }
"""


def _texture_slots(src: str, ok: bool) -> Diagnostic | None:
    """Compile the pass T/p0 of ``src``: where ``ok`` it compiles (None is returned); else it
    fails with E0506 (too many texture instructions), whose first diagnostic is returned."""
    import fxc
    from fxc.diagnostics import FxcError
    effect = fxc.load(src, path="taps.fx")
    if ok:
        assert effect.compile("T", "p0").fragment is not None
        return None
    with pytest.raises(FxcError) as e:
        effect.compile("T", "p0")
    d = [x for x in e.value.diagnostics.items if x.code == "E0506"]
    assert d
    return d[0]


@pytest.mark.parametrize("taps,profile,ok", [(30, "ps_2_0", True), (31, "ps_2_0", False),
                                             (31, "ps_2_b", True), (64, "ps_3_0", True)])
def test_ps20_texture_slots(taps: int, profile: str, ok: bool) -> None:
    src = PS20_TAPS.replace("TAPS", str(taps)).replace("PROFILE", profile)
    d = _texture_slots(src, ok)
    if d is not None:
        assert "33 texture instructions" in d.message
        # located at the fetch the 31-trip loop repeats (in tap())
        assert d.origin is not None and "tex2D(s, uv + k" in src.splitlines()[d.origin.line - 1]


@pytest.mark.parametrize("taps,ok", [(32, True), (33, False)])
def test_ps20_texture_slots_without_a_loop(taps: int, ok: bool) -> None:
    """No loop: each distinct fetch is one slot (written out, or in a helper called twice
    with the same argument, which d3dcompiler merges); 33 are one too many at ps_2_0."""
    fetches = " + ".join(f"tex2D(s, uv + {k}.0 * 0.01)" for k in range(taps - 1))
    src = ("texture t;\nsampler2D s = sampler_state { Texture = <t>; };\n"
           "float4 last(float2 uv) { return tex2D(s, uv * 0.5); }\n"
           "float4 main(float2 uv : TEXCOORD0) : COLOR\n"
           f"{{ return last(uv) + last(uv) + {fetches}; }}\n"
           "technique T { pass { PixelShader = compile ps_2_0 main(); } }\n")
    d = _texture_slots(src, ok)
    if d is not None:
        assert "at least 33 texture instructions" in d.message


def test_nvidia_style_ps20_blur_compiles() -> None:
    # NVIDIA post_blur-style ps_2_0 pass: 13 taps, unrolled by hand-written constant loop
    src = PS20_TAPS.replace("TAPS", "13").replace("PROFILE", "ps_2_0")
    import fxc
    assert fxc.load(src, path="blur13.fx").compile("T", "p0").fragment is not None
