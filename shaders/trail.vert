#version 330 core
// Agent trails: one instance per straight piece, expanded to a screen-space quad of the
// trail's width. Pieces of one polyline share their joints: each joint is computed from the
// same three points by whichever of the two pieces draws it, so both get bit-identical
// corner positions and the quads meet without gap or overlap (an overlap would show as a
// bright bead on a translucent trail).

layout(location = 0) in vec3 a_prev;   // the point before `a_start`, or a_start at a break
layout(location = 1) in vec3 a_start;
layout(location = 2) in vec3 a_end;
layout(location = 3) in vec3 a_next;   // the point after `a_end`, or a_end at a break
layout(location = 4) in vec3 a_color;  // linear RGB
layout(location = 5) in vec4 a_fade;   // alpha at start, alpha at end, width at start, at end (px)

uniform mat4 u_view_projection;
uniform vec2 u_viewport;  // pixels

noperspective out float v_across;  // signed distance from the centre line, pixels
noperspective out float v_half;    // half width here, pixels
noperspective out float v_alpha;
flat out vec3 v_color;  // sRGB-encoded

vec4 near_clipped(vec4 p, vec4 other) {
  float dp = p.z + p.w, dq = other.z + other.w;
  return dp < 0.0 ? mix(p, other, dp / (dp - dq)) : p;
}

void main() {
  int corner = gl_VertexID;  // triangle strip: 0 (start, -), 1 (start, +), 2 (end, -), 3 (end, +)
  bool at_end = corner >= 2;
  float side = (corner & 1) == 1 ? 1.0 : -1.0;

  // The joint's three points: (before, joint, after). Chosen first, then one code path,
  // so the two pieces meeting at a joint run identical arithmetic on identical inputs.
  vec3 p0 = at_end ? a_start : a_prev;
  vec3 p1 = at_end ? a_end : a_start;
  vec3 p2 = at_end ? a_next : a_end;
  vec4 c0 = u_view_projection * vec4(p0, 1.0);
  vec4 c1 = u_view_projection * vec4(p1, 1.0);
  vec4 c2 = u_view_projection * vec4(p2, 1.0);
  vec4 along_other = at_end ? c0 : c2;  // the piece's other end
  if (c1.z + c1.w < 0.0 && along_other.z + along_other.w < 0.0) {
    gl_Position = vec4(0.0, 0.0, 2.0, 1.0);
    return;
  }
  c1 = near_clipped(c1, along_other);

  vec2 s1 = c1.xy / c1.w * 0.5 * u_viewport;
  // Directions in; a neighbour behind the eye or on top of the joint gives none.
  vec2 d_in = vec2(0.0), d_out = vec2(0.0);
  if (c0.w > 1e-6) {
    vec2 d = s1 - c0.xy / c0.w * 0.5 * u_viewport;
    if (dot(d, d) > 1e-8) d_in = normalize(d);
  }
  if (c2.w > 1e-6) {
    vec2 d = c2.xy / c2.w * 0.5 * u_viewport - s1;
    if (dot(d, d) > 1e-8) d_out = normalize(d);
  }
  vec2 piece_dir = at_end ? d_in : d_out;
  if (dot(piece_dir, piece_dir) == 0.0) piece_dir = at_end ? d_out : d_in;
  if (dot(piece_dir, piece_dir) == 0.0) piece_dir = vec2(1.0, 0.0);
  if (dot(d_in, d_in) == 0.0) d_in = piece_dir;
  if (dot(d_out, d_out) == 0.0) d_out = piece_dir;

  // Miter: offset along the bisector of the two normals, lengthened so the edges stay
  // parallel to each piece; limited at sharp turns, where it would shoot off.
  vec2 tangent = d_in + d_out;
  tangent = dot(tangent, tangent) > 1e-8 ? normalize(tangent) : piece_dir;
  vec2 miter = vec2(-tangent.y, tangent.x);
  float miter_scale = 1.0 / max(dot(miter, vec2(-d_in.y, d_in.x)), 0.5);

  float width_px = at_end ? a_fade.w : a_fade.z;
  float alpha = at_end ? a_fade.y : a_fade.x;
  float half_width = 0.5 * max(width_px, 1.0);
  // Coverage falls to zero half a pixel outside the edge (trail.frag): the quad needs no
  // more margin, and on a software rasteriser every pixel of width costs.
  float reach = half_width + 0.5;
  vec2 screen = s1 + miter * (side * reach * miter_scale);
  gl_Position = vec4(screen / (0.5 * u_viewport) * c1.w, c1.z, c1.w);

  v_across = side * reach;
  v_half = half_width;
  // Thinner than a pixel: one pixel wide and proportionally fainter.
  v_alpha = alpha * min(width_px, 1.0);
  v_color = to_srgb(a_color);
}
