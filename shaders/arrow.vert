#version 330 core
// Agent heads as small cones pointing along the velocity: one shared cone mesh, instanced.

layout(location = 0) in vec3 a_position;  // cone mesh, unit radius, axis +z
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_centre;    // per instance (m)
layout(location = 3) in vec3 a_direction; // velocity (any length)
layout(location = 4) in vec3 a_color;     // linear RGB
layout(location = 5) in float a_radius;   // m

uniform mat4 u_view;
uniform mat4 u_projection;

out vec3 v_normal;  // eye space
out vec3 v_eye;
flat out vec3 v_color;

void main() {
  vec3 w = dot(a_direction, a_direction) > 0.0 ? normalize(a_direction) : vec3(1.0, 0.0, 0.0);
  vec3 helper = abs(w.z) < 0.9 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
  vec3 u = normalize(cross(helper, w));
  vec3 v = cross(w, u);
  mat3 frame = mat3(u, v, w);
  vec3 world = a_centre + a_radius * (frame * a_position);
  vec4 eye = u_view * vec4(world, 1.0);
  gl_Position = u_projection * eye;
  v_eye = eye.xyz;
  v_normal = mat3(u_view) * (frame * a_normal);
  v_color = a_color;
}
