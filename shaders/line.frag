#version 330 core
// Coverage of a square-capped line from the pixel's distance to its edges.

noperspective in vec2 v_pixel;
flat in vec3 v_extent;  // half width, length, coverage scale
flat in vec4 v_color;

out vec4 frag_color;

void main() {
  float across = v_extent.x + 0.5 - abs(v_pixel.x);
  float along = min(v_pixel.y, v_extent.y - v_pixel.y) + v_extent.x + 0.5;
  float coverage = clamp(across, 0.0, 1.0) * clamp(along, 0.0, 1.0) * v_extent.z;
  if (coverage <= 0.0) discard;
  frag_color = vec4(v_color.rgb, v_color.a * coverage);
}
