#version 330 core
// Ray-traced sphere (or, compiled with HEAD_DISC, a flat disc) on an impostor quad (or, with
// HEAD_POINT, a point sprite of the same square), with a soft anti-aliased outline. Heads are
// drawn far to near without a depth buffer (renderer.cpp), so no depth is written.

#ifdef HEAD_POINT
flat in float v_half;
#else
in vec3 v_eye;
#endif
flat in vec3 v_centre;
flat in vec3 v_color;
flat in float v_radius;
flat in float v_pixels_per_metre;  // at the centre's depth

uniform int u_orthographic;  // 1: rays parallel to -z

out vec4 frag_color;

const vec3 kLight = vec3(-0.45, 0.6, 0.66);  // from the upper left, towards the viewer

void main() {
#ifdef HEAD_POINT
  // The quad's eye-space point: gl_PointCoord runs left to right and top to bottom of the
  // window, and the renderer flips y, so both follow eye x and y.
  vec3 v_eye = v_centre + vec3((2.0 * gl_PointCoord - 1.0) * v_half, 0.0);
#endif
  vec3 origin = u_orthographic == 1 ? vec3(v_eye.xy, 0.0) : vec3(0.0);
  vec3 ray = u_orthographic == 1 ? vec3(0.0, 0.0, -1.0) : normalize(v_eye);
  vec3 to_centre = v_centre - origin;
  float along = dot(to_centre, ray);
  // Distance of the ray from the centre, in pixels where it passes.
  float miss = length(to_centre - along * ray);
  float coverage = clamp((v_radius - miss) * v_pixels_per_metre + 0.5, 0.0, 1.0);
  if (coverage <= 0.0) discard;

#ifdef HEAD_DISC
  // A flat token with a lighter rim, so touching discs stay apart.
  float rim = smoothstep(0.62, 0.78, miss / v_radius);
  vec3 color = mix(v_color, min(v_color * 1.35 + 0.08, vec3(1.0)), rim);
#else
  float chord = sqrt(max(v_radius * v_radius - miss * miss, 0.0));
  vec3 hit = origin + (along - chord) * ray;
  vec3 normal = (hit - v_centre) / v_radius;
  vec3 light = normalize(kLight);
  vec3 view = -ray;
  float diffuse = max(dot(normal, light), 0.0);
  // Highlight exponent 32 by squaring: pow() costs two transcendentals per pixel.
  float s = max(dot(reflect(-light, normal), view), 0.0);
  s *= s;
  s *= s;
  s *= s;
  s *= s;
  s *= s;
  float edge = 1.0 - max(dot(normal, view), 0.0);
  float rim = edge * edge * edge;
  vec3 color = v_color * (0.32 + 0.78 * diffuse + 0.35 * rim) + vec3(0.35 * s);
#endif
  frag_color = vec4(to_srgb_fast(color), coverage);
}
