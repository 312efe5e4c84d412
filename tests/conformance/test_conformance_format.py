"""The conformance runner itself: the shader_test format, conditions, ULP compares, the
constant-register mapping, error isolation and reporting.

The runner tests use a fake compiler (GLSL written in the test source after ``//GLSL:``) so they
do not depend on fxc's compiler core; drawing is real (moderngl, llvmpipe in CI).
"""
from __future__ import annotations

import json
import re
import struct

import numpy as np
import pytest

from fxc.conformance import conditions, parser, registers, report
from fxc.analysis import ulp
from fxc.conformance.conditions import Env, parse_condition
from fxc.conformance.parser import (DrawQuad, Other, Probe, Require, Sampler, Shader,
                                    ShaderTestSyntaxError, Srv, Uniform, Unsupported, parse_text)
from fxc.conformance.parser import Test as Block
from fxc.conformance.runner import CompileRejected, Runner
from fxc.program import AttributeInfo, Program, SamplerInfo, StageSource, UniformInfo


# --- conditions ------------------------------------------------------------------------------

@pytest.mark.parametrize("text,sm,tags,expected", [
    ("sm<4", 3.0, (), True),
    ("sm<4", 4.0, (), False),
    ("sm>=3.0", 3.0, (), True),
    ("sm>=3", 2.0, (), False),
    ("sm>=4 & glsl", 4.0, ("glsl",), True),
    ("sm>=4 & glsl", 4.0, (), False),
    ("sm<3 | sm>=4", 3.0, (), False),
    ("sm<3 | sm>=4", 5.0, (), True),
    ("!llvmpipe", 3.0, ("llvmpipe",), False),
    ("!d3d12", 3.0, (), True),
    ("vulkan", 3.0, ("glsl",), False),          # unknown tags are false
    ("", 2.0, (), True),
])
def test_conditions(text, sm, tags, expected):
    assert parse_condition(text).holds(Env(sm, frozenset(tags))) is expected


def test_condition_errors_and_models():
    assert conditions.parse_model("4") == 4.0
    assert conditions.parse_model("4.1") == 4.1
    with pytest.raises(conditions.ConditionError):
        parse_condition("sm<four")
    with pytest.raises(conditions.ConditionError):
        parse_condition("a b")


# --- ULP compare -----------------------------------------------------------------------------

def test_ulp_distances():
    assert ulp.distance(0.0, -0.0) == 0                     # +0 and -0 are the same point
    assert ulp.distance(0.0, 1.4e-45) == 1                  # smallest denormal
    assert ulp.distance(1.4e-45, -1.4e-45) == 2             # opposite signs add
    assert ulp.distance(np.float32(3.4028235e38), np.inf) == 1
    one_up = np.nextafter(np.float32(1), np.float32(2))
    assert ulp.distance(1.0, one_up) == 1
    assert ulp.distance(-1.0, -one_up) == 1
    assert ulp.distance(1.0, 2.0) == 2 ** 23
    assert ulp.distance(np.nan, -np.nan) == 0               # any NaN matches any NaN
    assert ulp.distance(np.nan, 1.0) > 2 ** 31
    assert ulp.matches([1.0, 2.0], [1.0, np.nextafter(np.float32(2), np.float32(3))], 1)
    assert not ulp.matches([1.0, 2.0], [1.0, 2.5], 1000)
    assert not ulp.matches(np.inf, np.nan, 2 ** 31)


# --- parsing ---------------------------------------------------------------------------------

FULL = """% a comment line
[require]
shader model >= 3.0
shader model < 5.0   % trailing comment
options: row-major backcompat
wave ops

[sampler 1]
filter linear point linear
address wrap mirror border

[srv 2]
size (2d, 2, 1)
format r32g32 float
levels 2
1 2  3 4
5 6

[srv 3]
size (2d, 1, 1)
format r32-float
0x1p-126

[pixel shader fail(sm<4 | glsl) todo notimpl(sm>=5)]
float4 main() : sv_target
{
% not shader text
    return 7 % 3;
}

[vertex shader]
float4 main(float4 p : position) : sv_position { return p; }

[test]
uniform 0 float4 1 -2.5 inf nan
uniform 4 int -0x10
uniform 5 uint 4294967295
uniform 8 float 1e-45
todo(sm<4) bug(glsl) if(sm>=4 & !llvmpipe) draw quad
probe (1, 2) rgba (0.5, -0.0, inf, -inf) 12
probe (10, 20, 30, 40) rgba (1, 2, 3, 4)
probe all f32(0.25)
probe (3, 4) f32(1, 2)
probe (3, 4) f32(1, 2, 3, 4) 3
probe (5, 6) r (0.5) 2
todo(sm<4) dispatch 1 1 1

[rtv 1]
size (2d, 1, 1)
"""


def test_parse_every_section():
    f = parse_text(FULL, "full.shader_test")
    kinds = [type(s) for s in f.sections]
    assert kinds == [Require, Sampler, Srv, Srv, Shader, Shader, Block, Unsupported]
    req, smp, srv, srv1, ps, vs, test, rtv = f.sections
    assert (req.line, req.min_sm, req.max_sm) == (2, 3.0, 5.0)
    assert req.options == ("row-major", "backcompat") and req.unknown == ("wave ops",)
    assert smp.index == 1 and smp.filter == ("linear", "point", "linear")
    assert smp.address == ("wrap", "mirror", "border")
    assert (srv.index, srv.width, srv.height, srv.format, srv.levels) == (2, 2, 1, "r32g32-float", 2)
    assert srv.data == (1, 2, 3, 4, 5, 6) and srv.channels == 2
    assert srv1.format == "r32-float" and srv1.data == (2.0 ** -126,)
    assert ps.stage == "pixel" and [q.name for q in ps.qualifiers] == ["fail", "todo", "notimpl"]
    assert str(ps.qualifiers[0].cond) == "sm<4 | glsl"
    # comment lines inside shaders become empty lines so line numbers stay right; '%' stays
    assert ps.line == 24 and ps.source_line == 25
    lines = ps.source.splitlines()
    assert lines[0] == "float4 main() : sv_target" and lines[2] == "" and "7 % 3" in lines[3]
    assert vs.stage == "vertex" and vs.qualifiers == ()
    d = test.directives
    assert [type(x) for x in d] == [Uniform, Uniform, Uniform, Uniform, DrawQuad, Probe, Probe,
                                    Probe, Probe, Probe, Probe, Other]
    assert d[0].values[:3] == (1.0, -2.5, np.inf) and np.isnan(d[0].values[3])
    assert d[1].words() == [(0xFFFFFFF0, "i")]
    assert d[2].words() == [(0xFFFFFFFF, "u")]
    assert d[3].words() == [(1, "f")]                        # 1e-45 is the smallest denormal
    assert [q.name for q in d[4].qualifiers] == ["todo", "bug", "if"]
    assert d[5].rect == (1, 2, 2, 3) and d[5].ulps == 12 and d[5].values[2] == np.inf
    assert np.signbit(d[5].values[1])
    assert d[6].rect == (10, 20, 30, 40) and d[6].ulps == 0
    assert d[7].rect == (0, 0, 640, 480) and d[7].kind == "f32" and d[7].values == (0.25,)
    assert d[8].values == (1.0, 2.0) and d[9].ulps == 3
    assert d[10].kind == "f32" and d[10].ulps == 2              # old 'r' spelling
    assert d[11].text == "todo(sm<4) dispatch 1 1 1"
    assert d[11].line == FULL.splitlines().index("todo(sm<4) dispatch 1 1 1") + 1
    assert rtv.name == "rtv 1"


@pytest.mark.parametrize("text,line,message", [
    ("[test]\nprobe (1) rgba (1, 2, 3, 4)\n", 2, "malformed probe position"),
    ("[test]\nprobe (1, 1) rgba (1, 2, 3)\n", 2, "wrong number of probe values"),
    ("[test]\nuniform 0 float3 1 2 3\n", 2, "unknown uniform type"),
    ("[test]\nuniform 0 float4 1 2 3\n", 2, "needs 4 values"),
    ("[test]\nif(sm<x) draw quad\n", 2, "malformed shader model"),
    ("stray\n[test]\n", 1, "outside any section"),
    ("[sampler 0]\nfilter bilinear\n", 2, "unknown sampler filter"),
    ("[sampler 0]\naddress clamp clamp\n", 2, "unknown sampler address"),
    ("[srv 0]\nsize (2d, 2, 2)\n1 2 3 4\n", 1, "has 4 values, its size needs 16"),
    ("[srv 0]\nsize (2darray, 2, 2, 2)\n", 2, "unsupported resource size"),
    ("[srv 0]\nsize (cube, 1)\n1 2 3 4\n", 1, "has 4 values, its size needs 24"),
    ("[srv 0]\nsize (2d, 1, 1)\nformat r8g8b8a8 unorm\n", 3, "unknown format"),
    ("[require]\nshader model >= 3.0 banana\n", 2, "malformed shader model"),
    ("[pixel shader banana]\n", 1, "malformed shader header"),
])
def test_syntax_errors_name_the_line(text, line, message):
    with pytest.raises(ShaderTestSyntaxError) as e:
        parse_text(text, "bad.shader_test")
    assert e.value.line == line and message in e.value.message
    assert str(e.value).startswith(f"bad.shader_test:{line}: ")


def test_attributes_in_shaders_are_not_sections():
    f = parse_text("[pixel shader]\nfloat4 main() : sv_target\n{\n[unroll]\nfor (;;) {}\n}\n"
                   "[test]\ndraw quad\n", "x")
    assert [type(s) for s in f.sections] == [Shader, Block]
    assert "[unroll]" in f.sections[0].source


def test_srv_dimensions_and_subresources():
    f = parse_text("[srv 1]\nsize (cube, 1)\n" + "1.0 2.0 3.0 4.0\n" * 6 +
                   "[srv 2]\nsize (3d, 2, 1, 2)\nformat r32-float\n1 2 3 4\n"
                   "[srv 3]\nsize (2d, 2, 2)\nlevels 2\nformat r32-float\n1 2 3 4 5\n", "x")
    cube, vol, mip = f.sections
    assert (cube.dimension, cube.layers, len(cube.subresources())) == ("cube", 6, 6)
    assert (vol.dimension, vol.level_size(0)) == ("3d", (2, 1, 2))
    assert [(layer, level, t) for layer, level, t in mip.subresources()] == \
        [(0, 0, (1, 2, 3, 4)), (0, 1, (5,))]


def test_effect_and_unknown_sections_are_kept():
    f = parse_text("[effect]\ntechnique t {}\n[preproc]\n#if 1\npass\n#endif\n", "x")
    assert isinstance(f.sections[0], Shader) and f.sections[0].stage == "effect"
    assert isinstance(f.sections[1], Unsupported) and f.sections[1].name == "preproc"


# --- register mapping ------------------------------------------------------------------------

def _cf(values: dict[int, float]) -> registers.ConstantFile:
    c = registers.ConstantFile()
    for off, v in values.items():
        c.write(off, [(struct.unpack("<I", struct.pack("<f", v))[0], "f")])
    return c


def test_offsets_of_vectors_scalars_and_matrices():
    u = UniformInfo
    assert registers.uniform_offsets(u("a", "a", "float4", registers=(1, 1)), 3.0) == [4, 5, 6, 7]
    assert registers.uniform_offsets(u("f", "f", "float", registers=(2, 1)), 3.0) == [8]
    cm = registers.uniform_offsets(u("m", "m", "float4x4", registers=(0, 4)), 3.0)
    rm = registers.uniform_offsets(u("m", "m", "float4x4", row_major=True, registers=(0, 4)), 3.0)
    for r in range(4):
        for c in range(4):
            assert cm[4 * r + c] == 4 * c + r           # column_major: (r, c) at 4c + r
            assert rm[4 * r + c] == 4 * r + c           # row_major: (r, c) at 4r + c
    # float2x3 column_major: three registers (columns) of two rows
    assert registers.uniform_offsets(u("m", "m", "float2x3", registers=(1, 3)), 3.0) == \
        [4, 8, 12, 5, 9, 13]
    # arrays: every element starts a register; matrices take their registers per element
    assert registers.uniform_offsets(u("a", "a", "float2", array_size=3, registers=(0, 3)), 3.0) == \
        [0, 1, 4, 5, 8, 9]
    assert registers.uniform_offsets(u("m", "m", "float2x2", array_size=2, registers=(0, 4)), 3.0) \
        == [0, 4, 1, 5, 8, 12, 9, 13]
    # the compiler's flat offset wins (SM4 packing: b in c0.y)
    assert registers.uniform_offsets(u("b", "b", "float", registers=(0, 1), offset=1), 4.0) == [1]


def test_values_keep_bit_patterns_and_fill():
    c = _cf({0: 1.5, 4: 3.0})
    c.write(8, [(7, "i")])
    f = UniformInfo("f", "f", "float4", registers=(0, 1))
    vals = registers.uniform_values(f, c, 3.0)
    assert vals[0] == 1.5 and vals[1] == pytest.approx(3.3961514e38)   # 0x7f7f7f7f fill
    i = UniformInfo("i", "i", "int", registers=(1, 1))
    assert registers.uniform_values(i, c, 3.0) == [3.0]     # SM2/3 ints live in float registers
    i2 = UniformInfo("i", "i", "int", registers=(2, 1))
    assert registers.uniform_values(i2, c, 4.0) == [7]      # SM4 reads the int bits
    assert registers.uniform_values(i2, c, 3.0)[0] == pytest.approx(1e-44, rel=0.1)
    b = UniformInfo("b", "b", "bool", registers=(0, 1), register_set="b")
    assert registers.uniform_values(b, c, 3.0) == [1]


def test_matrix_values_come_out_in_hlsl_row_order():
    # the 16 floats of c0..c3 are M's columns: M[r][c] = 4r + c + 1
    m = np.arange(1, 17, dtype=np.float32).reshape(4, 4)
    c = _cf({4 * col + row: float(m[row, col]) for row in range(4) for col in range(4)})
    info = UniformInfo("m", "m", "float4x4", registers=(0, 4))
    assert registers.uniform_values(info, c, 3.0) == list(m.flatten())


def test_cbuffer_packing():
    u = UniformInfo
    infos = [u("a", "a", "float"), u("b", "b", "float2"), u("c", "c", "float2"),
             u("d", "d", "float4x4"), u("e", "e", "float", array_size=2), u("f", "f", "float")]
    assert registers.cbuffer_offsets(infos) == {"a": 0, "b": 1, "c": 4, "d": 8, "e": 24, "f": 29}


def test_struct_members_from_glsl():
    code = "struct S\n{\n    vec4 a;\n    float b;\n    mat2 m;\n};\nuniform S s;\n"
    info = UniformInfo("s", "s", "S", registers=(1, 4))
    members = registers.expand_struct(info, code, 3.0)
    assert [(m.name, m.type, m.offset) for m in members] == \
        [("s.a", "float4", 4), ("s.b", "float", 8), ("s.m", "float2x2", 12)]
    arr = registers.expand_struct(UniformInfo("l", "l", "S", array_size=2, registers=(0, 8)),
                                  code, 3.0)
    assert [(m.name, m.offset) for m in arr][3:5] == [("l[1].a", 16), ("l[1].b", 20)]


def test_struct_member_majority_from_hlsl():
    hlsl = ("struct A { row_major float2x2 r; float2x2 c; };\n#pragma pack_matrix(row_major)\n"
            "struct B { float2x2 d; column_major float2x2 e; float4 v : COLOR0; };")
    assert registers.hlsl_row_major_members(hlsl) == {
        ("A", "r"): True, ("A", "c"): False, ("B", "d"): True, ("B", "e"): False,
        ("B", "v"): True}
    code = "struct A\n{\n    mat2 r;\n    mat2 c;\n};\nuniform A a;\n"
    members = registers.expand_struct(UniformInfo("a", "a", "A", registers=(0, 4)), code, 3.0,
                                      hlsl)
    assert [(m.name, m.row_major, m.offset) for m in members] == [("a.r", True, 0), ("a.c", False, 8)]
    assert registers.uniform_offsets(members[0], 3.0) == [0, 1, 4, 5]


def test_sampler_slots_honour_explicit_registers():
    src = "sampler a : register(s3);\nsampler b;\nTexture2D t : register(t5);\nSamplerState ss;"
    assert registers.sampler_slots(SamplerInfo("a", "a", None, unit=0), src, 3.0) == (3, 3)
    assert registers.sampler_slots(SamplerInfo("b", "b", None, unit=1), src, 3.0) == (1, 1)
    assert registers.sampler_slots(SamplerInfo("t_ss", "ss", "t", unit=0), src, 4.0) == (5, 0)


def test_implicit_registers_count_only_what_the_code_reads():
    # 't.Sample(s, uv)' combines texture t with state s: at SM1-3 the combination is the one
    # s# register (s itself, never read alone, takes none); at SM4 t is t0 and s is s0.
    infos = [SamplerInfo("s", "s", None, unit=0), SamplerInfo("t_s", "s", "t", unit=1)]
    code = "uniform sampler2D s;\nuniform sampler2D t_s;\nvoid main() { texture(t_s, uv); }"
    assert registers.implicit_registers(infos, code, 3.0) == {"t_s": (0, 0)}
    assert registers.implicit_registers(infos, code, 4.0) == {"t_s": (0, 0)}
    # both read: at SM1-3 the combined sampler comes before the plain one; at SM4 the bare
    # sampler's own texture comes before the declared texture
    infos[1].pair = True
    both = code.replace("texture(t_s, uv);", "texture(t_s, uv) + texture(s, uv);")
    assert registers.implicit_registers(infos, both, 3.0) == {"t_s": (0, 0), "s": (1, 1)}
    assert registers.implicit_registers(infos, both, 4.0) == {"s": (0, 0), "t_s": (1, 0)}
    # an explicit register still wins over the implicit numbering
    src = "Texture2D t : register(t2); SamplerState s;"
    assert registers.sampler_slots(infos[1], src, 4.0, (0, 0)) == (2, 0)


def test_implicit_registers_follow_declaration_and_first_use():
    # d3dcompiler: at SM1-3 arrays come first (a block through the highest element read: c[1]
    # is s1), then combined samplers in the order of their sampler states, then plain samplers
    # in declaration order (whatever order the code reads them in); at SM4 a sampler read
    # without a texture gets its texture in the order the code first reads it (c: t0-t1).
    src = ("sampler a; sampler b; sampler c[2]; Texture2D t;\n"
           "float4 main() : sv_target { return tex2D(c[1], 0) + tex2D(b, 0) + tex2D(a, 0)"
           " + t.Sample(b, 0) + t.Sample(a, 0); }")
    infos = [SamplerInfo("a", "a", None, unit=0), SamplerInfo("b", "b", None, unit=1),
             SamplerInfo("c_1", "c[1]", None, unit=2),
             SamplerInfo("t_b", "b", "t", unit=3, pair=True),
             SamplerInfo("t_a", "a", "t", unit=4, pair=True)]
    code = "void main() { " + " + ".join(f"texture({i.name}, uv)" for i in infos) + "; }"
    sm3 = registers.implicit_registers(infos, code, 3.0, src)
    assert sm3 == {"c_1": (1, 1), "t_a": (2, 2), "t_b": (3, 3), "a": (4, 4), "b": (5, 5)}
    sm4 = registers.implicit_registers(infos, code, 4.0, src)
    assert {k: v[0] for k, v in sm4.items()} == {"c_1": 1, "b": 2, "a": 3, "t_b": 4, "t_a": 4}


# --- the runner with a fake compiler ---------------------------------------------------------

VS = """#version 330
in vec2 a_POSITION0;
uniform vec2 fxc_PixelAdjust;
void main() { vec4 p = vec4(a_POSITION0, 0, 1); p.xy += fxc_PixelAdjust * p.w; p.y = -p.y;
              gl_Position = p; }"""


def fake_compile(source, path, profile, options):
    if "REJECT" in source:
        raise CompileRejected(f"{path}: error: rejected")
    if "CRASH" in source:
        raise RuntimeError("compiler exploded")
    body = re.search(r"//GLSL:(.*)", source).group(1)
    unis = [UniformInfo(m.group(1), m.group(1), m.group(2), registers=(int(m.group(3)), 1))
            for m in re.finditer(r"//U:(\w+):(\w+):(\d+)", source)]
    glsl = {"float4": "vec4", "float": "float", "float4x4": "mat4"}
    decl = "".join(f"uniform {glsl[u.type]} {u.name};\n" for u in unis)
    fs = f"#version 330\n{decl}uniform sampler2D s0;\nout vec4 o;\nvoid main() {{ {body} }}\n"
    return Program("", "main", "glsl330",
                   vertex=StageSource("vertex", VS, "vs", profile),
                   fragment=StageSource("fragment", fs, "main", profile), uniforms=unis,
                   samplers=[SamplerInfo("s0", "s0", None, unit=0)],
                   attributes=[AttributeInfo("a_POSITION0", "POSITION0", "float4")])


@pytest.fixture(scope="module")
def backend():
    from fxc.conformance.gl import GLBackend
    return GLBackend()


def run(text, backend, models=(3.0,)):
    return Runner(compile_fn=fake_compile, backend=backend, models=models).run_file(
        parse_text(text, "t.shader_test"))


def test_probes_pass_and_fail_with_ulp_tolerance(backend):
    res = run("""[pixel shader]
//GLSL: o = vec4(1.0, 2.0, -0.0, 0.5);
[test]
draw quad
probe (0, 0) rgba (1, 2, 0, 0.5)
probe (0, 0, 640, 480) rgba (1, 2, 0, 0.5)
[test]
probe (5, 7) rgba (1, 2, 0, 0.50000006)
[test]
probe (5, 7) rgba (1, 2, 0, 0.50000006) 1
[test]
probe (5, 7) f32(1, 2) 0
probe (5, 7) f32(1.0000001)
""", backend)
    assert [r.status for r in res] == ["pass", "fail", "pass", "fail"]
    f = res[1].failures[0]
    assert (f.line, f.x, f.y, f.distance, f.ulps) == (8, 5, 7, 1, 0)
    assert f.expected[3] == np.float32(0.50000006) and f.got == (1.0, 2.0, -0.0, 0.5)
    assert [x.line for x in res[3].failures] == [13]


def test_uniforms_map_to_registers(backend):
    res = run("""[pixel shader]
//GLSL: o = a + vec4(M[1][0]);
//U:a:float4:1
//U:M:float4x4:2
[test]
uniform 4 float4 1 2 3 4
uniform 8 float4 0 10 20 30
draw quad
probe (0, 0) rgba (11, 12, 13, 14)
""", backend)
    # M is column_major at c2..c5: c2 is its column 0, so M[1][0] (HLSL row 1, col 0) is 10
    assert [r.status for r in res] == ["pass"], res[0].reason


def test_fail_shaders_and_isolation(backend):
    res = run("""[pixel shader fail]
REJECT
[pixel shader fail(sm<4)]
//GLSL: o = vec4(1);
[pixel shader]
CRASH
[test]
draw quad
probe (0, 0) rgba (1, 1, 1, 1)
[pixel shader]
//GLSL: o = vec4(3);
[test]
draw quad
probe (0, 0) rgba (3, 3, 3, 3)
[pixel shader]
REJECT
[test]
draw quad
[pixel shader notimpl]
//GLSL: o = vec4(1);
[test]
draw quad
[pixel shader]
//GLSL: o = vec4(1);
[pixel shader]
REJECT
""", backend, models=(3.0, 4.0))
    by = {(r.line, r.sm): (r.kind, r.status) for r in res}
    assert by[(1, 3.0)] == ("compile", "pass")            # rejected as D3D does
    assert by[(3, 3.0)] == ("compile", "fail")            # compiled but must be rejected
    assert by[(3, 4.0)] == ("compile", "pass")            # fail(sm<4) does not hold at 4.0
    assert by[(7, 3.0)] == ("test", "error")              # the crash stays in its case...
    assert "compiler exploded" in next(r.reason for r in res if r.line == 7)
    assert by[(12, 3.0)] == ("test", "pass")              # ...and the run goes on
    assert by[(17, 3.0)] == ("test", "fail")              # a valid shader was rejected
    assert by[(21, 3.0)] == ("test", "skip")              # notimpl: d3dcompiler rejects it
    assert by[(23, 3.0)] == ("compile", "pass")           # unused shader must compile
    assert by[(25, 3.0)] == ("compile", "fail")           # unused and rejected


def test_requirements_conditions_and_unsupported(backend):
    res = run("""[require]
shader model >= 4.0
[pixel shader]
//GLSL: o = vec4(1);
[test]
draw quad
[require]
float64
[test]
draw quad
[require]
[pixel shader]
//GLSL: o = vec4(2);
[test]
if(sm<4) draw quad
if(sm>=4) probe (0, 0) rgba (9, 9, 9, 9)
probe (0, 0) rgba (2, 2, 2, 2)
[test]
todo(sm<4) dispatch 1 1 1
[test]
probe (0, 0) rgba (2, 2, 2, 2)
probe uav 1 (0, 0) rgba (2, 2, 2, 2)
[rtv 1]
size (2d, 1, 1)
[test]
draw quad
""", backend)
    assert [(r.status, r.reason) for r in res] == [
        ("skip", "needs shader model >= 4"),
        ("skip", "unsupported requirement 'float64'"),
        ("pass", ""),
        ("skip", "unsupported directive 'dispatch'"),
        ("skip", "unsupported probe target 'uav 1'"),
        ("pass", ""),           # a second target adds an output: drawing to rtv 0 still runs
    ]


def test_probe_before_draw_and_bad_files(backend, tmp_path):
    res = run("[pixel shader]\n//GLSL: o = vec4(1);\n[test]\nprobe (0, 0) rgba (1, 1, 1, 1)\n"
              "[test]\ndraw quad\nprobe (640, 0) rgba (1, 1, 1, 1)\n", backend)
    assert res[0].status == "error" and "probe before any draw" in res[0].reason
    assert res[1].status == "error" and "outside the 640x480 target" in res[1].reason
    bad = tmp_path / "bad.shader_test"
    bad.write_text("[test]\nprobe (0) rgba (1, 1, 1, 1)\n")
    r = Runner(compile_fn=fake_compile, backend=backend).run_path(str(bad))
    # the malformed [test] is that block's error at each model, not the whole file's
    assert [(x.status, x.line, x.kind, x.sm) for x in r] == [
        ("error", 1, "test", sm) for sm in (2.0, 3.0, 4.0)]
    assert r[0].reason.startswith("syntax: line 2: malformed probe position")


def test_position_dependent_shaders_get_the_full_target(backend):
    res = run("""[pixel shader]
//GLSL: o = vec4(floor(gl_FragCoord.xy), 0, 1); /* VPOS */
[test]
draw quad
probe (0, 0) rgba (0, 0, 0, 1)
probe (639, 479) rgba (639, 479, 0, 1)
probe (100, 50, 101, 51) rgba (100, 50, 0, 1)
""", backend)
    assert res[0].status == "pass", report.failure_lines(res[0])


def test_textures_bind_by_register(backend):
    res = run("""[srv 0]
size (2d, 2, 2)
1 0 0 1   0 1 0 1
0 0 1 1   1 1 1 1
[sampler 0]
filter point point point
address wrap wrap wrap
[pixel shader]
//GLSL: o = texture(s0, vec2(1.25, 0.75));
[test]
draw quad
probe (0, 0) rgba (0, 0, 1, 1)
""", backend)
    assert res[0].status == "pass", report.failure_lines(res[0])


# --- reporting and the CLI -------------------------------------------------------------------

def test_report_json_and_failure_lines(backend):
    res = run("""[pixel shader]
//GLSL: o = vec4(1);
[test]
draw quad
probe (0, 0) rgba (1, 1, 1, 2)
[require]
shader model >= 5.0
[test]
draw quad
""", backend)
    j = report.to_json(res, [3.0])
    json.dumps(j)
    assert j["totals"] == {"pass": 0, "fail": 1, "error": 0, "skip": 1}
    assert j["files"]["t.shader_test"]["skip_reasons"] == {"needs shader model >= 5": 1}
    assert j["results"][0]["failures"][0]["expected"] == [1.0, 1.0, 1.0, 2.0]
    lines = report.failure_lines(res[0])
    assert lines[0].startswith("t.shader_test:3: [sm3.0] FAIL test")
    assert "t.shader_test:5: probe (0, 0) rgba (1, 1, 1, 2)" in lines[1]
    assert "expected (1, 1, 1, 2) got (1, 1, 1, 1)" in lines[2]


def test_cli_exit_status_and_json(tmp_path, monkeypatch, capsys):
    from fxc.cli import main
    from fxc.conformance import runner
    monkeypatch.setattr(runner, "fxc_compile", fake_compile)
    good = tmp_path / "good.shader_test"
    good.write_text("[pixel shader]\n//GLSL: o = vec4(1);\n[test]\ndraw quad\n"
                    "probe (0, 0) rgba (1, 1, 1, 1)\n")
    bad = tmp_path / "sub" / "bad.shader_test"
    bad.parent.mkdir()
    bad.write_text("[pixel shader]\n//GLSL: o = vec4(1);\n[test]\ndraw quad\n"
                   "probe (0, 0) rgba (2, 1, 1, 1)\n")
    assert main(["conformance", "--in-process", str(good)]) == 0
    capsys.readouterr()
    assert main(["conformance", "--in-process", str(tmp_path), "--json", "--sm", "2.0,3.0"]) == 1
    out = json.loads(capsys.readouterr().out)
    assert out["models"] == [2.0, 3.0] and out["totals"]["fail"] == 2 and out["totals"]["pass"] == 2
    assert "llvmpipe" in out["renderer"]
    assert main(["conformance", "--in-process", str(tmp_path), "--report-only"]) == 0
    assert main(["conformance", str(tmp_path / "missing.shader_test")]) == 2


def test_target_content_survives_a_change_of_size(backend):
    res = run("""[pixel shader]
//GLSL: o = vec4(5);
[test]
draw quad
[pixel shader]
//GLSL: if (gl_FragCoord.x < 320.0) discard; o = vec4(1); /* VPOS */
[test]
draw quad
probe (0, 0, 320, 480) rgba (5, 5, 5, 5)
probe (320, 0, 640, 480) rgba (1, 1, 1, 1)
[pixel shader]
//GLSL: o = vec4(2);
[test]
draw quad
probe (0, 0, 640, 480) rgba (2, 2, 2, 2)
""", backend)
    assert [r.status for r in res] == ["pass", "pass", "pass"], [report.failure_lines(r) for r in res]


def test_standalone_sections_are_skipped_not_blocking(backend):
    res = run("""[effect]
technique t {}
[preproc]
#if 1
pass
#endif
[pixel shader]
//GLSL: o = vec4(1);
[test]
draw quad
probe (0, 0) rgba (1, 1, 1, 1)
[compute shader]
[numthreads(1, 1, 1)]
void main() {}
[test]
draw quad
""", backend)
    assert [(r.line, r.status, r.reason) for r in res] == [
        (1, "skip", "unsupported section [effect]"),
        (3, "skip", "unsupported section [preproc]"),
        (9, "pass", ""),
        (12, "skip", "compute shaders are not run"),
        (15, "pass", ""),       # only dispatches use a compute shader: draws go on
    ]
