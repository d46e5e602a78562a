#version 330 core
// Agent heads as impostors: a camera-facing quad per agent, on which head.frag traces a
// sphere (or draws a flat disc). Far cheaper than a tessellated sphere, and exactly round.

layout(location = 0) in vec3 a_centre;  // per instance (m)
layout(location = 1) in vec3 a_color;   // linear RGB
layout(location = 2) in float a_radius; // m

uniform mat4 u_view;
uniform mat4 u_projection;
uniform int u_orthographic;
uniform float u_pixels_per_metre_at_unit_depth;  // perspective: at depth 1; orthographic: all

#ifdef HEAD_POINT
flat out float v_half;  // half the point's side (m)
#else
out vec3 v_eye;  // eye-space position on the quad
#endif
flat out vec3 v_centre;
flat out vec3 v_color;
flat out float v_radius;
flat out float v_pixels_per_metre;  // at the centre's depth

void main() {
  vec3 centre = (u_view * vec4(a_centre, 1.0)).xyz;
  // The quad through the centre, facing the eye, must hold every pixel whose ray passes the
  // centre closer than k, the radius and the anti-aliased rim's half pixel: where the cone
  // from the eye around the sphere of radius k meets the quad's plane. Off the view axis by an
  // angle a, with the cone's half angle b (sin b = k / |c|), that reaches from the centre
  // depth (tan(a + b) - tan a) outwards, farther than across or inwards; orthographic rays are
  // parallel, and it is k. A twentieth of a pixel more for rounding. Tight, because every
  // pixel of the quad is shaded.
  float depth = max(-centre.z, 1e-6);
  float pixel = u_orthographic == 1 ? 1.0 / u_pixels_per_metre_at_unit_depth
                                    : depth / u_pixels_per_metre_at_unit_depth;
  float k = a_radius + 0.5 * pixel;
  float half_size = k;
  if (u_orthographic != 1) {
    float dist = length(centre);
    float cos_a = depth / dist;
    float tan_a = sqrt(max(1.0 - cos_a * cos_a, 0.0)) / cos_a;
    float sin_b = min(k / dist, 0.999);
    float tan_b = sin_b / sqrt(1.0 - sin_b * sin_b);
    float turn = 1.0 - tan_a * tan_b;  // tan(a + b) = (tan a + tan b) / turn
    half_size = turn > 1e-4 ? depth * ((tan_a + tan_b) / turn - tan_a) : 1e4 * dist;
  }
  half_size += 0.05 * pixel;
#ifdef HEAD_POINT
  gl_Position = u_projection * vec4(centre, 1.0);
  gl_PointSize = 2.0 * half_size / pixel;
  v_half = half_size;
#else
  vec2 corner = vec2((gl_VertexID & 1) == 1 ? 1.0 : -1.0, gl_VertexID >= 2 ? 1.0 : -1.0);
  vec3 eye = centre + vec3(corner * half_size, 0.0);
  gl_Position = u_projection * vec4(eye, 1.0);
  v_eye = eye;
#endif
  v_centre = centre;
  v_color = a_color;
  v_radius = a_radius;
  v_pixels_per_metre = u_pixels_per_metre_at_unit_depth / (u_orthographic == 1 ? 1.0 : depth);
}
