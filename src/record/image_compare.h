#pragma once
// Comparing images for snapshot tests: PNG files read back as RGBA, compared per channel,
// and a diff image that shows where they differ.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace floc {

/// An image that cannot be compared (missing, unreadable, another size); what() names it.
class ImageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  ///< height x width x 4, rows top-down
};

/// Reads a PNG (any bit depth or colour type; converted to 8-bit RGBA). Throws ImageError.
Image read_png(const std::string& path);

/// How two images of the same size differ, over every channel (R, G, B, A) of every pixel.
struct ImageDifference {
  int max = 0;         ///< largest difference of one channel (0 .. 255)
  double rms = 0;      ///< root mean square of the channel differences
  long differing = 0;  ///< pixels with any channel different
  long pixels = 0;
};

/// Compares `expected` and `actual`; throws ImageError if their sizes differ.
ImageDifference compare_images(const Image& expected, const Image& actual);

/// The differences drawn over a dimmed grey copy of `expected`: differing pixels in red,
/// brighter the larger the difference (every difference of 1 or more is visible).
Image difference_image(const Image& expected, const Image& actual);

}  // namespace floc
