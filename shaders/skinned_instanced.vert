#version 330 core
// Instanced GPU skinning: one draw call draws every visible member of a pool. Row i of
// u_palette is instance i: texels 3j, 3j+1, 3j+2 hold the top three rows of joint j's
// world-space skin matrix (model * joint world * inverse bind), texel 3J the tint.
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 3) in vec2 uv;
layout(location = 4) in uvec4 joints;
layout(location = 5) in vec4 weights;
uniform sampler2D u_palette;
uniform int u_joints;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec3 v_tint;

mat4 bone(uint j) {
    int x = 3 * int(j);
    vec4 r0 = texelFetch(u_palette, ivec2(x, gl_InstanceID), 0);
    vec4 r1 = texelFetch(u_palette, ivec2(x + 1, gl_InstanceID), 0);
    vec4 r2 = texelFetch(u_palette, ivec2(x + 2, gl_InstanceID), 0);
    return transpose(mat4(r0, r1, r2, vec4(0.0, 0.0, 0.0, 1.0)));
}

void main() {
    mat4 skin = weights.x * bone(joints.x) + weights.y * bone(joints.y)
              + weights.z * bone(joints.z) + weights.w * bone(joints.w);
    vec4 world = skin * vec4(position, 1.0);
    v_world = world.xyz;
    v_normal = mat3(skin) * normal;
    v_uv = uv;
    v_tint = texelFetch(u_palette, ivec2(3 * u_joints, gl_InstanceID), 0).rgb;
    gl_Position = u_view_proj * world;
}
