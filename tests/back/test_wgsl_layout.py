"""The wgsl target's uniform block. WGSL has no strides, so a std140 layout its types do not
have (``float[4]``: stride 16 where WGSL's is 4) is found before naga runs (E0705, naming the
member), and naga's WGSL is validated by naga's own WGSL front end, both stages of a pass in
one naga process. The members WGSL cannot declare as they are (arrays of 1 or 2 components,
2-component matrix columns, structs of those) are declared padded, of the same bytes, and
read back (fxc/back/glsl/padded.py).

Each effect must compile for wgsl (the compile validates with naga's WGSL front end, E0705
otherwise), and naga's own layout of the WGSL it wrote (its WGSL compiled back to SPIR-V by
naga) must put every scalar at the byte the SPIR-V of the padded GLSL does, with the top-level
offsets and sizes of the glsl450 manifest (std140, what an engine uploads). fxc has no WGSL
executor: the values are checked by drawing the padded GLSL 4.50 itself (the code naga
translates, llvmpipe through moderngl) from a buffer packed at the manifest's offsets.
"""
from __future__ import annotations

import pathlib
import subprocess

import needs
import numpy as np
import pytest

import fxc.api as api
from fxc.back import targets
from fxc.back.tools import naga, spirv
from fxc.back.tools.locate import find_tool
from fxc.diagnostics import Diagnostics, FxcError

PS = "technique T { pass P { PixelShader = compile ps_3_0 PS(); } }"

EFFECTS = {
    "float_array": "float w[4];\nfloat4 PS() : COLOR { return float4(w[0], w[1], w[2], w[3]); }",
    "float2_array": "float2 o[9];\nfloat w[9];\nsampler2D s;\nfloat4 PS(float2 uv : TEXCOORD0) "
                    ": COLOR { float4 c = 0; for (int i = 0; i < 9; i++) c += tex2D(s, uv + o[i]) "
                    "* w[i]; return c; }",
    "float3_array": "float3 v[4];\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR "
                    "{ return float4(v[int(uv.x * 3)], 1); }",
    "int_bool_arrays": "int k[4];\nbool b[2];\nuint u[2];\nfloat4 PS() : COLOR { return "
                       "float4(k[0], k[3], b[1] ? 1 : 0, u[1]); }",
    "float2x2": "float2x2 m;\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR "
                "{ return float4(mul(uv, m), m[1]); }",
    "float3x2_float4x2": "float3x2 m;\nfloat4x2 n;\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR { "
                         "return float4(mul(float3(uv, 1), m), mul(float4(uv, 1, 1), n)); }",
    "matrix_array": "float2x2 m[2];\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR "
                    "{ return float4(mul(uv, m[0]), mul(uv, m[1])); }",
    "struct_of_array": "struct S { float a[4]; float b; };\nS s;\nfloat4 PS() : COLOR "
                       "{ return float4(s.a[0], s.a[1], s.a[3], s.b); }",
    "struct_array": "struct L { float a; float b; };\nL ls[3];\nfloat after;\nfloat4 PS() : COLOR "
                    "{ return float4(ls[0].a, ls[1].b, ls[2].a, after); }",
    "whole_array": "float w[4];\nfloat sum(float a[4]) { return a[0] + a[1] + a[2] + a[3]; }\n"
                   "float4 PS() : COLOR { float l[4] = w; return float4(sum(w), l[2], 0, 1); }",
    "written_array": "float w[4];\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR "
                     "{ w[1] = uv.x; return float4(w[0], w[1], w[2], w[3]); }",
    "uniform_parameter": "float4 PS(uniform float k[3], uniform float2x2 mm) : COLOR "
                         "{ return float4(k[0], k[2], mm[1]); }",
    "array_of_arrays": "float g[2][3];\nint i;\nfloat4 PS() : COLOR "
                       "{ return float4(g[1][2], g[i][1], g[0][0], 1); }",
    "vertex_stage": "float4x4 wvp;\nfloat2 off[4];\nstruct VO { float4 p : POSITION; float2 t : "
                    "TEXCOORD0; };\nVO VS(float4 p : POSITION) { VO o; o.p = mul(p, wvp); o.t = "
                    "off[2]; return o; }\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR "
                    "{ return float4(uv, off[1]); }\ntechnique T { pass P { VertexShader = "
                    "compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }",
    "struct_after_float": "float a;\nstruct S1 { float x; };\nS1 s;\nstruct S4 { float x, y, z, w; "
                          "};\nfloat t;\nS4 f;\nfloat4 PS() : COLOR { return float4(a, s.x, t, f.w); }",
    "struct_in_struct_after_float": "struct S4 { float x, y, z, w; };\nstruct O { float t; S4 f; "
                                    "float2 u; };\nO o;\nfloat4 PS() : COLOR "
                                    "{ return float4(o.t, o.f.y, o.u); }",
    "struct_array_after_float": "struct Fog { float start; float end; };\nfloat2 c;\nfloat time;\n"
                                "Fog fog[2];\nfloat4 PS() : COLOR { Fog g = fog[1]; return "
                                "float4(c.x, time, fog[0].end, g.start); }",
    "cbuffer": "cbuffer C { float w[4]; float2 o[3]; float2x2 m; };\nfloat4 PS(float4 p : "
               "SV_Position) : SV_Target { return float4(w[1], o[2], m[1][0]); }\n"
               "technique10 T { pass P { SetPixelShader(CompileShader(ps_4_0, PS())); } }",
}


def _source(name: str) -> str:
    code = EFFECTS[name]
    return code if "technique" in code else f"{code}\n{PS}\n"


def _load(tmp_path: pathlib.Path, source: str):
    fx = tmp_path / "t.fx"
    fx.write_text(source)
    return api.load(fx)._compilation


def _emit(comp, target: str):
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    try:
        return api.emit_target(comp, "T", "P", target, d)
    except FxcError as e:
        pytest.fail(e.diagnostics.render())


def _leaves(spv: bytes) -> list[tuple[int, str]]:
    """(byte offset, scalar type) of every scalar of the module's uniform block, in order,
    from its Offset / ArrayStride / MatrixStride decorations (member names left out: naga
    renames them)."""
    tb = spirv._tables(spv)
    out: list[tuple[int, str]] = []

    def walk(tid: int, at: int, matrix_stride: int | None) -> None:
        t = tb.types[tid]
        if t[0] in (spirv.OP_TYPE_FLOAT, spirv.OP_TYPE_INT, spirv.OP_TYPE_BOOL):
            out.append((at, {spirv.OP_TYPE_FLOAT: "f", spirv.OP_TYPE_INT: "i"}.get(t[0], "b")))
        elif t[0] == spirv.OP_TYPE_VECTOR:
            for i in range(t[2]):
                walk(t[1], at + 4 * i, None)
        elif t[0] == spirv.OP_TYPE_MATRIX:
            assert matrix_stride is not None
            for i in range(t[2]):
                walk(t[1], at + matrix_stride * i, None)
        elif t[0] == spirv.OP_TYPE_ARRAY:
            stride = tb.dec[tid][spirv.DEC_ARRAY_STRIDE]
            for i in range(tb.constants[t[2]]):
                walk(t[1], at + stride * i, matrix_stride)
        else:
            assert t[0] == spirv.OP_TYPE_STRUCT, t
            for i, m in enumerate(t[1:]):
                md = tb.member_dec[(tid, i)]
                walk(m, at + md[spirv.DEC_OFFSET], md.get(spirv.DEC_MATRIX_STRIDE))

    blocks = [tb.pointers[ptr] for _, ptr, sc in tb.variables if sc == spirv.SC_UNIFORM]
    assert len(blocks) == 1, blocks
    walk(blocks[0], 0, None)
    return out


def _naga_spirv(tmp_path: pathlib.Path, wgsl: str, stage: str) -> bytes:
    """naga's SPIR-V of WGSL naga wrote: its layout of the WGSL's types."""
    src, out = tmp_path / f"{stage}.wgsl", tmp_path / f"{stage}.spv"
    src.write_text(wgsl)
    subprocess.run([find_tool("naga"), str(src), str(out)], check=True, capture_output=True)
    return out.read_bytes()


def _members(program) -> list[tuple[str, int, int]]:
    (block,) = [r for r in program.resources if r.kind == "uniform_block"]
    return [(m.name, m.offset, m.size) for m in block.members]


@pytest.mark.parametrize("name", sorted(EFFECTS))
def test_wgsl_of_padded_members_validates_with_the_std140_layout(tmp_path, name):
    needs.tools(*needs.TARGET_TOOLS["wgsl"])
    comp = _load(tmp_path, _source(name))
    wgsl, std140 = _emit(comp, "wgsl"), _emit(comp, "glsl450")
    # uploads: the manifest's std140 offsets and sizes are the glsl450 target's
    assert _members(wgsl) == _members(std140)
    padded = targets.finish(api.compile_pass(comp, "T", "P", "wgsl"), "spirv", Diagnostics())
    assert padded is not None
    for stage in ("vertex", "fragment"):
        code = getattr(wgsl, stage).code
        d = Diagnostics()
        assert naga.validate_wgsl(code, d), d.render()
        # every scalar where the padded GLSL's SPIR-V (std140 decorations) has it
        want = _leaves(getattr(padded, stage).binary)
        assert _leaves(_naga_spirv(tmp_path, code, stage)) == want
        declared = " ".join(naga.block_member_types(code) or ())
        assert "array<f32" not in declared and "mat2x2" not in declared, declared


def test_the_two_rule_sets():
    """fxc/back/layout.py, which the padded declarations and the check before naga share:
    std140 rounds an array element's and a struct's alignment up to 16, WGSL does not."""
    from fxc.back import layout as L
    f, vec2, vec3 = L.vector(1), L.vector(2), L.vector(3)
    assert (f, vec2, vec3, L.vector(2, 8)) == ((4, 4), (8, 8), (12, 16), (16, 16))
    assert L.array(f, 4, L.STD140) == (64, 16, 16) and L.array(f, 4, L.WGSL) == (16, 4, 4)
    assert L.array(vec2, 2, L.STD140) == (32, 16, 16)      # mat2's columns, std140
    assert L.array(vec2, 2, L.WGSL) == (16, 8, 8)          # mat2x2<f32>
    assert L.array(vec3, 3, L.WGSL) == L.array(vec3, 3, L.STD140) == (48, 16, 16)
    s4 = L.struct([f] * 4, L.WGSL)
    assert s4 == (16, 4, [0, 4, 8, 12]) and L.struct([f] * 4, L.STD140)[:2] == (16, 16)
    # float t; S4 f;: std140 puts f at 16, WGSL at 4 (what padded.py's gap floats fill)
    assert L.struct([f, (16, 16)], L.STD140)[2] == [0, 16]
    assert L.struct([f, s4[:2]], L.WGSL)[2] == [0, 4]
    assert L.struct([f, f, f, f, s4[:2]], L.WGSL)[2][4] == 16
    assert L.is_padding("fxc_gap0") and L.is_padding("fxc_pad12_") and \
        not L.is_padding("fxc_gap0_fx") and not L.is_padding("gap0")


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_unpadded_cases_are_the_glsl450_code(tmp_path):
    """A block WGSL declares as it is: the wgsl target's GLSL is the glsl450 target's."""
    comp = _load(tmp_path, "float4 c; float3 v[2]; float4x4 m; float2x3 n;\nfloat4 PS() : "
                           f"COLOR {{ return mul(c, m) + float4(v[1] + mul(c.xy, n), 1); }}\n{PS}")
    a, b = api.compile_pass(comp, "T", "P", "wgsl"), api.compile_pass(comp, "T", "P", "glsl450")
    assert (a.vertex.code, a.fragment.code) == (b.vertex.code, b.fragment.code)


SM5 = "\ntechnique10 T { pass P { SetPixelShader(CompileShader(ps_5_0, PS())); } }\n"


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
@pytest.mark.parametrize("source, line, col, words, fix", [
    # an array of doubles: std140's stride 16, WGSL's 8 (fxc pads float, int, uint, bool)
    ("float x;\ndouble d[2];\nfloat4 PS() : SV_Target { return float4(x, (float)d[1], 0, 1); }",
     2, 8, "uniform 'd': WGSL cannot read it where std140 puts it (d: array stride 16, WGSL's 8)",
     "double2 or double4"),
    # a struct of a double after a float, in a struct of doubles (not padded)
    ("struct E { double x; };\nstruct D { float q; E e; };\nD dd;\nfloat4 PS() : SV_Target "
     "{ return float4(dd.q, (float)dd.e.x, 0, 1); }",
     3, 3, "uniform 'dd': WGSL cannot read it where std140 puts it (dd.e: offset 16, WGSL's 8)",
     "move the member named there"),
])
def test_uncovered_layout_is_e0705_at_the_uniform(tmp_path, source, line, col, words, fix):
    """What no padding says is refused rather than written as WGSL that reads other bytes,
    at the uniform's .fx line, saying what to change there (no fxc file named)."""
    comp = _load(tmp_path, source + SM5)
    d = Diagnostics(source_map=comp.diagnostics.source_map)
    with pytest.raises(FxcError):
        api.emit_target(comp, "T", "P", "wgsl", d)
    (e,) = d.errors
    assert e.code == "E0705" and words in e.message
    assert (e.origin.line, e.origin.col) == (line, col)
    assert e.origin.file.endswith("t.fx")
    rendered = d.render()
    assert fix in rendered and "fxc/" not in rendered and "padded.py" not in rendered


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_the_layout_check_sees_what_naga_drops():
    """The check of the SPIR-V before naga (``spirv.wgsl_layout``) on the glsl450 code
    (unpadded): a float[4]'s stride and a mat2's column stride, which naga's WGSL loses."""
    d = Diagnostics()
    vert = "#version 450\nlayout(location = 0) in vec4 p;\nvoid main() { gl_Position = p; }\n"
    frag = ("#version 450\nlayout(std140, binding = 0) uniform G { float w[4]; mat2 m; };\n"
            "layout(location = 0) out vec4 o;\nvoid main() { o = vec4(w[1], m[1], w[3]); }\n")
    from fxc.program import Program, StageSource
    p = Program("T", "P", "glsl450", vertex=StageSource("vertex", vert, "VS", "vs_3_0"),
                fragment=StageSource("fragment", frag, "PS", "ps_3_0"))
    spv = targets.finish(p, "spirv", d)
    assert spv is not None, d.render()
    assert spirv.wgsl_layout(spv.fragment.binary) == "w: array stride 16, WGSL's 4"
    frag2 = frag.replace("float w[4]; ", "")
    p2 = Program("T", "P", "glsl450", vertex=p.vertex,
                 fragment=StageSource("fragment", frag2.replace("w[1]", "0.0").replace(
                     "w[3]", "1.0"), "PS", "ps_3_0"))
    spv2 = targets.finish(p2, "spirv", d)
    assert spv2 is not None, d.render()
    assert spirv.wgsl_layout(spv2.fragment.binary) == "m: matrix column stride 16, WGSL's 8"
    assert spirv.wgsl_layout(spv.vertex.binary) is None      # no block


# --- the values: the padded GLSL drawn from std140 bytes at the manifest's offsets ------------

def _draw(comp, upload: dict[str, list[tuple[int, list[float] | list[int]]]]) -> np.ndarray:
    """The colour of the wgsl target's GLSL 4.50 (the padded code naga translates), drawn
    with a uniform buffer holding, for each block member by name, values at byte offsets
    within it (std140, from the member's manifest offset)."""
    import execgl
    import moderngl
    wgsl = _emit(comp, "wgsl")
    (block,) = [r for r in wgsl.resources if r.kind == "uniform_block"]
    data = bytearray(block.size)
    offsets = {m.name: m.offset for m in block.members}
    for name, parts in upload.items():
        for at, values in parts:
            fmt = "<i" if isinstance(values[0], int) else "<f"
            for i, v in enumerate(values):
                import struct
                struct.pack_into(fmt, data, offsets[name] + at + 4 * i, v)
    glsl = api.compile_pass(comp, "T", "P", "wgsl")
    glc = execgl.gl_context()
    with glc.active():
        ctx = glc.ctx
        prog = ctx.program(vertex_shader=glsl.vertex.code, fragment_shader=glsl.fragment.code)
        ubo = ctx.buffer(bytes(data))
        ubo.bind_to_uniform_block(0)
        vbo = ctx.buffer(np.array([[-1, -1, 0.5, 1], [3, -1, 0.5, 1], [-1, 3, 0.5, 1]],
                                  "f4").tobytes())
        vao = ctx.vertex_array(prog, [(vbo, "4f", "a_POSITION0")])
        fbo = ctx.framebuffer(color_attachments=[ctx.texture((1, 1), 4, dtype="f4")])
        fbo.use()
        ctx.viewport = (0, 0, 1, 1)
        fbo.clear(0, 0, 0, 0)
        vao.render(moderngl.TRIANGLES)
        out = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype=np.float32).copy()
        for o in (vao, vbo, fbo, ubo, prog):
            o.release()
    return out


def _std140_array(values: list[list[float]]) -> list[tuple[int, list[float]]]:
    """An array (or a matrix's GLSL columns: HLSL rows) at std140's stride of 16 bytes."""
    return [(16 * i, v) for i, v in enumerate(values)]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_scalar_array_values(tmp_path):
    needs.gl_context()
    comp = _load(tmp_path, "float w[4];\nfloat2 o[3];\nint k[2];\nint i;\nfloat sum(float a[4]) "
                           "{ return a[0] + a[1] + a[2] + a[3]; }\nfloat4 PS() : COLOR { return "
                           f"float4(w[i], o[2].y, k[1], sum(w)); }}\n{PS}")
    got = _draw(comp, {"w": _std140_array([[1.5], [2.5], [4.0], [8.0]]),
                       "o": _std140_array([[0.0, 0.0], [1.0, 2.0], [3.0, -7.0]]),
                       "k": _std140_array([[5], [11]]), "i": [(0, [2])]})
    assert got.tolist() == [4.0, -7.0, 11.0, 16.0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_two_row_matrix_values(tmp_path):
    needs.gl_context()
    comp = _load(tmp_path, "float2x2 m;\nfloat3x2 n;\nfloat4 PS() : COLOR { return float4("
                           f"mul(float2(1, 2), m), mul(float3(1, 10, 100), n).y, m[1][0]); }}\n{PS}")
    m = [[1.0, 2.0], [3.0, 4.0]]
    n = [[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]
    got = _draw(comp, {"m": _std140_array(m), "n": _std140_array(n)})
    want = np.array([1, 2]) @ np.array(m)
    assert got.tolist() == [*want.tolist(), (np.array([1, 10, 100]) @ np.array(n))[1], 3.0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_struct_values(tmp_path):
    needs.gl_context()
    comp = _load(tmp_path, "struct S { float a[3]; float2x2 m; float b; };\nS s;\nint i;\n"
                           "float sum3(float a[3]) { return a[0] + a[1] + a[2]; }\n"
                           "float4 PS() : COLOR { S t = s; return float4(s.a[i], sum3(t.a), "
                           f"s.m[1][0], t.b); }}\n{PS}")
    # std140: a at 0 (stride 16), m at 48 (columns 16 apart), b at 80
    got = _draw(comp, {"s": [*_std140_array([[1.0], [2.0], [4.0]]),
                             (48, [5.0, 6.0]), (64, [7.0, 8.0]), (80, [9.0])],
                       "i": [(0, [1])]})
    assert got.tolist() == [2.0, 7.0, 7.0, 9.0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_struct_after_a_smaller_member_values(tmp_path):
    """std140 starts a struct at 16, WGSL at the struct's own alignment: the gap floats in
    between (fxc_gapN) keep every member where std140 has it, at the top and in a struct."""
    needs.gl_context()
    comp = _load(tmp_path, "float a;\nstruct S1 { float x; };\nS1 s;\nstruct S4 { float x, y, z, "
                           "w; };\nfloat t;\nS4 f;\nstruct O { float t; S4 f; float2 u; };\nO o;\n"
                           "float4 PS() : COLOR { S4 g = f; return float4(a + s.x, t + g.w, o.t + "
                           f"o.f.y, o.u.y); }}\n{PS}")
    (block,) = [r for r in _emit(comp, "wgsl").resources if r.kind == "uniform_block"]
    # the manifest: std140 offsets (as glsl450's), no gap member
    assert [(m.name, m.offset) for m in block.members] == [
        ("a", 0), ("s", 16), ("t", 32), ("f", 48), ("o", 64), ("fxc_PixelAdjust", 112)]
    got = _draw(comp, {"a": [(0, [1.0])], "s": [(0, [2.0])], "t": [(0, [4.0])],
                       "f": [(0, [0.0, 0.0, 0.0, 8.0])],
                       "o": [(0, [16.0]), (16, [0.0, 32.0]), (32, [0.0, 64.0])]})
    assert got.tolist() == [3.0, 12.0, 48.0, 64.0]


@pytest.mark.tools("glslangValidator", "spirv-val", "spirv-dis", "naga")
def test_array_of_arrays_reads_one_slot(tmp_path):
    """``g[i][j]`` of a padded array of arrays (stored flat, a slot an element) reads the
    slot ``g[i*3 + j]``, never a copy of the whole array; a whole use still copies."""
    needs.gl_context()
    comp = _load(tmp_path, "float g[2][3];\nint i;\nstruct L { float a; float b; };\nL ls[2][2];\n"
                           "float first(float r[2][3]) { return r[0][0]; }\nfloat4 PS() : COLOR "
                           "{ return float4(g[1][2], g[i][1], ls[1][i].b, first(g)); }\n" + PS)
    code = api.compile_pass(comp, "T", "P", "wgsl").fragment.code
    assert "g[1 * 3 + 2].x" in code and "g[i * 3 + 1].x" in code and "ls[1 * 2 + i].b" in code
    assert code.count("fxc_unpad") == 2            # the helper and first(g)'s whole copy
    # g: slots of 16 bytes; ls: elements of 16 bytes (a at 0, b at 4)
    got = _draw(comp, {"g": _std140_array([[1.0], [2.0], [3.0], [4.0], [5.0], [6.0]]),
                       "i": [(0, [1])], "ls": [(16 * k + 4, [10.0 + k]) for k in range(4)]})
    assert got.tolist() == [6.0, 5.0, 13.0, 1.0]


@pytest.mark.tools("naga")
def test_a_pass_validates_in_one_naga_process_naming_the_stage():
    """``naga.validate_modules``: both stages in one process (what a check costs is mostly
    the process), naga's message without its terminal colours."""
    from fxc.back.tools import process
    good = "@fragment fn main() -> @location(0) vec4<f32> { return vec4<f32>(1.0); }\n"
    bad = ("struct G { w: array<f32, 4>, }\n@group(0) @binding(0) var<uniform> u: G;\n"
           "@fragment fn main() -> @location(0) vec4<f32> { return vec4<f32>(u.w[1]); }\n")
    process.clear_memo()
    before = process.LAUNCHES.get("naga", 0)
    d = Diagnostics()
    assert naga.validate_modules({"vertex": good, "fragment": good}, d)
    assert not naga.validate_modules({"vertex": good, "fragment": bad}, d, what="T/P")
    assert process.LAUNCHES["naga"] - before == 2
    assert [e.code for e in d.errors] == ["E0705"]
    message = d.errors[0].message
    assert message.startswith("naga (WGSL of T/P): ") and "fragment.wgsl" in message
    assert "vertex.wgsl" not in message.split("failed for the following inputs")[-1]
    assert "stride 4 is not a multiple of the required alignment 16" in message
    assert "\x1b" not in message
