#version 330 core
// Overlay triangles in pixel coordinates, origin at the top-left of the frame.

layout(location = 0) in vec2 a_pixel;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;  // straight RGBA, linear

uniform vec2 u_viewport;  // pixels
uniform float u_flip_y;   // -1: y down in pixels maps to y up in clip space; +1: rows flipped

out vec2 v_uv;
out vec4 v_color;  // sRGB-encoded

void main() {
  vec2 ndc = a_pixel / u_viewport * 2.0 - 1.0;
  gl_Position = vec4(ndc.x, u_flip_y * ndc.y, 0.0, 1.0);
  v_uv = a_uv;
  v_color = vec4(to_srgb(a_color.rgb), a_color.a);
}
