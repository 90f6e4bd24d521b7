#version 330 core
// Hemisphere ambient + one directional key light + a soft specular, in linear light.
// Gamma 2 (square in, square root out) keeps it cheap on software rasterisers.
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
#ifdef INSTANCED
in vec3 v_tint;             // per instance (shaders/skinned_instanced.vert)
#endif
uniform vec4 u_color;
uniform sampler2D u_texture;
uniform float u_use_texture;  // 1: multiply the colour by the base-colour texture
uniform vec3 u_eye;
uniform vec3 u_light_dir;   // towards the light, unit length
uniform float u_highlight;  // 0 normal, 1 picked / highlighted
uniform float u_shadow;     // 1: a flat planar shadow of alpha u_color.a
out vec4 frag_color;

void main() {
    if (u_shadow > 0.5) { frag_color = vec4(0.0, 0.0, 0.0, u_color.a); return; }
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;
    vec3 v = normalize(u_eye - v_world);
    vec3 albedo = u_color.rgb;
    if (u_use_texture > 0.5) albedo *= texture(u_texture, v_uv).rgb;
#ifdef INSTANCED
    albedo *= v_tint;
#endif
    vec3 base = albedo * albedo;
    float hemi = 0.5 + 0.5 * n.y;
    vec3 ambient = mix(vec3(0.20, 0.18, 0.16), vec3(0.42, 0.46, 0.52), hemi);
    float diff = max(dot(n, u_light_dir), 0.0);
    vec3 h = normalize(u_light_dir + v);
    float s = max(dot(n, h), 0.0);
    float s2 = s * s; float s4 = s2 * s2; float s8 = s4 * s4; float s16 = s8 * s8;
    float spec = s16 * s16 * s16 * 0.25;   // s^48
    float r = 1.0 - max(dot(n, v), 0.0);
    float rim = r * r * r * 0.15;
    vec3 c = base * (ambient + 0.95 * diff * vec3(1.0, 0.97, 0.92)) + vec3(spec + rim);
    c = mix(c, vec3(1.0, 0.85, 0.2), 0.35 * u_highlight);
    frag_color = vec4(sqrt(c), u_color.a);
}
