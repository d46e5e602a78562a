#version 330 core
// Vertex colour with alpha scaled by the font atlas coverage (solid fills sample a white texel).

in vec2 v_uv;
in vec4 v_color;

uniform sampler2D u_atlas;  // GL_R8 coverage

out vec4 frag_color;

void main() {
#ifdef OVERLAY_SOLID
  float coverage = 1.0;  // solid fills: the atlas's white texel
#else
  float coverage = texture(u_atlas, v_uv).r;
#endif
  frag_color = vec4(v_color.rgb, v_color.a * coverage);
}
