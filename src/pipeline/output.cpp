#include "pipeline/output.h"

#include <sys/stat.h>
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

void write_private_file_atomic(const std::string& path, const std::string& text) {
  const auto fail = [&](const std::string& what, int err) {
    return std::runtime_error("cannot write " + path + ": " + what + ": " + std::strerror(err));
  };
  // ".NAME.XXXXXX" beside it, on the same file system, so that the rename is atomic.
  const fs::path target(path);
  std::string hidden(1, '.');
  hidden += target.filename().string();
  hidden += ".XXXXXX";
  std::string temp = (target.parent_path() / hidden).string();
  const int fd = ::mkstemp(temp.data());
  if (fd < 0) throw fail("cannot create a file beside it", errno);
  const auto give_up = [&](const std::string& what) {
    const int err = errno;
    ::close(fd);
    ::unlink(temp.c_str());
    return fail(what, err);
  };
  if (::fchmod(fd, S_IRUSR | S_IWUSR) != 0) throw give_up("fchmod");
  for (std::size_t at = 0; at < text.size();) {
    const ssize_t n = ::write(fd, text.data() + at, text.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw give_up("write");
    at += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) throw give_up("fsync");
  if (::close(fd) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    throw fail("close", err);
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temp.c_str());
    throw fail("rename", err);
  }
}

}  // namespace floc
