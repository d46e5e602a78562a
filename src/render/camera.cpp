#include "render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace floc {

Camera make_camera(const CameraSettings& settings, double box, int width, int height,
                   double movie_time) {
  const double azimuth = glm::radians(settings.azimuth + settings.orbit_rate * movie_time);
  const double elevation = glm::radians(std::clamp(settings.elevation, -90.0, 90.0));
  const double distance = std::max(settings.distance, 1e-3) * box;

  // Computed in double: at large movie times the azimuth grows without bound.
  const glm::dvec3 forward(-std::sin(azimuth) * std::cos(elevation),
                           std::cos(azimuth) * std::cos(elevation), -std::sin(elevation));
  // The right vector stays horizontal and is defined even when looking straight down,
  // where lookAt's usual up = z would be parallel to the view direction.
  const glm::dvec3 right(std::cos(azimuth), std::sin(azimuth), 0.0);
  const glm::dvec3 up = glm::cross(right, forward);
  const glm::dvec3 centre(0.5 * box);
  const glm::dvec3 eye = centre - distance * forward;

  Camera camera;
  camera.width = std::max(width, 1);
  camera.height = std::max(height, 1);
  camera.eye = glm::vec3(eye);
  camera.forward = glm::vec3(forward);
  camera.orthographic = settings.projection == Projection::kOrthographic;
  camera.view = glm::mat4(glm::lookAt(eye, centre, up));

  const double aspect = static_cast<double>(camera.width) / camera.height;
  const double half_fov = glm::radians(std::clamp(settings.fov, 1.0, 170.0)) / 2;
  // The cube's half diagonal is sqrt(3)/2 L < 0.9 L: near and far enclose it with room.
  const double reach = 0.9 * box;
  if (camera.orthographic) {
    const double half_height = distance * std::tan(half_fov);
    const double half_width = half_height * aspect;
    camera.projection = glm::mat4(glm::ortho(-half_width, half_width, -half_height, half_height,
                                             distance - reach, distance + reach));
  } else {
    const double near = std::max(distance - reach, 0.01 * box);
    camera.projection = glm::mat4(glm::perspective(2 * half_fov, aspect, near, distance + reach));
  }
  return camera;
}

glm::vec3 Camera::to_pixels(const glm::vec3& p) const {
  const glm::vec4 eye_space = view * glm::vec4(p, 1.0f);
  const glm::vec4 clip = projection * eye_space;
  const glm::vec2 ndc = glm::vec2(clip) / clip.w;
  return {(ndc.x * 0.5f + 0.5f) * static_cast<float>(width),
          (0.5f - ndc.y * 0.5f) * static_cast<float>(height), -eye_space.z};
}

float Camera::pixels_per_metre(const glm::vec3& p) const {
  // Vertical extent of the view volume at p's depth, in metres: projection[1][1] is
  // 1/tan(fov/2) for perspective and 1/half_height for orthographic.
  const float depth = orthographic ? 1.0f : std::max(-(view * glm::vec4(p, 1.0f)).z, 1e-6f);
  return 0.5f * static_cast<float>(height) * projection[1][1] / depth;
}

}  // namespace floc
