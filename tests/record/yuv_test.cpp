#include "record/yuv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace floc {
namespace {

// The exact BT.709 limited-range conversion in double precision (the definition in yuv.h).
struct Exact {
  double y, cb, cr;
};
Exact exact(double r, double g, double b) {
  r /= 255, g /= 255, b /= 255;
  const double y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  return {16 + 219 * y, 128 + 224 * (b - y) / 1.8556, 128 + 224 * (r - y) / 1.5748};
}

struct Picture {
  int width, height;
  std::vector<std::uint8_t> y, u, v;
  Picture(int w, int h)
      : width(w),
        height(h),
        y(static_cast<std::size_t>(w * h)),
        u(static_cast<std::size_t>(((w + 1) / 2) * ((h + 1) / 2))),
        v(u.size()) {}
  Yuv420Planes planes() {
    return {y.data(), u.data(), v.data(), width, (width + 1) / 2, (width + 1) / 2};
  }
};

std::vector<std::uint8_t> random_rgba(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w * h * 4));
  for (auto& c : rgba) c = static_cast<std::uint8_t>(byte(rng));
  return rgba;
}

// Checks every sample of `pic` against the exact conversion of `rgba` (top-down rows).
void expect_within_one(const std::vector<std::uint8_t>& rgba, const Picture& pic) {
  const int w = pic.width, h = pic.height, cw = (w + 1) / 2;
  auto px = [&](int x, int y, int c) {
    x = std::min(x, w - 1), y = std::min(y, h - 1);
    return static_cast<double>(rgba[static_cast<std::size_t>((y * w + x) * 4 + c)]);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Exact e = exact(px(x, y, 0), px(x, y, 1), px(x, y, 2));
      ASSERT_LE(std::abs(pic.y[static_cast<std::size_t>(y * w + x)] - e.y), 1.0) << x << "," << y;
    }
  for (int y = 0; y < (h + 1) / 2; ++y)
    for (int x = 0; x < cw; ++x) {
      double r = 0, g = 0, b = 0;
      for (int k = 0; k < 4; ++k) {
        r += px(2 * x + (k & 1), 2 * y + k / 2, 0) / 4;
        g += px(2 * x + (k & 1), 2 * y + k / 2, 1) / 4;
        b += px(2 * x + (k & 1), 2 * y + k / 2, 2) / 4;
      }
      const Exact e = exact(r, g, b);
      const auto i = static_cast<std::size_t>(y * cw + x);
      ASSERT_LE(std::abs(pic.u[i] - e.cb), 1.0) << x << "," << y;
      ASSERT_LE(std::abs(pic.v[i] - e.cr), 1.0) << x << "," << y;
    }
}

TEST(Yuv420, KnownColours) {
  // White, black, red, green, blue: the standard's limited-range code values.
  const std::uint8_t colours[5][3] = {
      {255, 255, 255}, {0, 0, 0}, {255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
  const int expected[5][3] = {
      {235, 128, 128}, {16, 128, 128}, {63, 102, 240}, {173, 42, 26}, {32, 240, 118}};
  for (int c = 0; c < 5; ++c) {
    std::vector<std::uint8_t> rgba;
    for (int k = 0; k < 4; ++k)
      rgba.insert(rgba.end(), {colours[c][0], colours[c][1], colours[c][2], 255});
    Picture pic(2, 2);
    rgba_to_yuv420(rgba.data(), 8, 2, 2, pic.planes());
    EXPECT_EQ(pic.y[0], expected[c][0]) << "colour " << c;
    EXPECT_EQ(pic.y[3], expected[c][0]) << "colour " << c;
    EXPECT_EQ(pic.u[0], expected[c][1]) << "colour " << c;
    EXPECT_EQ(pic.v[0], expected[c][2]) << "colour " << c;
  }
}

TEST(Yuv420, RandomPixelsWithinOneOfExact) {
  const std::vector<std::uint8_t> rgba = random_rgba(64, 36, 1);
  Picture pic(64, 36);
  rgba_to_yuv420(rgba.data(), 64 * 4, 64, 36, pic.planes());
  expect_within_one(rgba, pic);
}

TEST(Yuv420, OddSizesRepeatTheEdge) {
  for (auto [w, h] : {std::pair{5, 3}, std::pair{1, 1}, std::pair{7, 2}, std::pair{2, 7}}) {
    const std::vector<std::uint8_t> rgba = random_rgba(w, h, static_cast<unsigned>(w * 10 + h));
    Picture pic(w, h);
    rgba_to_yuv420(rgba.data(), w * 4, w, h, pic.planes());
    expect_within_one(rgba, pic);
  }
}

TEST(Yuv420, NegativeStrideReadsBottomUpRows) {
  const int w = 16, h = 6;
  const std::vector<std::uint8_t> rgba = random_rgba(w, h, 7);
  std::vector<std::uint8_t> flipped(rgba.size());
  for (int y = 0; y < h; ++y)
    std::copy_n(rgba.begin() + y * w * 4, w * 4, flipped.begin() + (h - 1 - y) * w * 4);
  Picture a(w, h), b(w, h);
  rgba_to_yuv420(rgba.data(), w * 4, w, h, a.planes());
  rgba_to_yuv420(flipped.data() + (h - 1) * w * 4, -w * 4, w, h, b.planes());
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.u, b.u);
  EXPECT_EQ(a.v, b.v);
}

TEST(Yuv420, AlphaIsIgnoredAndStridePaddingUnread) {
  const int w = 4, h = 2, stride = w * 4 + 12;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(stride * h), 0xAB);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &rgba[static_cast<std::size_t>(y * stride + x * 4)];
      p[0] = 10, p[1] = 200, p[2] = 30, p[3] = static_cast<std::uint8_t>(x * 60);
    }
  Picture pic(w, h);
  rgba_to_yuv420(rgba.data(), stride, w, h, pic.planes());
  const Exact e = exact(10, 200, 30);
  for (auto y : pic.y) EXPECT_LE(std::abs(y - e.y), 1.0);
  for (auto u : pic.u) EXPECT_LE(std::abs(u - e.cb), 1.0);
  for (auto v : pic.v) EXPECT_LE(std::abs(v - e.cr), 1.0);
}

}  // namespace
}  // namespace floc
