#include "render/color.h"

#include <gtest/gtest.h>

#include <cmath>

namespace floc {
namespace {

float distance(const std::array<float, 3>& a, const std::array<float, 3>& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

TEST(HeadingColor, DependsOnlyOnDirection) {
  const auto a = heading_color(1, 2, 0.5f);
  const auto b = heading_color(10, 20, 5);
  const auto c = heading_color(0.01f, 0.02f, 0.005f);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a[k], b[k], 1e-6f);
    EXPECT_NEAR(a[k], c[k], 1e-6f);
  }
}

TEST(HeadingColor, DifferentAzimuthsLookDifferent) {
  // Four horizontal headings a quarter turn apart must be told apart at a glance.
  const std::array<std::array<float, 3>, 4> c = {heading_color(1, 0, 0), heading_color(0, 1, 0),
                                                 heading_color(-1, 0, 0), heading_color(0, -1, 0)};
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) EXPECT_GT(distance(c[i], c[j]), 0.15f) << i << " vs " << j;
}

TEST(HeadingColor, UpIsLighterThanDownAndNeitherIsBlackOrWhite) {
  auto luminance = [](const std::array<float, 3>& c) {
    return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
  };
  const float up = luminance(heading_color(0, 0, 1));
  const float level = luminance(heading_color(1, 0, 0));
  const float down = luminance(heading_color(0, 0, -1));
  EXPECT_GT(up, level);
  EXPECT_GT(level, down);
  EXPECT_LT(up, 0.9f);
  EXPECT_GT(down, 0.05f);
}

TEST(HeadingColor, StaysInRangeAndVariesSmoothly) {
  // Walk a fine grid over the sphere: every colour is in [0, 1] and neighbouring directions
  // (one degree apart) have nearby colours, also across the poles and the azimuth seam.
  constexpr float kDeg = 3.14159265f / 180;
  for (int el = -90; el <= 90; el += 3) {
    for (int az = 0; az < 360; az += 3) {
      auto dir = [](float elevation, float azimuth) {
        return heading_color(std::cos(elevation) * std::cos(azimuth),
                             std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
      };
      const auto c = dir(static_cast<float>(el) * kDeg, static_cast<float>(az) * kDeg);
      for (float v : c) {
        EXPECT_GE(v, 0.0f);
        EXPECT_LE(v, 1.0f);
      }
      const auto n = dir(static_cast<float>(el) * kDeg, static_cast<float>(az + 1) * kDeg);
      const auto m = dir(static_cast<float>(el + 1) * kDeg, static_cast<float>(az) * kDeg);
      EXPECT_LT(distance(c, n), 0.02f) << el << " " << az;
      EXPECT_LT(distance(c, m), 0.02f) << el << " " << az;
    }
  }
}

TEST(HeadingColor, ZeroOrNonFiniteVelocityGivesNeutralGrey) {
  for (const auto& c :
       {heading_color(0, 0, 0), heading_color(NAN, 1, 0), heading_color(INFINITY, 0, 0)}) {
    for (float v : c) EXPECT_TRUE(std::isfinite(v));
    EXPECT_NEAR(c[0], c[1], 1e-3f);
    EXPECT_NEAR(c[1], c[2], 1e-3f);
    EXPECT_GT(c[0], 0.1f);
    EXPECT_LT(c[0], 0.9f);
  }
}

}  // namespace
}  // namespace floc
