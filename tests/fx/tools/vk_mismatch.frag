#version 450
// Location 0 is a vec2 in vk.vert: the stages do not link (Vulkan matches by location).
layout(location = 0) in vec3 v_OTHER;
layout(location = 0) out vec4 out_COLOR0;
layout(std140, set = 0, binding = 0) uniform fxc_Globals {
    mat4 WorldViewProj;
    vec4 Tint;
};
layout(set = 0, binding = 1) uniform texture2D DiffuseTexture;
layout(set = 0, binding = 2) uniform sampler DiffuseSampler;
void main() {
    out_COLOR0 = texture(sampler2D(DiffuseTexture, DiffuseSampler), v_OTHER.xy) * Tint;
}
