#include "pipeline/output.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace floc {

namespace fs = std::filesystem;

void prepare_output_dir(const std::string& dir, bool force) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw OutputError("output directory " + dir + " exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !force)
      throw OutputError("output directory " + dir +
                        " is not empty (use --force to write into it, or -o another directory)");
  } else {
    fs::create_directories(dir, ec);
    if (ec) throw OutputError("cannot create output directory " + dir + ": " + ec.message());
  }
  if (access(dir.c_str(), W_OK) != 0)
    throw OutputError("output directory " + dir + " is not writable: " + std::strerror(errno));
}

void write_file_atomic(const std::string& path, const std::string& text) {
  const std::string part = path + ".part";
  {
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    out << text;
    out.flush();
    if (!out) {
      std::remove(part.c_str());
      throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    }
  }
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(part.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(err));
  }
}

}  // namespace floc
