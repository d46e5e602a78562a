// Shared by every floc shader: GlProgram inserts this after each stage's #version line
// (GLSL 3.30 has no #include).

// Colours arrive linear (heading_color(), RenderSettings, the overlay) and leave
// sRGB-encoded, so blending happens in display space as in most plotting tools: cheaper on
// a software rasteriser than sRGB framebuffers, and alpha fades look even to the eye.
vec3 to_srgb(vec3 linear) {
  vec3 c = clamp(linear, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

// The same encoding for a fragment shader, without pow(): llvmpipe computes each pow() as a
// polynomial log2 and exp2, which made it a fifth of a dense frame. Above the linear segment
// a fit in s = c^(1/2) and t = c^(1/4), within 0.013/255 of the exact curve on [0, 1].
vec3 to_srgb_fast(vec3 linear) {
  vec3 c = clamp(linear, 0.0, 1.0);
  vec3 s = sqrt(c);
  vec3 t = sqrt(s);
  vec3 curve = 1.06942774 * s + 0.2100142 * t + 0.02630655 * c * t - 0.23974122 * s * t -
               0.06595987;
  return mix(c * 12.92, curve, step(vec3(0.0031308), c));
}
