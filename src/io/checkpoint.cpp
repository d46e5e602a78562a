#include "io/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/serialize.h"

namespace floc {

namespace {

constexpr char kMagic[] = "FLOC checkpoint 1\n";

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

}  // namespace

void sync_file(int fd, const std::string& name) {
  if (::fsync(fd) != 0)
    throw std::runtime_error("cannot write " + name + ": " + std::strerror(errno));
}

void sync_directory(const std::string& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // not every filesystem lets a directory be opened; the rename stands
  ::fsync(fd);
  ::close(fd);
}

void sync_filesystem(const std::string& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  const int r = ::syncfs(fd);
  const int e = errno;
  ::close(fd);
  if (r != 0) throw std::runtime_error("cannot write to " + dir + ": " + std::strerror(e));
}

void write_checkpoint(const std::string& path, const CheckpointSections& sections) {
  // The rename below would replace whatever is there: never a device, a folder or a pipe.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw std::runtime_error("cannot write " + path + ": it exists and is not a regular file");
  ByteWriter w;
  w.put<std::uint64_t>(sections.size());
  for (const auto& [name, bytes] : sections) {
    w.put_string(name);
    w.put_string(bytes);
  }
  const std::string body = w.take();
  const std::uint64_t sum = fnv1a(body);
  const std::string part = path + ".part";
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + part + ": " + std::strerror(errno));
  auto put = [&](const void* data, std::size_t n) {
    const char* p = static_cast<const char*>(data);
    while (n > 0) {
      const ssize_t k = ::write(fd, p, n);
      if (k < 0) {
        if (errno == EINTR) continue;
        const int e = errno;
        ::close(fd);
        std::remove(part.c_str());
        throw std::runtime_error("cannot write " + part + ": " + std::strerror(e));
      }
      p += k;
      n -= static_cast<std::size_t>(k);
    }
  };
  put(kMagic, sizeof kMagic - 1);
  put(body.data(), body.size());
  put(&sum, sizeof sum);
  try {
    sync_file(fd, part);
  } catch (...) {
    ::close(fd);
    std::remove(part.c_str());
    throw;
  }
  ::close(fd);
  if (std::rename(part.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(part.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(e));
  }
  sync_directory(std::filesystem::path(path).parent_path().string());
}

CheckpointSections read_checkpoint(const std::string& path) {
  // A device or a pipe (/dev/zero) would be read forever: only a file is a checkpoint.
  std::error_code ec;
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    throw CheckpointError(path + ": not a floc checkpoint (not a regular file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot read checkpoint: " + std::strerror(errno));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  const std::size_t magic = sizeof kMagic - 1;
  if (all.size() < magic + 8 || all.compare(0, magic, kMagic) != 0)
    throw CheckpointError(path + ": not a floc checkpoint");
  const std::string body = all.substr(magic, all.size() - magic - 8);
  std::uint64_t sum = 0;
  std::memcpy(&sum, all.data() + all.size() - 8, 8);
  if (sum != fnv1a(body)) throw CheckpointError(path + ": checkpoint is damaged (checksum)");
  CheckpointSections out;
  try {
    ByteReader r(body);
    const auto n = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < n; ++k) {
      std::string name = r.get_string();
      out[name] = r.get_string();
    }
  } catch (const std::invalid_argument&) {
    throw CheckpointError(path + ": checkpoint is damaged");
  }
  return out;
}

}  // namespace floc
