"""Hand-built Effects and Programs for testing the runtime without the compiler.

Input:  Python descriptions of parameters, textures, samplers, techniques and GLSL 330 stage
        code that follows program.py's conventions.
Output: an ``Effect`` whose ``_compile`` returns the given ``Program`` objects (or raises the
        FxcError a pass is marked to fail with).

Invariants:
- The GLSL helpers reproduce what the compiler emits at the end of every vertex stage
  (``fxc_d3d_position``: half-pixel offset, y flip, depth [0, w] -> [-w, w]).
- Every ``Program`` built here targets "glsl330"; its samplers take units 0, 1, ... and its
  attributes and outputs locations 0, 1, ... in the order given; ``half_pixel`` picks the
  SM3 profiles (vs_3_0/ps_3_0) and the SM4 ones otherwise.
- ``fake_effect``'s passes compile only to the programs given: a pass without one, or given a
  string, raises E0501 (with that string as the message); nothing runs the compiler.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fxc.runtime.errors import error
from fxc.effect.model import (Effect, Parameter, Pass, Sampler, ScriptCommand, State, Technique,
                              Texture)
from fxc.program import AttributeInfo, OutputInfo, Program, SamplerInfo, StageSource, UniformInfo

D3D_POSITION = """uniform vec2 fxc_PixelAdjust;
vec4 fxc_d3d_position(vec4 p) {
    p.xy += fxc_PixelAdjust * p.w;
    return vec4(p.x, -p.y, 2.0 * p.z - p.w, p.w);
}
"""


def program(tech: str, pass_name: str, vs: str, fs: str, *,
            uniforms: Sequence[tuple[str, str]] = (),
            samplers: Sequence[tuple[str, str, str | None]] = (),
            attributes: Sequence[tuple[str, str, str]] = (),
            outputs: Sequence[tuple[str, str]] = (("o_color", "COLOR0"),),
            half_pixel: bool = True) -> Program:
    return Program(
        tech, pass_name, "glsl330",
        vertex=StageSource("vertex", vs, "VS", "vs_3_0" if half_pixel else "vs_4_0"),
        fragment=StageSource("fragment", fs, "PS", "ps_3_0" if half_pixel else "ps_4_0"),
        uniforms=[UniformInfo(n, n, t) for n, t in uniforms],
        samplers=[SamplerInfo(n, s, t, unit=i) for i, (n, s, t) in enumerate(samplers)],
        attributes=[AttributeInfo(n, s, t, i) for i, (n, s, t) in enumerate(attributes)],
        outputs=[OutputInfo(n, s, "float4", i) for i, (n, s) in enumerate(outputs)],
        half_pixel=half_pixel)


def solid_program(tech: str, pass_name: str, color_param: str = "Color") -> Program:
    """Object pass: position by WorldViewProjection, colour from a float4 parameter."""
    vs = ("#version 330 core\n" + D3D_POSITION +
          "uniform mat4 WorldViewProjection;\nin vec4 a_pos;\n"
          "void main() { gl_Position = fxc_d3d_position(WorldViewProjection * a_pos); }\n")
    fs = (f"#version 330 core\nuniform vec4 {color_param};\n"
          "layout(location = 0) out vec4 o_color;\n"
          f"void main() {{ o_color = {color_param}; }}\n")
    return program(tech, pass_name, vs, fs,
                   uniforms=[("WorldViewProjection", "float4x4"), (color_param, "float4")],
                   attributes=[("a_pos", "POSITION0", "float4")])


def normal_program(tech: str, pass_name: str) -> Program:
    """Object pass writing the world normal as colour: n * 0.5 + 0.5, alpha 1."""
    vs = ("#version 330 core\n" + D3D_POSITION +
          "uniform mat4 WorldViewProjection;\nuniform mat4 World;\nin vec4 a_pos;\nin vec3 a_nrm;\n"
          "out vec3 v_nrm;\n"
          "void main() { v_nrm = (World * vec4(a_nrm, 0.0)).xyz;\n"
          "  gl_Position = fxc_d3d_position(WorldViewProjection * a_pos); }\n")
    fs = ("#version 330 core\nin vec3 v_nrm;\nlayout(location = 0) out vec4 o_color;\n"
          "void main() { o_color = vec4(normalize(v_nrm) * 0.5 + 0.5, 1.0); }\n")
    return program(tech, pass_name, vs, fs,
                   uniforms=[("WorldViewProjection", "float4x4"), ("World", "float4x4")],
                   attributes=[("a_pos", "POSITION0", "float4"), ("a_nrm", "NORMAL0", "float3")])


def quad_program(tech: str, pass_name: str, sampler: str = "Samp", texture: str | None = None,
                 scale_param: str | None = None, half_pixel: bool = False) -> Program:
    """Draw=Buffer pass: POSITION passed through, PS = tex2D(sampler, uv) (* scale)."""
    vs = ("#version 330 core\n" + D3D_POSITION +
          "in vec4 a_pos;\nin vec2 a_uv;\nout vec2 v_uv;\n"
          "void main() { v_uv = a_uv; gl_Position = fxc_d3d_position(a_pos); }\n")
    mul = f" * {scale_param}" if scale_param else ""
    fs = ("#version 330 core\nuniform sampler2D s_tex;\nin vec2 v_uv;\n"
          + (f"uniform vec4 {scale_param};\n" if scale_param else "")
          + "layout(location = 0) out vec4 o_color;\n"
          f"void main() {{ o_color = texture(s_tex, v_uv){mul}; }}\n")
    return program(tech, pass_name, vs, fs,
                   uniforms=[(scale_param, "float4")] if scale_param else [],
                   samplers=[("s_tex", sampler, texture)],
                   attributes=[("a_pos", "POSITION0", "float4"), ("a_uv", "TEXCOORD0", "float2")],
                   half_pixel=half_pixel)


def uv_probe_program(tech: str, pass_name: str, uv_param: str = "ProbeUV",
                     sampler: str = "Samp") -> Program:
    """Draw=Buffer pass that samples one uv (a float2 parameter) everywhere."""
    vs = ("#version 330 core\n" + D3D_POSITION +
          "in vec4 a_pos;\nvoid main() { gl_Position = fxc_d3d_position(a_pos); }\n")
    fs = (f"#version 330 core\nuniform sampler2D s_tex;\nuniform vec2 {uv_param};\n"
          "layout(location = 0) out vec4 o_color;\n"
          f"void main() {{ o_color = textureLod(s_tex, {uv_param}, 0.0); }}\n")
    return program(tech, pass_name, vs, fs, uniforms=[(uv_param, "float2")],
                   samplers=[("s_tex", sampler, None)],
                   attributes=[("a_pos", "POSITION0", "float4")], half_pixel=False)


def cmds(script: str) -> list[ScriptCommand]:
    """Parse ``"Cmd=Value;..."`` the way the effect model does (tests only)."""
    out = []
    for i, part in enumerate(x.strip() for x in script.split(";")):
        if not part:
            continue
        cmd, _, value = part.partition("=")
        cmd, value = cmd.strip(), value.strip()
        index = 0
        for base in ("RenderColorTarget",):
            if cmd.startswith(base) and cmd[len(base):].isdigit():
                index, cmd = int(cmd[len(base):]), base
        from fxc.effect.model import Location
        out.append(ScriptCommand(cmd, value, index, Location("test.fx", 1, 1 + i)))
    return out


def states(**kw: Any) -> list[State]:
    return [State(k, v) for k, v in kw.items()]


def fake_effect(path: str = "test.fx", *, parameters: list[Parameter] = (),  # type: ignore[assignment]
                textures: list[Texture] = (), samplers: list[Sampler] = (),  # type: ignore[assignment]
                techniques: list[Technique] = (),  # type: ignore[assignment]
                programs: dict[tuple[str, str], Program | str] | None = None,
                standards_global: Any = None) -> Effect:
    eff = Effect(path, list(parameters), list(textures), list(samplers), list(techniques),
                 standards_global)
    progs = programs or {}

    def compile_(tech: str, pass_name: str, target: str = "glsl330") -> Program:
        p = progs.get((tech, pass_name))
        if p is None or isinstance(p, str):
            raise error("E0501", p or f"no program for {tech}/{pass_name}")
        return p
    eff._compile = compile_
    return eff


def technique(name: str, passes: list[Pass], script: str | None = None) -> Technique:
    return Technique(name, passes=passes, script=cmds(script) if script is not None else None)


def pass_(name: str, script: str | None = None, **state_kw: Any) -> Pass:
    return Pass(name, script=cmds(script) if script is not None else None, states=states(**state_kw))


def solid_quad_program(tech: str, pass_name: str, color_param: str = "Color",
                       depth_param: str | None = None) -> Program:
    """Draw=Buffer pass of one colour, at clip depth ``depth_param`` (D3D z in [0, 1])."""
    z = depth_param or "0.0"
    vs = ("#version 330 core\n" + D3D_POSITION + "in vec4 a_pos;\n"
          + (f"uniform float {depth_param};\n" if depth_param else "")
          + f"void main() {{ gl_Position = fxc_d3d_position(vec4(a_pos.xy, {z}, 1.0)); }}\n")
    fs = (f"#version 330 core\nuniform vec4 {color_param};\nlayout(location = 0) out vec4 o_color;\n"
          f"void main() {{ o_color = {color_param}; }}\n")
    uniforms = [(color_param, "float4")] + ([(depth_param, "float")] if depth_param else [])
    return program(tech, pass_name, vs, fs, uniforms=uniforms,
                   attributes=[("a_pos", "POSITION0", "float4")], half_pixel=False)
