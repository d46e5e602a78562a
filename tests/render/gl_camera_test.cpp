// Tests src/render/camera.cpp: where the camera sits, which way it looks, and that
// to_pixels() agrees with the conventions the renderer draws with. No GL context needed.

#include "render/camera.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace floc
