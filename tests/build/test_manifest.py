"""The manifest per target, checked against the compiled code itself: bindings and block
offsets read back from the SPIR-V by spirv-cross's reflection (an implementation independent
of fxc's own SPIR-V reader), and declarations read back from the GLSL text."""
from __future__ import annotations

import json
import os
import re
import subprocess

import needs

from fxc.cli import main

FX = """float4x4 WorldViewProj;
float3 LightDir = {0, 0, 1};
float Gloss[3];
float4 Tint;
texture DiffuseTex;
sampler2D DiffuseSampler = sampler_state { Texture = <DiffuseTex>; MinFilter = LINEAR;
                                           AddressU = CLAMP; };
texture NormalTex;
sampler2D NormalSampler = sampler_state { Texture = <NormalTex>; MagFilter = POINT; };
struct VIn { float4 p : POSITION; float3 n : NORMAL; float2 uv : TEXCOORD0; };
struct VOut { float4 p : POSITION; float2 uv : TEXCOORD0; float3 n : TEXCOORD1; };
VOut VS(VIn i) { VOut o; o.p = mul(i.p, WorldViewProj); o.uv = i.uv; o.n = i.n; return o; }
float4 PS(VOut i) : COLOR {
    float3 n = tex2D(NormalSampler, i.uv).xyz;
    float d = saturate(dot(n + i.n, LightDir)) * Gloss[2];
    return tex2D(DiffuseSampler, i.uv) * d * Tint;
}
technique Main { pass P0 { ZEnable = true; CullMode = CW; AlphaBlendEnable = false;
    VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""




def compile_to(tmp_path, target: str) -> dict:
    src = tmp_path / "e.fx"
    src.write_text(FX)
    out = tmp_path / target
    assert main(["compile", str(src), "--all", "-T", target, "-o", str(out), "-q"]) == 0
    return json.loads((out / "manifest.json").read_text())


def reflect(path) -> dict:
    text = subprocess.run([needs.on_path("spirv-cross"), str(path), "--reflect"], check=True,
                          capture_output=True, text=True).stdout
    return json.loads(text)


def test_spirv_manifest_matches_spirv_cross_reflection(tmp_path):
    m = compile_to(tmp_path, "spirv")
    [prog] = m["programs"]
    block = prog["uniform_block"]
    members = {x["name"]: x for x in block["members"]}
    # std140: mat4 at 0, vec3 at 64, float[3] with a 16-byte stride, vec4 after it
    assert members["LightDir"]["offset"] != 0 and block["binding"] == 0
    for stage in ("vertex", "fragment"):
        r = reflect(tmp_path / "spirv" / prog["stages"][stage]["file"])
        [ubo] = r["ubos"]
        assert (ubo["set"], ubo["binding"], ubo["block_size"]) == \
            (block["set"], block["binding"], block["size"])
        t = r["types"][ubo["type"]]
        assert t["name"] == block["name"] == "fxc_Globals"
        assert [(x["name"], x["offset"]) for x in t["members"]] == \
            [(x["name"], x["offset"]) for x in block["members"]]
        if stage == "fragment":
            images = {i["name"]: (i["set"], i["binding"]) for i in r["separate_images"]}
            samplers = {s["name"]: (s["set"], s["binding"]) for s in r["separate_samplers"]}
            assert images == {t["name"]: (t["set"], t["binding"]) for t in prog["textures"]}
            assert samplers == {s["name"]: (s["set"], s["binding"]) for s in prog["samplers"]}
            assert len(set(images.values()) | set(samplers.values())) == 4   # all distinct
        else:
            inputs = {i["name"]: i["location"] for i in r["inputs"]}
            assert inputs == {a["name"]: a["location"] for a in prog["attributes"]}
    # the layout the engine needs, and the states of the pass and of each sampler
    assert members["Gloss"]["size"] == 48 and members["Gloss"]["type"] == "float[3]"
    assert members["Tint"]["offset"] == members["Gloss"]["offset"] + 48
    assert members["LightDir"]["parameter"] == "LightDir"
    states = {s["name"]: s["value"] for s in prog["render_states"]}
    assert states == {"ZEnable": True, "CullMode": "CW", "AlphaBlendEnable": False}
    by_sampler = {s["sampler"]: s for s in prog["samplers"]}
    assert by_sampler["DiffuseSampler"]["states"] == {"MinFilter": "LINEAR", "AddressU": "CLAMP"}
    assert by_sampler["DiffuseSampler"]["texture"] == "DiffuseTex"
    assert by_sampler["NormalSampler"]["states"] == {"MagFilter": "POINT"}


def test_glsl450_manifest_matches_the_glsl_declarations(tmp_path):
    m = compile_to(tmp_path, "glsl450")
    [prog] = m["programs"]
    frag = (tmp_path / "glsl450" / prog["stages"]["fragment"]["file"]).read_text()
    block = prog["uniform_block"]
    assert re.search(rf"layout\(std140, binding = {block['binding']}\) uniform {block['name']}",
                     frag)
    for t in prog["textures"]:
        assert re.search(rf"layout\(binding = {t['binding']}\) uniform texture2D {t['name']};",
                         frag), t
    for s in prog["samplers"]:
        assert re.search(rf"layout\(binding = {s['binding']}\) uniform sampler {s['name']};",
                         frag), s
    vert = (tmp_path / "glsl450" / prog["stages"]["vertex"]["file"]).read_text()
    for a in prog["attributes"]:
        assert re.search(rf"layout\(location = {a['location']}\) in \w+ {a['name']};", vert)


def test_glsl330_manifest_matches_the_glsl_declarations(tmp_path):
    m = compile_to(tmp_path, "glsl330")
    [prog] = m["programs"]
    assert "uniform_block" not in prog and "textures" not in prog
    code = "".join((tmp_path / "glsl330" / f).read_text() for f in m["files"])
    for u in prog["uniforms"]:
        base = u["name"].split("[")[0]
        assert re.search(rf"uniform \w+ {re.escape(base)}\b", code), u
    units = sorted(s["unit"] for s in prog["samplers"])
    assert units == [0, 1]
    for s in prog["samplers"]:
        assert re.search(rf"uniform sampler2D {s['name']};", code), s
    vert = (tmp_path / "glsl330" / prog["stages"]["vertex"]["file"]).read_text()
    for a in prog["attributes"]:
        assert re.search(rf"layout\(location = {a['location']}\) in \w+ {a['name']};", vert)


# A Metal stage function as spirv-cross writes it: one line, `vertex|fragment RET NAME(ARGS)`.
METAL_FUNCTION = re.compile(r"^(vertex|fragment) \S+ (\w+)\((.*)\)$", re.M)
METAL_INDEX = re.compile(r"\[\[(buffer|texture|sampler|attribute|color)\((\d+)\)\]\]")


def test_msl_manifest_gives_the_metal_argument_indices(tmp_path):
    """What an engine binds on Metal, read back from the Metal text: every argument index is
    the manifest's binding of that resource, every vertex input's [[attribute(n)]] its
    attribute location, and each stage's function is the one the file declares."""
    needs.tools(*needs.TARGET_TOOLS["msl"])
    root = os.path.join(os.path.dirname(__file__), "..", "..", "samples")
    effects = [os.path.join(root, "texturing.fx"), os.path.join(root, "multitexture.fx")]
    (tmp_path / "e.fx").write_text(FX)
    effects.append(str(tmp_path / "e.fx"))
    (tmp_path / "s.fx").write_text(SIXTEEN)
    effects.append(str(tmp_path / "s.fx"))
    checked = 0
    for n, fx in enumerate(effects):
        out = tmp_path / f"out{n}"
        assert main(["compile", fx, "--all", "-T", "msl", "-o", str(out), "-q"]) == 0
        m = json.loads((out / "manifest.json").read_text())
        for prog in m["programs"]:
            block = prog["uniform_block"]
            textures = {t["name"]: t for t in prog["textures"]}
            samplers = {s["name"]: s for s in prog["samplers"]}
            # Metal has no descriptor sets: a binding alone names a resource only in one set
            assert {r["set"] for r in [block, *textures.values(), *samplers.values()]} == {0}
            bound: dict[str, set[str]] = {"texture": set(), "sampler": set()}
            for stage, st in prog["stages"].items():
                code = (out / st["file"]).read_text()
                assert "[[user(fake" not in code
                [(kind, function, args)] = METAL_FUNCTION.findall(code)
                assert (kind, function) == (stage, st["function"]) and st["entry"] != function
                found = METAL_INDEX.findall(args)
                assert ("buffer", str(block["binding"])) in found
                assert re.search(rf"constant {block['name']}& \w+ "
                                 rf"\[\[buffer\({block['binding']}\)\]\]", args)
                for space, name, index in re.findall(
                        r"(texture|sampler)\w*(?:<\w+>)? (\w+) \[\[\1\((\d+)\)\]\]", args):
                    table = textures if space == "texture" else samplers
                    assert int(index) == table[name]["binding"], (fx, name)
                    bound[space].add(name)
                # every index in the arguments is one of those (nothing bound elsewhere)
                assert len(found) == 1 + len(re.findall(r"\[\[(?:texture|sampler)\(", args))
                if stage == "vertex":
                    inputs = re.search(r"struct main0_in\n\{\n(.*?)\n\};", code, re.S)
                    got = dict(re.findall(r" (\w+) \[\[attribute\((\d+)\)\]\];",
                                          inputs.group(1)))
                    assert got == {a["name"]: str(a["location"]) for a in prog["attributes"]}
                else:
                    got = dict(re.findall(r" (\w+) \[\[color\((\d+)\)\]\];", code))
                    assert got == {o["name"]: str(o["location"]) for o in prog["outputs"]}
                checked += 1
            assert bound == {"texture": set(textures), "sampler": set(samplers)}, fx
            assert "[[buffer(n)]]" in prog["note"]
    assert checked == 2 * (2 + 1 + 1 + 1)   # texturing: 2 passes; the others one each


# ps_3_0's 16 samplers, each sampled: the most a D3D9 pixel shader binds, and what Metal's 16
# sampler slots hold (the SPIR-V's bindings, 1 + 2u and 2 + 2u, reach 32)
SIXTEEN = "".join(f"texture T{u}; sampler2D S{u} = sampler_state {{ Texture = <T{u}>; }};\n"
                  for u in range(16)) + """float4 Tint;
float4 PS(float2 uv : TEXCOORD0) : COLOR
{ return Tint * (""" + " + ".join(f"tex2D(S{u}, uv)" for u in range(16)) + """); }
texture TV; sampler2D SV = sampler_state { Texture = <TV>; };
float4 VS(float4 p : POSITION, inout float2 uv : TEXCOORD0) : POSITION
{ return p + tex2Dlod(SV, float4(uv, 0, 0)); }
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""


def test_msl_binds_sixteen_samplers_in_metals_sixteen_slots(tmp_path):
    needs.tools(*needs.TARGET_TOOLS["msl"])
    (tmp_path / "s.fx").write_text(SIXTEEN)
    assert main(["compile", str(tmp_path / "s.fx"), "--all", "-T", "msl", "-o",
                 str(tmp_path / "out"), "-q"]) == 0
    [prog] = json.loads((tmp_path / "out" / "manifest.json").read_text())["programs"]
    # and the vertex shader's own sampler: Metal's tables are per function, so it is index 0
    # of the vertex function's, beside the fragment function's 0..15
    for stage, want in (("fragment", list(range(16))), ("vertex", [0])):
        code = (tmp_path / "out" / prog["stages"][stage]["file"]).read_text()
        for space in ("texture", "sampler"):
            indices = sorted(int(n) for n in re.findall(rf"\[\[{space}\((\d+)\)\]\]", code))
            assert indices == want, (stage, space)
            listed = sorted(r["binding"] for r in prog[space + "s"] if stage in r["stages"])
            assert listed == want, (stage, space)
    code = (tmp_path / "out" / prog["stages"]["fragment"]["file"]).read_text()
    assert prog["uniform_block"]["binding"] == 0
    assert re.search(r"\[\[buffer\(0\)\]\]", code)


def test_spirv_reader_agrees_on_every_sample(tmp_path):
    """fxc's own reflection (fxc/back/tools/spirv.py) against spirv-cross on real effects."""
    from fxc.back.tools.spirv import reflect as own
    root = os.path.join(os.path.dirname(__file__), "..", "..", "samples")
    for name in ("bloom.fx", "normalmap.fx", "multitexture.fx"):
        out = tmp_path / name
        assert main(["compile", os.path.join(root, name), "--all", "-T", "spirv", "-o",
                     str(out), "-q"]) == 0
        for f in sorted(os.listdir(out)):
            if not f.endswith(".spv"):
                continue
            r = reflect(out / f)
            got = {(x.kind, x.set, x.binding, x.size) for x in own((out / f).read_bytes())}
            want = {("uniform_block", u["set"], u["binding"], u["block_size"])
                    for u in r.get("ubos", [])}
            want |= {("texture", u["set"], u["binding"], 0) for u in r.get("separate_images", [])}
            want |= {("sampler", u["set"], u["binding"], 0)
                     for u in r.get("separate_samplers", [])}
            assert got == want, (name, f)


def test_the_runtime_host_helpers_read_the_compile_manifest(tmp_path):
    """fxc.runtime.host.program_from_manifest on what ``fxc compile -o`` wrote: the code comes
    from the stage files, the reflection from the manifest, equal to the compiler's Program."""
    from fxc import api
    from fxc.runtime.host import program_from_manifest
    m = compile_to(tmp_path, "glsl330")
    [entry] = m["programs"]
    prog = program_from_manifest(entry, folder=str(tmp_path / "glsl330"))
    direct = api.load(tmp_path / "e.fx").compile("Main", "P0", "glsl330")
    assert prog.vertex.code == direct.vertex.code and prog.fragment.code == direct.fragment.code
    assert [(u.name, u.parameter, u.type) for u in prog.uniforms] == \
        [(u.name, u.parameter, u.type) for u in direct.uniforms]
    assert [(s.name, s.sampler, s.texture, s.unit) for s in prog.samplers] == \
        [(s.name, s.sampler, s.texture, s.unit) for s in direct.samplers]
    assert prog.attributes == direct.attributes and prog.outputs == direct.outputs
    assert prog.half_pixel == direct.half_pixel


def _manifest(programs, *, target, source, folder, files):
    """The manifest as a dict, independently of fxc/build/manifest.py's text: the header,
    ``source`` relative to the folder with '/', then the programs."""
    from fxc import __version__
    rel = os.path.relpath(os.path.abspath(source), os.path.abspath(folder))
    return {"generator": "fxc", "version": __version__, "format": 2,
            "source": rel.replace(os.sep, "/"), "target": target,
            "files": list(files), "programs": programs}


def test_the_manifest_text_is_json_dumps_of_the_manifest(tmp_path):
    """writer.py writes ``manifest_text`` (a cache hit keeps the programs' JSON text and imports
    no json): byte for byte what json.dumps(manifest, indent=2) gives, for real programs
    and for names json has to escape."""
    from fxc.build.manifest import manifest_text, programs_text
    src = tmp_path / "e.fx"
    src.write_text(FX)
    assert main(["compile", str(src), "--all", "-T", "spirv", "-o", str(tmp_path / "o"), "-q",
                 "--no-cache"]) == 0
    real = json.loads((tmp_path / "o" / "manifest.json").read_text())["programs"]
    odd = [{"technique": 'q"u\\o\u00e9\u2028\x7f', "n": [1, 2.5, None, True, {}, []]}]
    for programs in (real, odd, []):
        for source, files in ((str(src), ["a.spv", "b.spv"]), ("dir/\u00e9 \"x\".fx", []),
                              ("t\\ab.fx", ["\x01"])):
            kw = dict(target="spirv", source=source, folder=str(tmp_path / "o"), files=files)
            assert manifest_text(programs_text(programs), **kw) == \
                json.dumps(_manifest(programs, **kw), indent=2) + "\n"


def test_each_program_gives_its_parameters_initial_values_semantics_and_annotations(tmp_path):
    """A host of a target whose shaders hold no initial values (uniform blocks: spirv, ...)
    reads them from the manifest: each parameter a program's uniforms come from, as
    `fxc info --json` gives it (uvScale's 1.0 was nowhere in a spirv compile's outputs)."""
    import contextlib
    import io
    fx = os.path.join(os.path.dirname(__file__), "..", "..", "samples", "texturing.fx")
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["info", fx, "--json"]) == 0
    info = {p["name"]: p for p in json.loads(out.getvalue())["parameters"]}
    for target in ("spirv", "glsl330"):
        dest = tmp_path / target
        assert main(["compile", fx, "--all", "-T", target, "-o", str(dest), "-q"]) == 0
        for prog in json.loads((dest / "manifest.json").read_text())["programs"]:
            used = {u["parameter"] for u in prog["uniforms"] if u["parameter"]}
            assert set(prog["parameters"]) == used and used
            for name, p in prog["parameters"].items():
                want = info[name]
                assert (p["type"], p["semantic"], p["initial"], p["row_major"]) == \
                    (want["type"], want["semantic"], want["initial"], want["row_major"])
                assert p["annotations"] == {a["name"]: a["value"]
                                            for a in want["annotations"]}
            assert prog["parameters"]["uvScale"]["initial"] == 1.0
            assert prog["parameters"]["matWVP"]["semantic"] == "WorldViewProjection"


def test_spirv_and_wgsl_stages_name_the_entry_point_a_pipeline_asks_for(tmp_path):
    """Vulkan's pName and WebGPU's entryPoint: each stage's `function` is the module's own
    entry point (read back here from spirv-dis and from the WGSL text), never the HLSL
    `entry` (std_VS named no entry point of the module)."""
    needs.tools(*needs.TARGET_TOOLS["wgsl"])
    fx = os.path.join(os.path.dirname(__file__), "..", "..", "samples", "bloom.fx")
    for target in ("spirv", "wgsl"):
        out = tmp_path / target
        assert main(["compile", fx, "--all", "-T", target, "-o", str(out), "-q"]) == 0
        for prog in json.loads((out / "manifest.json").read_text())["programs"]:
            for stage, st in prog["stages"].items():
                path = out / st["file"]
                if target == "spirv":
                    dis = subprocess.run([needs.on_path("spirv-dis"), str(path)],
                                         capture_output=True, text=True, check=True).stdout
                    [name] = re.findall(r'OpEntryPoint \w+ %\w+ "(\w+)"', dis)
                else:
                    [name] = re.findall(rf"@{stage}\s+fn\s+(\w+)\s*\(", path.read_text())
                # README: the modules' entry point is main (msl's main0)
                assert st["function"] == name == "main" != st["entry"], (target, st)


TYPES = """struct Light { float3 pos; float range; float4 color; };
float s; float3 v3; float4 v4; float3x3 m33; float4x3 m43; float3x4 m34; float4x4 m44;
int i1; int3 i3; bool b1; float arr[4]; float4x4 marr[2]; Light light; Light lights[2];
float4 VS(float4 p : POSITION) : POSITION { return mul(p, m44) * light.range + v4; }
float4 PS() : COLOR {
    float r = s + v3.y + m33[1][1] + m43[2][2] + m34[2][3] + i1 + i3.z + (b1 ? 1 : 0)
              + arr[1] + marr[1][2][2] + lights[1].color.w;
    return r;
}
technique T { pass P { VertexShader = compile vs_3_0 VS(); PixelShader = compile ps_3_0 PS(); } }
"""


def _wgsl_block_types(code: str) -> list[str]:
    """The member types of the struct of the WGSL's `var<uniform>`, one member a line."""
    struct = re.search(r"var<uniform> \w+: (\w+);", code).group(1)
    body = code.split(f"struct {struct} {{\n", 1)[1].split("\n}", 1)[0]
    return [line.strip().rstrip(",").split(": ", 1)[1] for line in body.splitlines()]


def _msl_block_types(code: str) -> list[str]:
    """The member types of the struct of the Metal function's [[buffer(0)]], one a line
    (`TYPE NAME;`, `TYPE NAME[N];`), spirv-cross's `char _mN_pad[K]` padding left out."""
    struct = re.search(r"constant (\w+)& \w+ \[\[buffer\(0\)\]\]", code).group(1)
    body = code.split(f"struct {struct}\n{{\n", 1)[1].split("\n};", 1)[0]
    out = []
    for line in body.splitlines():
        type_, name = line.strip().rstrip(";").rsplit(" ", 1)
        if type_ != "char":
            out.append(type_ + (name[name.index("["):] if "[" in name else ""))
    return out


def test_wgsl_and_msl_manifests_name_block_members_with_the_codes_types(tmp_path):
    """The uniform block's member types were GLSL's for wgsl and msl too (mat4, vec3, float[4]),
    which neither language has: a host writing the block's struct from the manifest got
    names its shader language does not know. Each is now the type the target's code
    declares, read back from the code here: WGSL's vec4<f32>, mat4x4<f32>, and for float[4]
    array<vec4<f32>, 4> (std140's stride 16, which WGSL's array<f32, 4> has not:
    fxc/back/glsl/padded.py), MSL's float4x4, packed_float3 and the float4[4] spirv-cross lays a std140 float[4] out
    as; glsl450 and spirv keep GLSL's (spirv's reflection, glsl450's own language)."""
    needs.tools(*needs.TARGET_TOOLS["wgsl"], *needs.TARGET_TOOLS["msl"])
    (tmp_path / "t.fx").write_text(TYPES)
    glsl = []
    for target, suffix, read in (("wgsl", "wgsl", _wgsl_block_types),
                                 ("msl", "metal", _msl_block_types), ("glsl450", "", None)):
        out = tmp_path / target
        assert main(["compile", str(tmp_path / "t.fx"), "--all", "-T", target, "-o", str(out),
                     "-q"]) == 0
        [prog] = json.loads((out / "manifest.json").read_text())["programs"]
        types = [m["type"] for m in prog["uniform_block"]["members"]]
        if read is None:
            glsl = types
            continue
        for stage in ("vert", "frag"):
            assert types == read((out / f"T.P.{stage}.{suffix}").read_text()), (target, stage)
        assert not set(types) & {"mat4", "vec3", "vec4", "float[4]", "mat4[2]"}, types
        if target == "wgsl":
            assert "array<vec4<f32>, 4>" in types and "array<f32, 4>" not in types, types
    assert "mat4" in glsl and "float[4]" in glsl


# Pixel shaders whose uniform block the code never reads (it holds only fxc_PixelAdjust,
# which the vertex stage reads): none, only a sampler; and a pass whose vertex stage does.
NO_UNIFORMS = "float4 PS() : COLOR { return 1; }\n"
ONLY_SAMPLER = "sampler2D S;\nfloat4 PS(float2 uv : TEXCOORD0) : COLOR { return tex2D(S, uv); }\n"
PS_ONLY = "technique T { pass P { PixelShader = compile ps_3_0 PS(); } }\n"
BOTH = ("float4 VS(float4 p : POSITION) : POSITION { return p; }\n"
        "technique T { pass P { VertexShader = compile vs_3_0 VS(); "
        "PixelShader = compile ps_3_0 PS(); } }\n")


def _binds_block(code: str, target: str) -> bool:
    if target == "wgsl":
        return re.search(r"var<uniform> \w+: \w+;", code) is not None
    return re.search(r"constant \w+& \w+ \[\[buffer\(0\)\]\]", code) is not None


def test_a_block_the_code_does_not_bind_compiles_and_the_manifest_says_so(tmp_path):
    """A pixel shader with no uniforms was E0705 ("this is an fxc bug") for msl: its block
    holds only fxc_PixelAdjust, which it never reads, so spirv-cross binds no buffer and
    the member types could not be read back. It compiles (one entry, --all) for wgsl and
    msl; the manifest's block lists only the stages whose code declares it (msl: the
    vertex function; naga keeps the unread block in the WGSL)."""
    needs.tools(*needs.TARGET_TOOLS["wgsl"], *needs.TARGET_TOOLS["msl"])
    for target, suffix in (("wgsl", "wgsl"), ("msl", "metal")):
        for i, (body, tech) in enumerate(((NO_UNIFORMS, PS_ONLY), (ONLY_SAMPLER, PS_ONLY),
                                          (NO_UNIFORMS, BOTH), (ONLY_SAMPLER, BOTH))):
            fx = tmp_path / f"e{i}.fx"
            fx.write_text(body + tech)
            for profile in ("ps_3_0", "ps_4_0"):
                one = tmp_path / f"{target}{i}{profile}.{suffix}"
                assert main(["/T", profile, "/E", "PS", "--lang", target, "-o", str(one),
                             str(fx)]) == 0, (target, i, profile)
                assert _binds_block(one.read_text(), target) is (target == "wgsl")
            out = tmp_path / f"{target}{i}"
            assert main(["compile", str(fx), "--all", "-T", target, "-o", str(out),
                         "-q"]) == 0, (target, i)
            [prog] = json.loads((out / "manifest.json").read_text())["programs"]
            binding = [s for s, f in (("vertex", "vert"), ("fragment", "frag"))
                       if (out / f"T.P.{f}.{suffix}").exists()
                       and _binds_block((out / f"T.P.{f}.{suffix}").read_text(), target)]
            block = prog["uniform_block"]
            assert (block["stages"] if block else []) == binding, (target, i, block)
            # (a pass with no vertex shader gets fxc's default one, which reads it too)
            assert binding == (["vertex"] if target == "msl" else ["vertex", "fragment"]), \
                (target, i)
