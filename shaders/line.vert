#version 330 core
// Thin anti-aliased lines (cube edges, floor grid) as screen-space quads: core profile has
// no wide or smooth lines, so each line is one instance expanded here from its end points.

layout(location = 0) in vec3 a_start;  // per instance: end points (m)
layout(location = 1) in vec3 a_end;
layout(location = 2) in vec4 a_color;   // straight RGBA, linear
layout(location = 3) in float a_width;  // pixels

uniform mat4 u_view_projection;
uniform vec2 u_viewport;  // pixels

noperspective out vec2 v_pixel;  // (across, along) the line, pixels from its start
flat out vec3 v_extent;          // half width, length, coverage scale
flat out vec4 v_color;          // sRGB-encoded

void main() {
  vec4 p = u_view_projection * vec4(a_start, 1.0);
  vec4 q = u_view_projection * vec4(a_end, 1.0);
  // Clip at the near plane (z = -w) before dividing, so a line passing beside the eye
  // does not flip through infinity.
  float dp = p.z + p.w, dq = q.z + q.w;
  if (dp < 0.0 && dq < 0.0) {
    gl_Position = vec4(0.0, 0.0, 2.0, 1.0);  // wholly behind: outside the clip volume
    return;
  }
  if (dp < 0.0) p = mix(p, q, dp / (dp - dq));
  if (dq < 0.0) q = mix(q, p, dq / (dq - dp));

  vec2 sp = p.xy / p.w * 0.5 * u_viewport;
  vec2 sq = q.xy / q.w * 0.5 * u_viewport;
  vec2 d = sq - sp;
  float len = length(d);
  vec2 dir = len > 1e-4 ? d / len : vec2(1.0, 0.0);
  vec2 normal = vec2(-dir.y, dir.x);

  // Lines thinner than a pixel are drawn one pixel wide and proportionally fainter,
  // which reads as thinner without breaking into dots.
  float width = max(a_width, 1.0);
  float half_width = 0.5 * width;
  // Coverage (line.frag) falls to zero half a pixel outside the edge: no pixel centre
  // farther out can be lit, so that is all the margin the quad needs.
  float reach = half_width + 0.5;

  int corner = gl_VertexID;  // triangle strip: 0 (start, -), 1 (start, +), 2 (end, -), 3 (end, +)
  bool at_end = corner >= 2;
  float side = (corner & 1) == 1 ? 1.0 : -1.0;
  vec4 clip = at_end ? q : p;
  vec2 screen = (at_end ? sq : sp) + normal * side * reach + dir * (at_end ? reach : -reach);
  gl_Position = vec4(screen / (0.5 * u_viewport) * clip.w, clip.z, clip.w);

  v_pixel = vec2(side * reach, at_end ? len + reach : -reach);
  v_extent = vec3(half_width, len, min(a_width, 1.0));
  v_color = vec4(to_srgb(a_color.rgb), a_color.a);
}
