#version 330 core
// GPU skinning as in the seed: each vertex blends 4 bone matrices of the palette
// (M = joint world * inverse bind), weights summing to 1, unused influences weigh 0;
// built with EIGHT_INFLUENCES, 8 (a second set of joints and weights at locations 6, 7).
// The palette lives in a 4 x J RGBA32F texture (row j = bone j's column-major mat4), so
// its size is not bound by the uniform limits (256 bones and far more). Built with MORPH,
// morph targets are added to the bind pose first (shaders/morph.glsl).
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

mat4 bone(uint j) {
    int row = int(j);
    return mat4(texelFetch(u_palette, ivec2(0, row), 0), texelFetch(u_palette, ivec2(1, row), 0),
                texelFetch(u_palette, ivec2(2, row), 0), texelFetch(u_palette, ivec2(3, row), 0));
}

void main() {
    mat4 skin = weights.x * bone(joints.x) + weights.y * bone(joints.y)
              + weights.z * bone(joints.z) + weights.w * bone(joints.w);
#ifdef EIGHT_INFLUENCES
    skin += weights1.x * bone(joints1.x) + weights1.y * bone(joints1.y)
          + weights1.z * bone(joints1.z) + weights1.w * bone(joints1.w);
#endif
#ifdef MORPH
    vec3 p = position + morph_delta(0), n = normal + morph_delta(1);
#else
    vec3 p = position, n = normal;
#endif
    vec4 world = u_model * (skin * vec4(p, 1.0));
    v_world = world.xyz;
    v_normal = u_normal_matrix * mat3(skin) * n;
    v_uv = uv;
    gl_Position = u_view_proj * world;
}
