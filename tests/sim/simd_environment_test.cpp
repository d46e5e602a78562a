// Every simulation test runs on the SIMD target FLOC_SIMD names (tests/sim/CMakeLists.txt runs
// the whole program once per target); a target this CPU cannot run skips the program (exit
// 77), any other bad value fails it.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sim/simd.h"

namespace floc {
namespace {

class SimdEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    try {
      std::printf("SIMD kernels: %s\n", simd_target_name(simd_target()));
    } catch (const std::invalid_argument& e) {
      std::printf("%s\n", e.what());
      std::exit(std::string(e.what()).find("cannot run it") != std::string::npos ? 77 : 1);
    }
  }
};

[[maybe_unused]] ::testing::Environment* const kSimdEnvironment =
    ::testing::AddGlobalTestEnvironment(new SimdEnvironment);

TEST(Simd, TheChosenTargetIsRunnable) {
  const auto targets = runnable_simd_targets();
  EXPECT_NE(std::find(targets.begin(), targets.end(), simd_target()), targets.end());
}

}  // namespace
}  // namespace floc
