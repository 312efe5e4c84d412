"""The runtime's own copy draws: a texture drawn over the bound viewport, colour
(``Runtime.blit``: ScriptExternal's copy of ``input=``, the top-down copies of bottom-up host
textures, the row flips of ``scene=``) or depth (the row flip of a depth buffer after
``scene=``).

Input:  the runtime (its context, ``GLState``, sampler cache, counters), a source texture's GL
        name, a framebuffer and viewport bound by the caller.
Output: one draw of a full-viewport quad and the GL state it needs, set through ``GLState``.

Invariants:
- One ``CopyDraw`` per (kind, flip): its program, vertex array and sampler object are made at
  its first draw, and the state it draws with is compiled once (``GLState.compile``) and
  replayed from then on, set only where it differs.
- Whether rows are reversed is part of the program (``#define FLIP``), not a uniform, and the
  sampler uniform is GL's initial 0 (unit 0): no copy writes a uniform, frame after frame,
  whatever the sizes and flips a frame mixes.
- ``fetch`` and ``depth``: texel for texel at the viewport's pixel (the destination has the
  source's size; exact), rows mirrored by the source's size. ``stretch``: bilinear at the
  quad's interpolated coordinate (not at ``gl_FragCoord.xy / size``, which llvmpipe samples
  much more slowly: 2-3 ms a frame of bloom's 1920x1080 input copy, benches/README.md,
  2026-12-17).
"""
from __future__ import annotations

from typing import TYPE_CHECKING, Any

import moderngl

from fxc.runtime import gl
from fxc.runtime.glstate import Request

if TYPE_CHECKING:
    from fxc.runtime.render import Runtime

_VS = """
const vec2 P[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));
out vec2 uv;
void main() {
    vec2 p = P[gl_VertexID];
    uv = p * 0.5 + 0.5;
#if FLIP
    uv.y = 1.0 - uv.y;
#endif
    gl_Position = vec4(p, 0.0, 1.0);
}
"""
_STRETCH_FS = """
uniform sampler2D src;
in vec2 uv;
layout(location = 0) out vec4 o;
void main() { o = texture(src, uv); }
"""
_FETCH = """
uniform sampler2D src;
ivec2 texel() {
    ivec2 p = ivec2(gl_FragCoord.xy);
#if FLIP
    p.y = textureSize(src, 0).y - 1 - p.y;
#endif
    return p;
}
"""
_FETCH_FS = _FETCH + """
layout(location = 0) out vec4 o;
void main() { o = texelFetch(src, texel(), 0); }
"""
_DEPTH_FS = _FETCH + """
void main() { gl_FragDepth = texelFetch(src, texel(), 0).r; }
"""
_FRAGMENT = {"fetch": _FETCH_FS, "stretch": _STRETCH_FS, "depth": _DEPTH_FS}

_OFF = tuple((("cap", c), False) for c in (gl.BLEND, gl.STENCIL_TEST, gl.CULL_FACE))
# The state each kind draws with: a colour copy writes colour only; a depth copy writes every
# fragment's depth (the test passes always) and no colour (its framebuffer has none).
_STATE: dict[str, tuple[tuple[Any, Any], ...]] = {
    "fetch": (*_OFF, (("cap", gl.DEPTH_TEST), False), ("polygon_mode", gl.FILL),
              (("mask", 0), (1, 1, 1, 1)), ("depth_mask", 0)),
    "depth": ((("cap", gl.DEPTH_TEST), True), ("depth_func", 0x0207),     # GL_ALWAYS
              ("depth_mask", 1), *_OFF, ("polygon_mode", gl.FILL)),
}
_STATE["stretch"] = _STATE["fetch"]
_SAMPLER = {"fetch": "LINEAR", "stretch": "LINEAR", "depth": "POINT"}


class CopyDraw:
    """One copy program of the runtime's (module docstring)."""
    __slots__ = ("kind", "flip", "prog", "vao", "sampler", "state")

    def __init__(self, kind: str, flip: bool) -> None:
        self.kind = kind
        self.flip = flip
        self.prog: moderngl.Program | None = None
        self.vao: moderngl.VertexArray | None = None
        self.sampler = 0
        self.state: tuple[Request, ...] = ()

    def draw(self, rt: "Runtime", src_glo: int) -> None:
        """Draw texture ``src_glo`` over the bound viewport (unit 0)."""
        st = rt.state
        if self.vao is None:
            st.note("vao")          # moderngl binds what it makes
            st.note("program")
            head = f"#version 330 core\n#define FLIP {int(self.flip)}\n"
            self.prog = rt.ctx.program(vertex_shader=head + _VS,
                                       fragment_shader=head + _FRAGMENT[self.kind])
            self.vao = rt.ctx.vertex_array(self.prog, [])
            rt.counters.programs_linked += 1
            rt.counters.vertex_arrays_allocated += 1
            f = _SAMPLER[self.kind]
            smp = rt.samplers.get({"MinFilter": f, "MagFilter": f, "AddressU": "CLAMP",
                                   "AddressV": "CLAMP"}, False)
            self.sampler = smp._glo  # type: ignore[attr-defined]  # noqa: SLF001
            self.state = tuple(st.compile(k, v) for k, v in _STATE[self.kind])
        st.replay(self.state)
        st.bind_texture(0, gl.TEXTURE_2D, src_glo)
        st.bind_sampler(0, self.sampler)
        st.before_draw()        # the host's program and vertex array, read before ours bind
        self.vao.render(moderngl.TRIANGLE_STRIP, vertices=4)
        rt.counters.draws += 1
