#pragma once
// Comparing images for snapshot tests: PNG files read back as RGBA, compared per channel,
// and a diff image that shows where they differ.

#include <array>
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
  double mean = 0;     ///< mean of the channel differences
  double rms = 0;      ///< root mean square of the channel differences
  long differing = 0;  ///< pixels with any channel different
  long pixels = 0;
  /// Channels (4 per pixel) by their difference: `channels[d]` differ by exactly d.
  std::array<long, 256> channels{};

  /// Channels that differ by more than `threshold`.
  long channels_above(int threshold) const;
};

/// Compares `expected` and `actual`; throws ImageError if their sizes differ.
ImageDifference compare_images(const Image& expected, const Image& actual);

/// The largest differences two images may show and still count as the same (each limit is
/// inclusive). The defaults allow anything: set the limits a check uses.
struct ImageTolerance {
  int max = 255;      ///< largest difference of one channel
  double mean = 255;  ///< mean of the channel differences
  double rms = 255;   ///< root mean square of the channel differences
};

/// True if `difference` is within every limit of `tolerance`.
bool within_tolerance(const ImageDifference& difference, const ImageTolerance& tolerance);

/// The differences drawn over a dimmed grey copy of `expected`: differing pixels in red,
/// brighter the larger the difference (every difference of 1 or more is visible).
Image difference_image(const Image& expected, const Image& actual);

}  // namespace floc
