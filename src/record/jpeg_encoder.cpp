#include "record/jpeg_encoder.h"

#include <turbojpeg.h>

#include <memory>
#include <stdexcept>
#include <string>

namespace floc {
namespace {

/// Frees a buffer libturbojpeg allocated.
struct TjFree {
  void operator()(unsigned char* buffer) const noexcept { tjFree(buffer); }
};

}  // namespace

void JpegEncoder::Destroy::operator()(void* handle) const noexcept {
  tjDestroy(handle);
}

JpegEncoder::JpegEncoder() : handle_(tjInitCompress()) {
  if (!handle_) throw std::runtime_error("libturbojpeg cannot start");
}

std::string JpegEncoder::encode(const std::uint8_t* rgba, int width, int height, int quality) {
  if (rgba == nullptr) throw std::invalid_argument("jpeg: no pixel data (null pointer)");
  if (width < 1 || height < 1) {
    throw std::invalid_argument("jpeg: bad frame size: got " + std::to_string(width) + "x" +
                                std::to_string(height) + ", expected at least 1x1");
  }
  if (quality < 1 || quality > 100) {
    throw std::invalid_argument("jpeg: bad quality: got " + std::to_string(quality) +
                                ", expected 1 .. 100");
  }
  // libturbojpeg allocates the output (it may have done so even when it fails): owned here.
  unsigned char* buffer = nullptr;
  unsigned long size = 0;
  const int result = tjCompress2(handle_.get(), rgba, width, width * 4, height, TJPF_RGBA, &buffer,
                                 &size, TJSAMP_420, quality, TJFLAG_FASTDCT);
  const std::unique_ptr<unsigned char, TjFree> owned(buffer);
  if (result != 0) throw std::runtime_error(std::string("jpeg: ") + tjGetErrorStr2(handle_.get()));
  return std::string(reinterpret_cast<const char*>(owned.get()), size);
}

}  // namespace floc
