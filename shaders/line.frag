#version 330 core
// Lines fade out with distance from the camera target, so the grid ends softly.
in vec3 v_color;
in vec3 v_world;
uniform vec3 u_fade_center;
uniform float u_fade_radius;  // 0: no fade
uniform float u_alpha;
out vec4 frag_color;

void main() {
    float a = u_alpha;
    if (u_fade_radius > 0.0) {
        float d = length(v_world.xz - u_fade_center.xz) / u_fade_radius;
        a *= clamp(1.5 - d * 1.5, 0.0, 1.0);
    }
    frag_color = vec4(v_color, a);
}
