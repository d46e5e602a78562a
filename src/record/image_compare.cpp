#include "record/image_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

// stb_image is compiled here only, with internal linkage; its code does not meet floc's
// warning flags.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb_image.h>
#pragma GCC diagnostic pop

namespace floc {

Image read_png(const std::string& path) {
  int w = 0, h = 0, channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  if (!data) {
    FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw ImageError(path + ": no such image");
    std::fclose(f);
    throw ImageError(path + ": not a readable PNG (" + stbi_failure_reason() + ")");
  }
  Image img;
  img.width = w;
  img.height = h;
  img.rgba.assign(data, data + static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  stbi_image_free(data);
  return img;
}

ImageDifference compare_images(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height)
    throw ImageError("the images differ in size: expected " + std::to_string(a.width) + "x" +
                     std::to_string(a.height) + ", actual " + std::to_string(b.width) + "x" +
                     std::to_string(b.height));
  ImageDifference d;
  d.pixels = static_cast<long>(a.width) * a.height;
  // Integer sums are exact; their doubles are too up to 2^53, far beyond any frame.
  long long sum = 0, sum2 = 0;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int pixel_max = 0;
    for (std::size_t c = 0; c < 4; ++c) {
      const int diff = std::abs(int{a.rgba[p + c]} - int{b.rgba[p + c]});
      pixel_max = std::max(pixel_max, diff);
      sum += diff;
      sum2 += static_cast<long long>(diff) * diff;
      ++d.channels[static_cast<std::size_t>(diff)];
    }
    d.max = std::max(d.max, pixel_max);
    d.differing += pixel_max > 0;
  }
  const auto channels = static_cast<double>(a.rgba.size());
  d.mean = a.rgba.empty() ? 0 : static_cast<double>(sum) / channels;
  d.rms = a.rgba.empty() ? 0 : std::sqrt(static_cast<double>(sum2) / channels);
  return d;
}

long ImageDifference::channels_above(int threshold) const {
  long count = 0;
  for (int diff = std::max(threshold + 1, 0); diff < 256; ++diff) {
    count += channels[static_cast<std::size_t>(diff)];
  }
  return count;
}

bool within_tolerance(const ImageDifference& d, const ImageTolerance& t) {
  return d.max <= t.max && d.mean <= t.mean && d.rms <= t.rms;
}

Image difference_image(const Image& a, const Image& b) {
  compare_images(a, b);  // the sizes agree
  Image out = a;
  for (std::size_t p = 0; p < a.rgba.size(); p += 4) {
    int diff = 0;
    for (std::size_t c = 0; c < 3; ++c)
      diff = std::max(diff, std::abs(int{a.rgba[p + c]} - int{b.rgba[p + c]}));
    diff = std::max(diff, std::abs(int{a.rgba[p + 3]} - int{b.rgba[p + 3]}));
    const int grey = (a.rgba[p] + a.rgba[p + 1] + a.rgba[p + 2]) / 12;  // a quarter, dimmed
    if (diff == 0) {
      out.rgba[p] = out.rgba[p + 1] = out.rgba[p + 2] = static_cast<std::uint8_t>(grey);
    } else {
      out.rgba[p] = static_cast<std::uint8_t>(std::min(255, 128 + 16 * diff));
      out.rgba[p + 1] = out.rgba[p + 2] = static_cast<std::uint8_t>(std::min(255, 8 * diff) / 4);
    }
    out.rgba[p + 3] = 255;
  }
  return out;
}

}  // namespace floc
