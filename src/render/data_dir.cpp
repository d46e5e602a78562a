#include "render/data_dir.h"

#include <cstdlib>
#include <filesystem>

namespace floc {

std::string data_directory(const char* name, const char* env, const char* built_in) {
  if (const char* dir = std::getenv(env); dir != nullptr && *dir != '\0') return dir;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const std::filesystem::path installed = exe.parent_path().parent_path() / "share/floc" / name;
    if (std::filesystem::is_directory(installed, ec)) return installed.string();
  }
  return built_in;
}

}  // namespace floc
