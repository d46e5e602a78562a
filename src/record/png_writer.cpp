#include "record/png_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <zlib.h>

#include <functional>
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

// Where encoded bytes go: a file or a string. Returns false (errno set) when a write fails.
using PngSink = std::function<bool(const std::uint8_t*, std::size_t)>;

// Writes one PNG chunk (length, type, data, CRC); false on a write error.
bool write_chunk(const PngSink& out, const char* type, const std::uint8_t* data, std::size_t size) {
  std::uint8_t head[8];
  put32(head, static_cast<std::uint32_t>(size));
  std::memcpy(head + 4, type, 4);
  uLong crc = crc32(0, head + 4, 4);
  if (size > 0) crc = crc32(crc, data, static_cast<uInt>(size));
  std::uint8_t tail[4];
  put32(tail, static_cast<std::uint32_t>(crc));
  return out(head, 8) && (size == 0 || out(data, size)) && out(tail, 4);
}

// Why encode() stopped: zlib failed (no errno), or a write failed (its errno, else EIO).
struct EncodeFailure {
  bool zlib = false;
  int errnum = 0;
};

// The PNG of `rgba`, chunk by chunk into `out`: the one encoder behind the file and the
// bytes in memory, so that both are the same bytes. True when every write succeeded.
bool encode(int width, int height, const std::uint8_t* rgba, bool flip_rows, const PngSink& out,
            EncodeFailure& failure) {
  // Every row with the "sub" filter (each byte minus the one four to its left), deflated by
  // zlib as it goes: rows of one colour, most of a frame, shrink to almost nothing.
  static const std::uint8_t kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::uint8_t ihdr[13] = {};
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr + 4, static_cast<std::uint32_t>(height));
  ihdr[8] = 8;  // bits per channel
  ihdr[9] = 6;  // RGBA
  errno = 0;
  if (!out(kSignature, 8) || !write_chunk(out, "IHDR", ihdr, sizeof ihdr)) {
    failure.errnum = errno != 0 ? errno : EIO;
    return false;
  }
  z_stream z{};
  if (deflateInit(&z, g_compression_level) != Z_OK) {
    failure.zlib = true;
    return false;
  }
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 4;
  std::vector<std::uint8_t> row(row_bytes + 1), deflated(1 << 18);
  bool ok = true;
  int write_errno = 0;  // the errno of the first failed write (EFBIG, ENOSPC, ...)
  auto drain = [&](int flush) {
    do {
      z.next_out = deflated.data();
      z.avail_out = static_cast<uInt>(deflated.size());
      const int r = deflate(&z, flush);
      if (r == Z_STREAM_ERROR) return false;
      const std::size_t have = deflated.size() - z.avail_out;
      errno = 0;
      if (have > 0 && !write_chunk(out, "IDAT", deflated.data(), have)) {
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
  if (ok && !write_chunk(out, "IEND", nullptr, 0)) {
    write_errno = errno;
    ok = false;
  }
  deflateEnd(&z);
  if (!ok) failure.errnum = write_errno != 0 ? write_errno : EIO;
  return ok;
}

void check_image(const std::string& what, int width, int height, const std::uint8_t* rgba) {
  if (width <= 0 || height <= 0) {
    throw png_error(what,
                    "bad image size: got " + std::to_string(width) + "x" + std::to_string(height) +
                        ", expected both > 0",
                    0);
  }
  if (rgba == nullptr) throw png_error(what, "no pixel data (null pointer)", 0);
}

}  // namespace

void write_png(const std::string& path, int width, int height, const std::uint8_t* rgba,
               bool flip_rows) {
  check_image(path, width, height, rgba);
  const std::string part = path + ".part";
  std::FILE* file = std::fopen(part.c_str(), "wb");
  if (file == nullptr) throw png_error(path, "cannot open " + part, errno);
  const auto fail = [&](const std::string& what, int errnum) {
    std::fclose(file);
    std::remove(part.c_str());
    return png_error(path, what, errnum);
  };
  EncodeFailure failure;
  const PngSink to_file = [file](const std::uint8_t* data, std::size_t size) {
    return std::fwrite(data, 1, size, file) == size;
  };
  if (!encode(width, height, rgba, flip_rows, to_file, failure)) {
    if (failure.zlib) throw fail("zlib cannot start", 0);
    throw fail("cannot write " + part, failure.errnum);
  }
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

std::string encode_png(int width, int height, const std::uint8_t* rgba, bool flip_rows) {
  check_image("in memory", width, height, rgba);
  std::string bytes;
  const PngSink to_string = [&bytes](const std::uint8_t* data, std::size_t size) {
    bytes.append(reinterpret_cast<const char*>(data), size);
    return true;
  };
  EncodeFailure failure;
  if (!encode(width, height, rgba, flip_rows, to_string, failure))
    throw png_error("in memory", failure.zlib ? "zlib cannot start" : "cannot encode", 0);
  return bytes;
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
