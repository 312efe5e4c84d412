#version 450
// A combined image sampler: valid Vulkan GLSL and SPIR-V, but naga's SPIR-V front end refuses it.
layout(location = 0) in vec2 v_TEXCOORD0;
layout(location = 0) out vec4 out_COLOR0;
layout(set = 0, binding = 1) uniform sampler2D DiffuseSampler;
void main() {
    out_COLOR0 = texture(DiffuseSampler, v_TEXCOORD0);
}
