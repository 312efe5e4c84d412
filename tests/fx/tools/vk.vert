#version 450
// Hand-written Vulkan GLSL in the shape fxc's glsl450 target emits: explicit locations,
// uniforms in one std140 block, separate texture + sampler objects (naga takes no combined ones).
layout(location = 0) in vec4 in_POSITION0;
layout(location = 1) in vec2 in_TEXCOORD0;
layout(location = 0) out vec2 v_TEXCOORD0;
layout(std140, set = 0, binding = 0) uniform fxc_Globals {
    mat4 WorldViewProj;
    vec4 Tint;
};
void main() {
    v_TEXCOORD0 = in_TEXCOORD0;
    gl_Position = WorldViewProj * in_POSITION0;
}
