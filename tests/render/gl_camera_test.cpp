// Tests src/render/camera.cpp: where the camera sits, which way it looks, and that
// to_pixels() agrees with the conventions the renderer draws with. No GL context needed.

#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

namespace floc {
namespace {

constexpr float kTolerance = 1e-3f;

TEST(CameraTest, AzimuthZeroLooksAlongPlusYWithZUp) {
  CameraSettings settings;
  settings.azimuth = 0;
  settings.elevation = 0;
  settings.distance = 2;
  const Camera camera = make_camera(settings, 50, 400, 300, 0);
  EXPECT_NEAR(camera.forward.x, 0, kTolerance);
  EXPECT_NEAR(camera.forward.y, 1, kTolerance);
  EXPECT_NEAR(camera.forward.z, 0, kTolerance);
  EXPECT_NEAR(camera.eye.x, 25, kTolerance);
  EXPECT_NEAR(camera.eye.y, 25 - 100, kTolerance);
  EXPECT_NEAR(camera.eye.z, 25, kTolerance);
  // The centre lands in the middle of the frame; +x to the right, +z up (pixel y down).
  const glm::vec3 centre = camera.to_pixels({25, 25, 25});
  EXPECT_NEAR(centre.x, 200, kTolerance);
  EXPECT_NEAR(centre.y, 150, kTolerance);
  EXPECT_NEAR(centre.z, 100, kTolerance);
  EXPECT_GT(camera.to_pixels({30, 25, 25}).x, 200);
  EXPECT_LT(camera.to_pixels({25, 25, 30}).y, 150);
}

TEST(CameraTest, ElevationLooksDownAndOrbitTurnsCounterClockwise) {
  CameraSettings settings;
  settings.azimuth = 0;
  settings.elevation = 30;
  settings.orbit_rate = 90;                                        // degrees per second
  const Camera camera = make_camera(settings, 10, 100, 100, 1.0);  // azimuth 90
  EXPECT_NEAR(camera.forward.x, -std::cos(glm::radians(30.0f)), kTolerance);
  EXPECT_NEAR(camera.forward.y, 0, kTolerance);
  EXPECT_NEAR(camera.forward.z, -0.5f, kTolerance);
  EXPECT_GT(camera.eye.z, 5);
}

TEST(CameraTest, StraightDownIsWellDefined) {
  CameraSettings settings;
  settings.elevation = 90;
  settings.azimuth = 0;
  settings.projection = Projection::kOrthographic;
  const Camera camera = make_camera(settings, 50, 200, 200, 0);
  const glm::vec3 a = camera.to_pixels({0, 0, 0});
  const glm::vec3 b = camera.to_pixels({50, 50, 0});
  EXPECT_TRUE(std::isfinite(a.x) && std::isfinite(a.y));
  EXPECT_LT(a.x, b.x);  // x to the right
  EXPECT_GT(a.y, b.y);  // y up the image (azimuth 0 looks along +y)
  // Orthographic: the same size at any depth.
  EXPECT_NEAR(camera.pixels_per_metre({0, 0, 0}), camera.pixels_per_metre({0, 0, 50}), kTolerance);
}

TEST(CameraTest, OrthographicMatchesPerspectiveAtTheCentre) {
  CameraSettings settings;
  const Camera perspective = make_camera(settings, 50, 640, 480, 0);
  settings.projection = Projection::kOrthographic;
  const Camera orthographic = make_camera(settings, 50, 640, 480, 0);
  EXPECT_NEAR(perspective.pixels_per_metre({25, 25, 25}),
              orthographic.pixels_per_metre({25, 25, 25}), 1e-3f);
}

TEST(CameraTest, TheWholeCubeIsBetweenNearAndFar) {
  CameraSettings settings;
  settings.distance = 1.5;
  const Camera camera = make_camera(settings, 50, 320, 240, 0);
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec4 clip =
        camera.projection * camera.view *
        glm::vec4((corner & 1) ? 50 : 0, (corner & 2) ? 50 : 0, (corner & 4) ? 50 : 0, 1);
    EXPECT_GT(clip.z, -clip.w) << corner;
    EXPECT_LT(clip.z, clip.w) << corner;
  }
}

// Keyframes: exact at the keys, continuous in value and slope everywhere (flat at the ends,
// where the value holds), never beyond the two keys around (no overshoot).
TEST(CameraKeys, InterpolationIsSmoothExactAndDoesNotOvershoot) {
  const std::vector<double> t{0, 1, 1.5, 4, 6}, v{3, 1.2, 1.0, 8, 8};
  for (std::size_t k = 0; k < t.size(); ++k) EXPECT_EQ(interpolate_keys(t, v, t[k]), v[k]);
  EXPECT_EQ(interpolate_keys(t, v, -1), 3);
  EXPECT_EQ(interpolate_keys(t, v, 9), 8);
  auto f = [&](double x) { return interpolate_keys(t, v, x); };
  const double h = 1e-6;
  for (double x : {0.0, 1.0, 1.5, 4.0, 6.0, 0.3, 2.7}) {
    EXPECT_NEAR(f(x - h), f(x + h), 1e-5) << x;  // value
    const double left = (f(x) - f(x - h)) / h, right = (f(x + h) - f(x)) / h;
    EXPECT_NEAR(left, right, 1e-3 * std::max(1.0, std::abs(left))) << x;  // slope
  }
  EXPECT_NEAR((f(h) - f(0)) / h, 0, 1e-4);  // eases out of the first key
  for (std::size_t k = 0; k + 1 < t.size(); ++k)
    for (int i = 0; i <= 100; ++i) {
      const double x = t[k] + (t[k + 1] - t[k]) * i / 100.0;
      EXPECT_GE(f(x), std::min(v[k], v[k + 1]) - 1e-12) << x;
      EXPECT_LE(f(x), std::max(v[k], v[k + 1]) + 1e-12) << x;
    }
}

TEST(CameraKeys, APoseTakesEachValueFromTheKeysThatGiveIt) {
  CameraSettings s;
  s.keys = {
      {0, 350.0, std::nullopt, 3.0, std::nullopt, std::nullopt, std::nullopt},
      {2, 20.0, 10.0, std::nullopt, std::nullopt, std::nullopt, std::array<double, 3>{10, 10, 10}}};
  // Azimuth 350 -> 20 goes the short way, through 360 (not back through 180).
  const CameraPose mid = camera_pose(s, 50, 1, 0);
  EXPECT_NEAR(std::remainder(mid.azimuth, 360.0), 5, 1e-9);
  EXPECT_EQ(mid.elevation, 10);  // one key gives it: held
  EXPECT_EQ(mid.distance, 3);    // likewise
  EXPECT_EQ(mid.fov, s.fov);     // none: the camera's own
  EXPECT_EQ(mid.target.x, 10);   // one key: held from the start
  EXPECT_EQ(camera_pose(s, 50, 5, 0).azimuth, 380);
  // The orbit adds; simulated-time keys follow the frame's time, not the movie's.
  s.orbit_rate = 10;
  EXPECT_EQ(camera_pose(s, 50, 5, 0).azimuth, 380 + 50);
  s.orbit_rate = 0;
  s.key_clock = KeyClock::kSimulated;
  EXPECT_EQ(camera_pose(s, 50, 5, 0).azimuth, 350);
  EXPECT_EQ(camera_pose(s, 50, 0, 5).azimuth, 380);
}

TEST(CameraKeys, WithoutKeysTheCameraIsAsBeforeAndOrthoIsADollyZoom) {
  CameraSettings s;
  s.azimuth = 20;
  s.elevation = 30;
  const Camera plain = make_camera(s, 50, 320, 240, 0);
  CameraSettings keyed = s;
  keyed.keys = {{0, std::nullopt, std::nullopt, std::nullopt, std::nullopt, 0.0, std::nullopt}};
  const Camera same = make_camera(keyed, 50, 320, 240, 0);
  EXPECT_EQ(same.view, plain.view);
  EXPECT_EQ(same.projection, plain.projection);
  // Half way to orthographic: the eye twice as far, the target's plane the same size.
  keyed.keys[0].ortho = 0.5;
  const Camera half = make_camera(keyed, 50, 320, 240, 0);
  EXPECT_NEAR(glm::length(half.eye - glm::vec3(25)), 2 * glm::length(plain.eye - glm::vec3(25)),
              1e-3);
  EXPECT_NEAR(half.pixels_per_metre(glm::vec3(25)), plain.pixels_per_metre(glm::vec3(25)), 1e-3);
  keyed.keys[0].ortho = 1.0;
  const Camera ortho = make_camera(keyed, 50, 320, 240, 0);
  EXPECT_TRUE(ortho.orthographic);
  EXPECT_NEAR(ortho.pixels_per_metre(glm::vec3(25)), plain.pixels_per_metre(glm::vec3(25)), 1e-3);
}

}  // namespace
}  // namespace floc
