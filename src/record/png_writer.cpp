#include "record/png_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

// stb_image_write is compiled into this file only, with internal linkage
// (STB_IMAGE_WRITE_STATIC), so that another library of floc defining it too cannot clash
// at link time. Its code does not meet our warning flags, hence the pragmas.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wpedantic"
#define STB_IMAGE_WRITE_STATIC
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace floc {
namespace {

std::runtime_error png_error(const std::string& path, const std::string& what, int errnum) {
  std::string message = "png " + path + ": " + what;
  if (errnum != 0) message += ": " + std::string(std::strerror(errnum));
  return std::runtime_error(message);
}

// Receives the finished PNG from stb (in one call, as stb encodes into memory first) and
// remembers the first write error, since stb's callback cannot report one.
struct FileSink {
  std::FILE* file = nullptr;
  int error = 0;
};

void write_to_sink(void* context, void* data, int size) {
  auto* sink = static_cast<FileSink*>(context);
  if (sink->error != 0 || size <= 0) return;
  errno = 0;
  if (std::fwrite(data, 1, static_cast<std::size_t>(size), sink->file) !=
      static_cast<std::size_t>(size)) {
    sink->error = errno != 0 ? errno : EIO;
  }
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
  FileSink sink;
  sink.file = std::fopen(part.c_str(), "wb");
  if (sink.file == nullptr) throw png_error(path, "cannot open " + part, errno);

  // Bottom-up rows are written by starting at the last row with a negative stride, which
  // stb supports; its global stbi_flip_vertically_on_write would not be thread-safe.
  const int row_bytes = width * 4;
  const std::uint8_t* first_row =
      flip_rows ? rgba + static_cast<std::ptrdiff_t>(height - 1) * row_bytes : rgba;
  const int stride = flip_rows ? -row_bytes : row_bytes;
  const int encoded =
      stbi_write_png_to_func(write_to_sink, &sink, width, height, 4, first_row, stride);

  errno = 0;
  const int close_result = std::fclose(sink.file);
  const int close_errno = errno;
  const auto fail = [&](const std::string& what, int errnum) {
    std::remove(part.c_str());
    return png_error(path, what, errnum);
  };
  if (encoded == 0) throw fail("PNG encoding failed (out of memory)", 0);
  if (sink.error != 0) throw fail("cannot write " + part, sink.error);
  if (close_result != 0) throw fail("cannot write " + part, close_errno != 0 ? close_errno : EIO);
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int rename_errno = errno;
    throw fail("cannot rename " + part + " to " + path, rename_errno);
  }
}

void set_png_compression_level(int level) {
  stbi_write_png_compression_level = level < 0 ? 0 : level > 9 ? 9 : level;
}

std::string png_frame_name(int index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", index);
  return name;
}

}  // namespace floc
