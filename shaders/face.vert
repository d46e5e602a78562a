#version 330 core
// The cube's faces (unit cube mesh scaled to the box), for the faint translucent walls.

layout(location = 0) in vec3 a_position;  // [0, 1]^3

uniform mat4 u_view_projection;
uniform float u_box;  // m

void main() { gl_Position = u_view_projection * vec4(a_position * u_box, 1.0); }
