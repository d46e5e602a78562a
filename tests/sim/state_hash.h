#pragma once
// The determinism scene (3000 agents: the threaded paths; noise and delay on) and the hash of
// its state after 150 steps: tests/sim/determinism_test.cpp checks it on every thread count
// and SIMD target, tests/portability/ on other CPUs and on aarch64.

#include <omp.h>

#include <cstdint>

#include "sim/observables.h"
#include "sim/simulation.h"

namespace floc::test {

inline std::uint64_t state_hash(int threads) {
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
  if (!sim.advance(150).ok) return 0;
  return state_fingerprint(sim.state());
}

// Recorded with this code; a change of the numerics must update it knowingly.
constexpr std::uint64_t kExpectedHash = 0x7c17b2976039f585ull;

}  // namespace floc::test
