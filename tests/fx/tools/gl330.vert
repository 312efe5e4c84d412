#version 330 core
in vec4 in_POSITION0;
in vec2 in_TEXCOORD0;
out vec2 v_TEXCOORD0;
uniform mat4 WorldViewProj;
void main() {
    v_TEXCOORD0 = in_TEXCOORD0;
    gl_Position = WorldViewProj * in_POSITION0;
}
