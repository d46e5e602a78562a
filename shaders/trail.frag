#version 330 core
// Anti-aliased trail: coverage from the distance to the centre line.

noperspective in float v_across;
noperspective in float v_half;
noperspective in float v_alpha;
flat in vec3 v_color;

out vec4 frag_color;

void main() {
  float coverage = clamp(v_half + 0.5 - abs(v_across), 0.0, 1.0);
  float alpha = v_alpha * coverage;
  if (alpha <= 0.0) discard;
  frag_color = vec4(v_color, alpha);
}
