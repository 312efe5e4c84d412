#version 300 es
precision highp float;
in vec2 v_TEXCOORD0;
out vec4 out_COLOR0;
uniform sampler2D DiffuseSampler;
uniform vec4 Tint;
void main() {
    out_COLOR0 = texture(DiffuseSampler, v_TEXCOORD0) * Tint;
}
