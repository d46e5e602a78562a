// Tests src/record/png_writer.cpp: pixels survive a write/read round trip (both row
// orders), the write is atomic (no .part left) and failures name the path.

#include "record/png_writer.h"

#include <gtest/gtest.h>

#include "test_scratch.h"

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "stb_image_include.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

fs::path scratch_dir() {
  return test::scratch_dir("record");
}

// A 3x2 image whose every byte differs, so any swapped row, column or channel shows.
constexpr int kWidth = 3, kHeight = 2;
std::vector<std::uint8_t> test_image() {
  std::vector<std::uint8_t> rgba(kWidth * kHeight * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = static_cast<std::uint8_t>(10 * i + 5);
  return rgba;
}

std::vector<std::uint8_t> read_png(const fs::path& path, int& width, int& height) {
  int channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &width, &height, &channels, 4);
  if (data == nullptr) throw std::runtime_error("stbi_load failed: " + path.string());
  std::vector<std::uint8_t> pixels(data, data + static_cast<std::size_t>(width) * height * 4);
  stbi_image_free(data);
  return pixels;
}

TEST(PngWriter, RoundTripKeepsEveryPixel) {
  const fs::path path = scratch_dir() / "top_down.png";
  const auto rgba = test_image();
  write_png(path.string(), kWidth, kHeight, rgba.data(), /*flip_rows=*/false);

  int width = 0, height = 0;
  EXPECT_EQ(read_png(path, width, height), rgba);
  EXPECT_EQ(width, kWidth);
  EXPECT_EQ(height, kHeight);
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST(PngWriter, FlipRowsWritesBottomUpInputTopDown) {
  const fs::path path = scratch_dir() / "bottom_up.png";
  const auto rgba = test_image();
  write_png(path.string(), kWidth, kHeight, rgba.data(), /*flip_rows=*/true);

  int width = 0, height = 0;
  const auto pixels = read_png(path, width, height);
  ASSERT_EQ(pixels.size(), rgba.size());
  const std::size_t row_bytes = kWidth * 4;
  for (std::size_t y = 0; y < kHeight; ++y) {
    for (std::size_t x = 0; x < row_bytes; ++x) {
      EXPECT_EQ(pixels[y * row_bytes + x], rgba[(kHeight - 1 - y) * row_bytes + x])
          << "row " << y << " byte " << x;
    }
  }
}

TEST(PngWriter, ReplacesAnExistingFile) {
  const fs::path path = scratch_dir() / "again.png";
  auto rgba = test_image();
  write_png(path.string(), kWidth, kHeight, rgba.data(), false);
  rgba[0] = 255;
  write_png(path.string(), kWidth, kHeight, rgba.data(), false);
  int width = 0, height = 0;
  EXPECT_EQ(read_png(path, width, height)[0], 255);
}

TEST(PngWriter, UnwritablePathThrowsNamingIt) {
  const std::string path = (scratch_dir() / "no_such_dir" / "frame.png").string();
  const auto rgba = test_image();
  try {
    write_png(path, kWidth, kHeight, rgba.data(), false);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST(PngWriter, BadSizeThrows) {
  const std::string path = (scratch_dir() / "empty.png").string();
  const auto rgba = test_image();
  EXPECT_THROW(write_png(path, 0, kHeight, rgba.data(), false), std::runtime_error);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));
}

TEST(PngWriter, InMemoryBytesAreTheFilesBytes) {
  // Rows of a few hundred pixels, so that the deflated data spans more than one IDAT write.
  constexpr int kW = 400, kH = 300;
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(kW) * kH * 4);
  std::uint32_t x = 12345;  // noise deflates badly: several IDAT chunks
  for (auto& b : rgba) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  for (const bool flip : {false, true}) {
    const fs::path path = scratch_dir() / "file.png";
    write_png(path.string(), kW, kH, rgba.data(), flip);
    std::ifstream in(path, std::ios::binary);
    const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(encode_png(kW, kH, rgba.data(), flip), file) << "flip_rows " << flip;
  }
  EXPECT_THROW(encode_png(0, kH, rgba.data(), false), std::runtime_error);
  EXPECT_THROW(encode_png(kW, kH, nullptr, false), std::runtime_error);
}

TEST(PngWriter, FrameNamesHaveSixDigits) {
  EXPECT_EQ(png_frame_name(0), "frame_000000.png");
  EXPECT_EQ(png_frame_name(123), "frame_000123.png");
  EXPECT_EQ(png_frame_name(999999), "frame_999999.png");
}

}  // namespace
}  // namespace floc
