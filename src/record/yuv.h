#pragma once
// RGBA -> Y'CbCr 4:2:0 (BT.709, limited range), the conversion every movie frame goes through.

#include <cstddef>
#include <cstdint>

namespace floc {

/// One 4:2:0 picture: a full-size luma plane and two half-size chroma planes (rounded up for
/// odd sizes), each with its own row stride in bytes.
struct Yuv420Planes {
  std::uint8_t* y = nullptr;
  std::uint8_t* u = nullptr;  ///< Cb
  std::uint8_t* v = nullptr;  ///< Cr
  std::ptrdiff_t y_stride = 0, u_stride = 0, v_stride = 0;
};

/// Converts `width` x `height` pixels of RGBA (R first in memory; alpha ignored; rows
/// `stride` bytes apart, negative for bottom-up rows starting at `rgba`) into `out`.
/// The RGB values are taken as already gamma-encoded (sRGB framebuffer values), so this is
/// the BT.709 matrix alone: Y' = 16 + 219 (0.2126 R' + 0.7152 G' + 0.0722 B') and
/// Cb, Cr = 128 + 224 (B' - Y') / 1.8556, 128 + 224 (R' - Y') / 1.5748 with R', G', B' in
/// [0, 1]; chroma is that of the mean colour of each 2x2 block (edge pixels repeated for odd
/// sizes). Fixed-point with 16 fractional bits, rounded to nearest: within 1 of the exact
/// values. Single-threaded; about 1 ms for a 1080p frame on one core here.
void rgba_to_yuv420(const std::uint8_t* rgba, std::ptrdiff_t stride, int width, int height,
                    const Yuv420Planes& out);

}  // namespace floc
