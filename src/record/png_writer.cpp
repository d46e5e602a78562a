#include "record/png_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <zlib.h>

#include <vector>

namespace floc {
namespace {

std::runtime_error png_error(const std::string& path, const std::string& what, int errnum) {
  std::string message = "png " + path + ": " + what;
  if (errnum != 0) message += ": " + std::string(std::strerror(errnum));
  return std::runtime_error(message);
}

int g_compression_level = 1;

void put32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}

// Writes one PNG chunk (length, type, data, CRC); false on a write error.
bool write_chunk(std::FILE* f, const char* type, const std::uint8_t* data, std::size_t size) {
  std::uint8_t head[8];
  put32(head, static_cast<std::uint32_t>(size));
  std::memcpy(head + 4, type, 4);
  uLong crc = crc32(0, head + 4, 4);
  if (size > 0) crc = crc32(crc, data, static_cast<uInt>(size));
  std::uint8_t tail[4];
  put32(tail, static_cast<std::uint32_t>(crc));
  return std::fwrite(head, 1, 8, f) == 8 && (size == 0 || std::fwrite(data, 1, size, f) == size) &&
         std::fwrite(tail, 1, 4, f) == 4;
}

}  // namespace

void write_png(const std::string& path, int width, int height, const std::uint8_t* rgba,
               bool flip_rows) {
  if (width <= 0 || height <= 0) {
    throw png_error(path,
                    "bad image size: got " + std::to_string(width) + "x" + std::to_string(height) +
                        ", expected both > 0",
                    0);
  }
  if (rgba == nullptr) throw png_error(path, "no pixel data (null pointer)", 0);

  const std::string part = path + ".part";
  std::FILE* file = std::fopen(part.c_str(), "wb");
  if (file == nullptr) throw png_error(path, "cannot open " + part, errno);
  const auto fail = [&](const std::string& what, int errnum) {
    std::fclose(file);
    std::remove(part.c_str());
    return png_error(path, what, errnum);
  };

  // Every row with the "sub" filter (each byte minus the one four to its left), deflated by
  // zlib as it goes: rows of one colour, most of a frame, shrink to almost nothing.
  static const std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::uint8_t ihdr[13] = {};
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr + 4, static_cast<std::uint32_t>(height));
  ihdr[8] = 8;  // bits per channel
  ihdr[9] = 6;  // RGBA
  errno = 0;
  if (std::fwrite(kSignature, 1, 8, file) != 8 || !write_chunk(file, "IHDR", ihdr, sizeof ihdr))
    throw fail("cannot write " + part, errno != 0 ? errno : EIO);
  z_stream z{};
  if (deflateInit(&z, g_compression_level) != Z_OK) throw fail("zlib cannot start", 0);
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 4;
  std::vector<std::uint8_t> row(row_bytes + 1), out(1 << 18);
  bool ok = true;
  int write_errno = 0;  // the errno of the first failed write (EFBIG, ENOSPC, ...)
  auto drain = [&](int flush) {
    do {
      z.next_out = out.data();
      z.avail_out = static_cast<uInt>(out.size());
      const int r = deflate(&z, flush);
      if (r == Z_STREAM_ERROR) return false;
      const std::size_t have = out.size() - z.avail_out;
      errno = 0;
      if (have > 0 && !write_chunk(file, "IDAT", out.data(), have)) {
        write_errno = errno;
        return false;
      }
    } while (z.avail_out == 0);
    return true;
  };
  for (int y = 0; y < height && ok; ++y) {
    const int src_y = flip_rows ? height - 1 - y : y;
    const std::uint8_t* src = rgba + static_cast<std::size_t>(src_y) * row_bytes;
    row[0] = 1;  // sub
    std::memcpy(row.data() + 1, src, 4);
    for (std::size_t i = 4; i < row_bytes; ++i)
      row[1 + i] = static_cast<std::uint8_t>(src[i] - src[i - 4]);
    z.next_in = row.data();
    z.avail_in = static_cast<uInt>(row.size());
    ok = drain(Z_NO_FLUSH);
  }
  ok = ok && drain(Z_FINISH);
  errno = 0;
  if (ok && !write_chunk(file, "IEND", nullptr, 0)) {
    write_errno = errno;
    ok = false;
  }
  deflateEnd(&z);
  if (!ok) throw fail("cannot write " + part, write_errno != 0 ? write_errno : EIO);
  errno = 0;
  const int close_result = std::fclose(file);
  if (close_result != 0) {
    const int e = errno != 0 ? errno : EIO;
    std::remove(part.c_str());
    throw png_error(path, "cannot write " + part, e);
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int rename_errno = errno;
    std::remove(part.c_str());
    throw png_error(path, "cannot rename " + part + " to " + path, rename_errno);
  }
}

void set_png_compression_level(int level) {
  g_compression_level = level < 0 ? 0 : level > 9 ? 9 : level;
}

std::string png_frame_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return name;
}

}  // namespace floc
