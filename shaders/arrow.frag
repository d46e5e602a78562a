#version 330 core
// Lambert plus a small highlight, matching the sphere heads' light.

in vec3 v_normal;
in vec3 v_eye;
flat in vec3 v_color;

uniform int u_orthographic;

out vec4 frag_color;

const vec3 kLight = vec3(-0.45, 0.6, 0.66);

void main() {
  vec3 normal = normalize(v_normal);
  vec3 view = u_orthographic == 1 ? vec3(0.0, 0.0, 1.0) : normalize(-v_eye);
  if (dot(normal, view) < 0.0) normal = -normal;  // the inside of the base, seen edge-on
  vec3 light = normalize(kLight);
  float diffuse = max(dot(normal, light), 0.0);
  float specular = pow(max(dot(reflect(-light, normal), view), 0.0), 28.0);
  frag_color = vec4(to_srgb_fast(v_color * (0.32 + 0.78 * diffuse) + vec3(0.3 * specular)), 1.0);
}
