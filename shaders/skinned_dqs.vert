#version 330 core
// Dual-quaternion skinning (Kavan et al. 2007), the maths of engine/animation/dqs.py:
// each vertex blends its joints' unit dual quaternions, each with the sign whose
// rotation agrees with the first influence's, normalises by the rotation part, and
// applies the rigid motion (after the linearly blended uniform scale of the joints).
// The palette is a 3 x J RGBA32F texture: row j = real (x, y, z, w), dual (x, y, z, w),
// (scale, 0, 0, 0). Built with EIGHT_INFLUENCES, 8 influences (locations 6, 7).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 3) in vec2 uv;
layout(location = 4) in uvec4 joints;
layout(location = 5) in vec4 weights;
#ifdef EIGHT_INFLUENCES
layout(location = 6) in uvec4 joints1;
layout(location = 7) in vec4 weights1;
#endif
uniform sampler2D u_palette;
uniform mat4 u_model;
uniform mat3 u_normal_matrix;
uniform mat4 u_view_proj;
out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;

vec4 b_real;
vec4 b_dual;
float b_scale;
vec4 pivot;

void add(uint j, float w) {
    int row = int(j);
    vec4 r = texelFetch(u_palette, ivec2(0, row), 0);
    float sw = dot(r, pivot) < 0.0 ? -w : w;
    b_real += sw * r;
    b_dual += sw * texelFetch(u_palette, ivec2(1, row), 0);
    b_scale += w * texelFetch(u_palette, ivec2(2, row), 0).x;
}

vec3 turn(vec4 q, vec3 v) {
    return v + 2.0 * cross(q.xyz, cross(q.xyz, v) + q.w * v);
}

void main() {
    pivot = texelFetch(u_palette, ivec2(0, int(joints.x)), 0);
    b_real = vec4(0.0);
    b_dual = vec4(0.0);
    b_scale = 0.0;
    add(joints.x, weights.x); add(joints.y, weights.y); add(joints.z, weights.z); add(joints.w, weights.w);
#ifdef EIGHT_INFLUENCES
    add(joints1.x, weights1.x); add(joints1.y, weights1.y); add(joints1.z, weights1.z); add(joints1.w, weights1.w);
#endif
#ifdef MORPH
    vec3 p = position + morph_delta(0), n = normal + morph_delta(1);
#else
    vec3 p = position, n = normal;
#endif
    float len = length(b_real);
    vec4 r = b_real / len;
    vec4 d = b_dual / len;
    vec3 t = 2.0 * (r.w * d.xyz - d.w * r.xyz + cross(r.xyz, d.xyz));
    vec4 world = u_model * vec4(turn(r, b_scale * p) + t, 1.0);
    v_world = world.xyz;
    v_normal = u_normal_matrix * turn(r, n);
    v_uv = uv;
    gl_Position = u_view_proj * world;
}
