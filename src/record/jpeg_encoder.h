#pragma once
// JPEG frames from RGBA pixels (libturbojpeg), for a live view: fast, 4:2:0, good enough to
// watch. libturbojpeg stays out of this header.

#include <cstdint>
#include <memory>
#include <string>

namespace floc {

/// Compresses RGBA frames to JPEG with one libturbojpeg compressor, kept for every frame and
/// freed with the encoder. Not thread-safe: one encoder per thread. Move-only.
class JpegEncoder {
 public:
  /// Quality the live view uses (1 .. 100).
  static constexpr int kDefaultQuality = 85;

  /// Starts the compressor; throws std::runtime_error "libturbojpeg cannot start" if it cannot.
  JpegEncoder();

  /// The JPEG bytes of a `width` x `height` frame of straight RGBA (rows top-down, width x 4
  /// bytes each; alpha is ignored): 4:2:0 chroma, the fast DCT. Throws std::invalid_argument
  /// for a null `rgba`, a size below 1x1 or a quality outside 1 .. 100, and std::runtime_error
  /// "jpeg: <libturbojpeg's reason>" if compressing fails.
  std::string encode(const std::uint8_t* rgba, int width, int height,
                     int quality = kDefaultQuality);

 private:
  struct Destroy {
    void operator()(void* handle) const noexcept;  // tjDestroy
  };
  std::unique_ptr<void, Destroy> handle_;  // tjhandle
};

}  // namespace floc
