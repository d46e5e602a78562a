// Tests src/record/jpeg_encoder.cpp by decoding what it wrote with libturbojpeg: size,
// subsampling, colours, the bytes of the live view's settings, and the argument errors.

#include "record/jpeg_encoder.h"

#include <gtest/gtest.h>

#include <turbojpeg.h>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace floc {
namespace {

using Rgb = std::array<int, 3>;

constexpr Rgb kLeft{220, 40, 40};
constexpr Rgb kRight{30, 60, 200};
// Per channel, in the middle of a flat area at quality 85 (seen: <= 3).
constexpr int kColourTolerance = 8;

// RGBA image (height x width x 4): `left` on the left half, `right` on the other.
std::vector<std::uint8_t> two_colour_image(int width, int height, const Rgb& left,
                                           const Rgb& right) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const Rgb& c = x < width / 2 ? left : right;
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(c[k]);
      p[3] = 255;
    }
  }
  return rgba;
}

// A busy image (every pixel its own colour), where quality shows in the size.
std::vector<std::uint8_t> busy_image(int width, int height) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    rgba[i] = static_cast<std::uint8_t>((i * 7919 + (i / 4) * (i / 4) * 31) % 251);
  }
  return rgba;
}

// What libturbojpeg reads back from a JPEG.
struct Decoded {
  int width = 0, height = 0, subsampling = -1;
  std::vector<std::uint8_t> rgba;

  Rgb pixel(int x, int y) const {
    const std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
    return {p[0], p[1], p[2]};
  }
};

Decoded decode(const std::string& jpeg) {
  tjhandle handle = tjInitDecompress();
  if (handle == nullptr) throw std::runtime_error("tjInitDecompress failed");
  struct Destroy {
    tjhandle h;
    ~Destroy() { tjDestroy(h); }
  } destroy{handle};
  const auto* bytes = reinterpret_cast<const unsigned char*>(jpeg.data());
  const auto size = static_cast<unsigned long>(jpeg.size());
  Decoded d;
  int colorspace = 0;
  if (tjDecompressHeader3(handle, bytes, size, &d.width, &d.height, &d.subsampling, &colorspace) !=
      0) {
    throw std::runtime_error(std::string("tjDecompressHeader3: ") + tjGetErrorStr2(handle));
  }
  d.rgba.resize(static_cast<std::size_t>(d.width) * d.height * 4);
  if (tjDecompress2(handle, bytes, size, d.rgba.data(), d.width, d.width * 4, d.height, TJPF_RGBA,
                    0) != 0) {
    throw std::runtime_error(std::string("tjDecompress2: ") + tjGetErrorStr2(handle));
  }
  return d;
}

void expect_colour_near(const Rgb& got, const Rgb& expected, const char* where) {
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(got[k], expected[k], kColourTolerance)
        << where << ", channel " << k << ": got " << got[0] << " " << got[1] << " " << got[2];
  }
}

TEST(JpegEncoder, DecodesToTheFrameSizeAndColours) {
  JpegEncoder encoder;
  const int width = 64, height = 48;
  const std::string jpeg =
      encoder.encode(two_colour_image(width, height, kLeft, kRight).data(), width, height);
  ASSERT_GE(jpeg.size(), 4u);
  EXPECT_EQ(static_cast<unsigned char>(jpeg[0]), 0xFF);  // start of image
  EXPECT_EQ(static_cast<unsigned char>(jpeg[1]), 0xD8);
  const Decoded d = decode(jpeg);
  EXPECT_EQ(d.width, width);
  EXPECT_EQ(d.height, height);
  EXPECT_EQ(d.subsampling, TJSAMP_420);
  expect_colour_near(d.pixel(width / 4, height / 2), kLeft, "left half");
  expect_colour_near(d.pixel(3 * width / 4, height / 2), kRight, "right half");
}

TEST(JpegEncoder, OddSizesAndManyFramesFromOneEncoder) {
  JpegEncoder encoder;
  for (const auto& [width, height] : {std::pair{33, 17}, std::pair{1, 1}, std::pair{160, 90}}) {
    const std::string jpeg =
        encoder.encode(two_colour_image(width, height, kLeft, kLeft).data(), width, height);
    const Decoded d = decode(jpeg);
    EXPECT_EQ(d.width, width);
    EXPECT_EQ(d.height, height);
    expect_colour_near(d.pixel(width / 2, height / 2), kLeft, "middle");
  }
}

TEST(JpegEncoder, GivesTheBytesOfTheLiveViewsSettings) {
  // 4:2:0, quality 85, the fast DCT: the same bytes as libturbojpeg called with them directly.
  const int width = 48, height = 32;
  const std::vector<std::uint8_t> rgba = busy_image(width, height);
  tjhandle handle = tjInitCompress();
  ASSERT_NE(handle, nullptr);
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  ASSERT_EQ(tjCompress2(handle, rgba.data(), width, width * 4, height, TJPF_RGBA, &buffer, &size,
                        TJSAMP_420, 85, TJFLAG_FASTDCT),
            0);
  const std::string direct(reinterpret_cast<const char*>(buffer), size);
  tjFree(buffer);
  tjDestroy(handle);

  JpegEncoder encoder;
  EXPECT_EQ(JpegEncoder::kDefaultQuality, 85);
  EXPECT_TRUE(encoder.encode(rgba.data(), width, height) == direct);
  EXPECT_TRUE(encoder.encode(rgba.data(), width, height, 85) == direct);
}

TEST(JpegEncoder, QualityChangesTheSize) {
  JpegEncoder encoder;
  const int width = 96, height = 64;
  const std::vector<std::uint8_t> rgba = busy_image(width, height);
  const std::size_t low = encoder.encode(rgba.data(), width, height, 20).size();
  const std::size_t high = encoder.encode(rgba.data(), width, height, 95).size();
  EXPECT_LT(low, high);
}

TEST(JpegEncoder, MovedEncoderStillEncodes) {
  JpegEncoder first;
  JpegEncoder second(std::move(first));
  const std::vector<std::uint8_t> rgba = two_colour_image(16, 16, kRight, kRight);
  EXPECT_EQ(decode(second.encode(rgba.data(), 16, 16)).width, 16);
}

TEST(JpegEncoder, RejectsBadArgumentsSayingWhatWasGot) {
  JpegEncoder encoder;
  const std::vector<std::uint8_t> rgba = two_colour_image(8, 8, kLeft, kRight);
  auto message = [&](const std::uint8_t* pixels, int width, int height, int quality) {
    try {
      encoder.encode(pixels, width, height, quality);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no std::invalid_argument");
  };
  EXPECT_EQ(message(nullptr, 8, 8, 85), "jpeg: no pixel data (null pointer)");
  EXPECT_EQ(message(rgba.data(), 0, 8, 85), "jpeg: bad frame size: got 0x8, expected at least 1x1");
  EXPECT_EQ(message(rgba.data(), 8, 8, 0), "jpeg: bad quality: got 0, expected 1 .. 100");
  EXPECT_EQ(message(rgba.data(), 8, 8, 101), "jpeg: bad quality: got 101, expected 1 .. 100");
  // And it still works afterwards.
  EXPECT_EQ(decode(encoder.encode(rgba.data(), 8, 8)).height, 8);
}

}  // namespace
}  // namespace floc
