// Same scene and seed give the same bits on any thread count and SIMD target, and the same
// bits as when this constant was recorded (any change to the numerics shows up here).

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/simd.h"
#include "sim/state_hash.h"

namespace floc {
namespace {

using test::kExpectedHash;
using test::state_hash;

TEST(Determinism, SameBitsOnOneAndTwoThreads) {
  const std::uint64_t one = state_hash(1);
  const std::uint64_t two = state_hash(2);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, kExpectedHash) << std::hex << "got 0x" << one;
}

// Every target this CPU runs (FLOC_SIMD=scalar|avx2|avx512 picks one for a whole run): one
// thread takes the serial pair loop, two the threaded one.
TEST(Determinism, SameBitsOnEverySimdTarget) {
  const SimdTarget before = simd_target();
  const std::vector<SimdTarget> targets = runnable_simd_targets();
  ASSERT_EQ(targets.front(), SimdTarget::kScalar);
  std::string tested;
  for (SimdTarget t : targets) {
    set_simd_target(t);
    tested += std::string(" ") + simd_target_name(t);
    EXPECT_EQ(state_hash(1), kExpectedHash) << simd_target_name(t) << ", 1 thread";
    EXPECT_EQ(state_hash(2), kExpectedHash) << simd_target_name(t) << ", 2 threads";
  }
  set_simd_target(before);
  RecordProperty("simd_targets", tested);
  std::printf("SIMD targets tested:%s\n", tested.c_str());
}

TEST(Determinism, RefusesTargetsThisCpuCannotRun) {
  const std::vector<SimdTarget> targets = runnable_simd_targets();
  for (SimdTarget t : {SimdTarget::kAvx2, SimdTarget::kAvx512}) {
    if (std::find(targets.begin(), targets.end(), t) == targets.end()) {
      EXPECT_THROW(set_simd_target(t), std::invalid_argument) << simd_target_name(t);
    }
  }
  EXPECT_NO_THROW(set_simd_target(SimdTarget::kScalar));
  set_simd_target(targets.back());
}

}  // namespace
}  // namespace floc
