#include "render/camera.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace floc {

double interpolate_keys(const std::vector<double>& t, const std::vector<double>& v, double at) {
  const std::size_t n = std::min(t.size(), v.size());
  if (n == 0) return 0;
  if (n == 1 || at <= t[0]) return v[0];
  if (at >= t[n - 1]) return v[n - 1];
  std::vector<double> h(n - 1), d(n - 1), m(n, 0.0);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    h[k] = t[k + 1] - t[k];
    d[k] = (v[k + 1] - v[k]) / h[k];
  }
  // Interior slopes: a weighted harmonic mean of the secants on both sides, zero where they
  // differ in sign (a local extremum stays at the key); this keeps each piece monotone.
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (d[k - 1] * d[k] > 0)
      m[k] =
          3 * (h[k - 1] + h[k]) / ((2 * h[k] + h[k - 1]) / d[k - 1] + (h[k] + 2 * h[k - 1]) / d[k]);
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.begin() + n, at) - t.begin()) - 1;
  const double s = (at - t[k]) / h[k], s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * v[k] + (s3 - 2 * s2 + s) * h[k] * m[k] +
         (-2 * s3 + 3 * s2) * v[k + 1] + (s3 - s2) * h[k] * m[k + 1];
}

CameraPose camera_pose(const CameraSettings& settings, double box, double movie_time,
                       double sim_time) {
  CameraPose pose;
  pose.azimuth = settings.azimuth;
  pose.elevation = settings.elevation;
  pose.distance = settings.distance;
  pose.fov = settings.fov;
  pose.ortho = settings.projection == Projection::kOrthographic ? 1.0 : 0.0;
  pose.target = glm::dvec3(0.5 * box);
  const double now = settings.key_clock == KeyClock::kSimulated ? sim_time : movie_time;
  // One channel: the keys that give it, interpolated.
  auto channel = [&](auto get, double& out, bool angle) {
    std::vector<double> t, v;
    for (const CameraKey& k : settings.keys)
      if (const std::optional<double> x = get(k)) {
        double value = *x;
        // The azimuth unwrapped: each key within half a turn of the one before.
        if (angle && !v.empty()) value = v.back() + std::remainder(value - v.back(), 360.0);
        t.push_back(k.time);
        v.push_back(value);
      }
    if (!t.empty()) out = interpolate_keys(t, v, now);
  };
  channel([](const CameraKey& k) { return k.azimuth; }, pose.azimuth, true);
  channel([](const CameraKey& k) { return k.elevation; }, pose.elevation, false);
  channel([](const CameraKey& k) { return k.distance; }, pose.distance, false);
  channel([](const CameraKey& k) { return k.fov; }, pose.fov, false);
  channel([](const CameraKey& k) { return k.ortho; }, pose.ortho, false);
  for (int c = 0; c < 3; ++c)
    channel(
        [c](const CameraKey& k) -> std::optional<double> {
          if (!k.target) return std::nullopt;
          return (*k.target)[static_cast<std::size_t>(c)];
        },
        pose.target[c], false);
  pose.azimuth += settings.orbit_rate * movie_time;
  return pose;
}

Camera make_camera(const CameraSettings& settings, double box, int width, int height,
                   double movie_time, double sim_time, double reach) {
  return make_camera(camera_pose(settings, box, movie_time, sim_time), box, width, height, reach);
}

Camera make_camera(const CameraPose& pose, double box, int width, int height, double reach_boxes) {
  const double azimuth = glm::radians(pose.azimuth);
  const double elevation = glm::radians(std::clamp(pose.elevation, -90.0, 90.0));
  const double ortho = std::clamp(pose.ortho, 0.0, 1.0);
  const bool orthographic = ortho >= 0.98;
  const double half_fov0 = glm::radians(std::clamp(pose.fov, 1.0, 170.0)) / 2;
  // The dolly zoom: the eye (1 - ortho) times as steep, the distance 1 / (1 - ortho) as far.
  const double keep = orthographic ? 1.0 : 1.0 - ortho;
  const double base_distance = std::max(pose.distance, 1e-3) * box;
  const double distance = base_distance / keep;
  const double half_fov = keep == 1.0 ? half_fov0 : std::atan(std::tan(half_fov0) * keep);

  // Computed in double: at large movie times the azimuth grows without bound.
  const glm::dvec3 forward(-std::sin(azimuth) * std::cos(elevation),
                           std::cos(azimuth) * std::cos(elevation), -std::sin(elevation));
  // The right vector stays horizontal and is defined even when looking straight down,
  // where lookAt's usual up = z would be parallel to the view direction.
  const glm::dvec3 right(std::cos(azimuth), std::sin(azimuth), 0.0);
  const glm::dvec3 up = glm::cross(right, forward);
  const glm::dvec3 centre = pose.target;
  const glm::dvec3 eye = centre - distance * forward;

  Camera camera;
  camera.width = std::max(width, 1);
  camera.height = std::max(height, 1);
  camera.eye = glm::vec3(eye);
  camera.forward = glm::vec3(forward);
  camera.orthographic = orthographic;
  camera.view = glm::mat4(glm::lookAt(eye, centre, up));

  const double aspect = static_cast<double>(camera.width) / camera.height;
  // Near and far enclose what is drawn wherever the target is: its farthest point is at most
  // the distance from the target to the cube's centre plus `reach_boxes` L (the cube's half
  // diagonal is < 0.9 L).
  const double reach = reach_boxes * box + glm::length(centre - glm::dvec3(0.5 * box));
  if (camera.orthographic) {
    const double half_height = base_distance * std::tan(half_fov0);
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
