#version 330 core
// Coloured lines and points (floor grid, debug drawing, bones).
layout(location = 0) in vec3 position;
layout(location = 2) in vec3 color;
uniform mat4 u_view_proj;
uniform float u_point_size;
out vec3 v_color;
out vec3 v_world;

void main() {
    v_color = color;
    v_world = position;
    gl_Position = u_view_proj * vec4(position, 1.0);
    gl_PointSize = u_point_size;
}
