#pragma once
// A fresh scratch directory per test (named after the test), so tests can run in parallel.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace floc::test {

/// FLOC_BINARY_DIR/test_scratch/<module>/<Suite.Name>, emptied and created.
inline std::filesystem::path scratch_dir(const std::string& module) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::filesystem::path dir = std::filesystem::path(FLOC_BINARY_DIR) / "test_scratch" /
                                    module /
                                    (std::string(info->test_suite_name()) + "." + info->name());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace floc::test
