// Shared by every floc shader: GlProgram inserts this after each stage's #version line
// (GLSL 3.30 has no #include).

// Colours arrive linear (heading_color(), RenderSettings, the overlay) and leave
// sRGB-encoded, so blending happens in display space as in most plotting tools: cheaper on
// a software rasteriser than sRGB framebuffers, and alpha fades look even to the eye.
vec3 to_srgb(vec3 linear) {
  vec3 c = clamp(linear, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
