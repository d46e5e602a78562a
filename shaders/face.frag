#version 330 core

uniform vec4 u_color;  // straight RGBA, sRGB-encoded (constant: encoded once on the CPU)

out vec4 frag_color;

void main() { frag_color = u_color; }
