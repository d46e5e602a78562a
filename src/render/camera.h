#pragma once
// The camera: view and projection matrices from CameraSettings (glm, no GL).

#include <vector>

#include <glm/glm.hpp>

#include "render/render_settings.h"

namespace floc {

/// View and projection of one frame, in world units (m). z is up; the camera looks at the
/// cube centre (L/2, L/2, L/2) from `distance * L` away.
struct Camera {
  glm::mat4 view{1.0f};        ///< world -> eye (right-handed, looking down -z)
  glm::mat4 projection{1.0f};  ///< eye -> clip (OpenGL conventions, y up)
  glm::vec3 eye{0.0f};         ///< eye position (m); for orthographic, a point on the axis
  glm::vec3 forward{0.0f};     ///< unit view direction
  bool orthographic = false;
  int width = 1, height = 1;  ///< the frame size the aspect ratio was taken from (pixels)

  /// Pixel position of world point `p` with the origin at the top-left of the frame, and
  /// the eye-space depth (distance in front of the eye, m) in z.
  glm::vec3 to_pixels(const glm::vec3& p) const;
  /// Pixels per metre at world point `p` (for sizes given in metres, e.g. heads).
  float pixels_per_metre(const glm::vec3& p) const;
};

/// Where the camera is at one time: CameraSettings with its keys resolved.
struct CameraPose {
  double azimuth = 35, elevation = 25, distance = 2.9, fov = 35;  ///< as CameraSettings
  double ortho = 0;        ///< 0 perspective .. 1 orthographic (a dolly zoom between)
  glm::dvec3 target{0.0};  ///< the point looked at (m)
};

/// The pose at `movie_time` (s of movie) and `sim_time` (s simulated; the keys' clock picks
/// one): each value from the keys that give it, by monotone cubic interpolation (C1, exact at
/// the keys, never beyond the keys' values; zero slope at the first and last key, so it
/// eases in and out), the azimuth the shorter way round from key to key; values no key gives
/// from `settings`; the orbit added to the azimuth.
CameraPose camera_pose(const CameraSettings& settings, double box, double movie_time,
                       double sim_time);

/// One value through keys (t_k, v_k), t strictly increasing: monotone cubic Hermite
/// (Fritsch-Butland slopes), flat ends. `v` for t before the first key or after the last.
double interpolate_keys(const std::vector<double>& t, const std::vector<double>& v, double at);

/// Builds the camera of a frame: `settings.azimuth + orbit_rate * movie_time` degrees about
/// z (0 looks along +y, positive turns counter-clockwise seen from above), `elevation`
/// degrees above the xy plane (90 looks straight down; the image's up is then the azimuth
/// direction), `distance` in units of `box` from the cube centre. Orthographic views show
/// the same extent at the cube centre as the perspective `fov` would.
/// `reach`: how far from the cube's centre anything is drawn, in units of `box` (the near and
/// far planes enclose it): the cube's half diagonal, or more with periodic images.
Camera make_camera(const CameraSettings& settings, double box, int width, int height,
                   double movie_time, double sim_time = 0, double reach = 0.9);
/// The camera of a resolved pose. An `ortho` between 0 and 1 moves the eye back and narrows
/// the field of view so that the target's plane keeps its size (a dolly zoom); from 0.98 on
/// it is orthographic.
Camera make_camera(const CameraPose& pose, double box, int width, int height, double reach = 0.9);

}  // namespace floc
