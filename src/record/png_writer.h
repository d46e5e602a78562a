#pragma once
// PNG frames: one RGBA image per file, encoded with zlib (every row with the "sub" filter),
// written atomically (to "<path>.part", then renamed) so that a crash or a full disk never leaves a
// truncated file that looks complete; or the same bytes in memory (floc serve's snapshots).

#include <cstdint>
#include <string>

namespace floc {

/// Writes `rgba` (height x width x 4 bytes, tightly packed rows) as an 8-bit RGBA PNG at
/// `path`. `flip_rows`: the input rows are bottom-up (as glReadPixels returns them) and are
/// written top-down. Writes "<path>.part" and renames it to `path`; on failure removes the
/// .part file and throws std::runtime_error naming the path and the OS reason.
void write_png(const std::string& path, int width, int height, const std::uint8_t* rgba,
               bool flip_rows);

/// The bytes write_png would write for the same arguments, in memory (no file at all).
/// Throws std::runtime_error "png in memory: ..." for a bad size or a null `rgba`.
std::string encode_png(int width, int height, const std::uint8_t* rgba, bool flip_rows);

/// zlib level of every later write_png, 0 (stored, fastest, largest) .. 9 (smallest,
/// slowest); 1 unless set. Process-wide: set it before any thread writes PNGs.
void set_png_compression_level(int level);

/// File name of frame `index` in a PNG sequence: png_frame_name(123) == "frame_000123.png".
std::string png_frame_name(int index);

}  // namespace floc
