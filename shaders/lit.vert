#version 330 core
// Lit, unskinned geometry: world-space position and normal for the fragment shader
// (built with MORPH: morph targets added first, shaders/morph.glsl).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 3) in vec2 uv;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;

void main() {
#ifdef MORPH
    vec3 p = position + morph_delta(0), n = normal + morph_delta(1);
#else
    vec3 p = position, n = normal;
#endif
    vec4 world = u_model * vec4(p, 1.0);
    v_world = world.xyz;
    v_normal = u_normal_matrix * n;
    v_uv = uv;
    gl_Position = u_view_proj * world;
}
