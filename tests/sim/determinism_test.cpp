// Same scene and seed give the same bits on any thread count, and the same bits as when
// this constant was recorded (any change to the numerics shows up here).

#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "sim/simulation.h"

namespace floc {
namespace {

std::uint64_t fnv1a(const std::vector<double>& v, std::uint64_t h) {
  for (double d : v) {
    unsigned char bytes[sizeof d];
    std::memcpy(bytes, &d, sizeof d);
    for (unsigned char b : bytes) h = (h ^ b) * 0x100000001b3ull;
  }
  return h;
}

std::uint64_t state_hash(int threads) {
  omp_set_num_threads(threads);
  SimConfig c;
  c.model.agents = 3000;  // above the threshold where loops go parallel
  // 50 * cbrt(3000 / 200), written out: GCC folds cbrt exactly (...352), libm's cbrt, which
  // clang calls, rounds to ...349, and the hash would follow the compiler.
  c.model.box = 123.31060371652352;
  c.model.noise = 20;
  c.model.delay = 0.003;
  c.start.seed = 12345;
  Simulation sim(c);
  EXPECT_TRUE(sim.advance(150).ok);
  std::uint64_t h = 0xcbf29ce484222325ull;
  h = fnv1a(sim.state().position.x, h);
  h = fnv1a(sim.state().position.y, h);
  h = fnv1a(sim.state().position.z, h);
  h = fnv1a(sim.state().velocity.x, h);
  h = fnv1a(sim.state().velocity.y, h);
  h = fnv1a(sim.state().velocity.z, h);
  return h;
}

// Recorded with this code; a change of the numerics must update it knowingly.
constexpr std::uint64_t kExpectedHash = 0x1c7a76a9f81ff2dbull;

TEST(Determinism, SameBitsOnOneAndTwoThreads) {
  const std::uint64_t one = state_hash(1);
  const std::uint64_t two = state_hash(2);
  EXPECT_EQ(one, two);
  EXPECT_EQ(one, kExpectedHash) << std::hex << "got 0x" << one;
}

}  // namespace
}  // namespace floc
