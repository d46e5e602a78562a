#pragma once
// Counter-based random numbers (Philox4x32-10, Salmon et al. 2011): every number is a pure
// function of (seed, step, agent, purpose, draw), so results do not depend on thread count,
// scheduling or the order in which agents are visited.

#include <array>
#include <cstdint>

namespace floc {

/// What a random number is for; part of the counter, so streams never overlap.
enum class RandomPurpose : std::uint32_t {
  kPlacement = 1,  ///< initial positions
  kHeading = 2,    ///< initial headings
  kNoiseHalf = 3,  ///< noise of the midpoint method's first (half-step) evaluation
  kNoiseFull = 4,  ///< noise of the full-step evaluation (midpoint second, or Euler)
};

/// Philox4x32-10 block function: 128 random bits from a 128-bit counter and a 64-bit key.
std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> counter,
                                        std::array<std::uint32_t, 2> key);

/// Two independent uniform doubles in [0, 1) with 53 random bits each.
std::array<double, 2> uniform2(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                               RandomPurpose purpose, std::uint32_t draw);

/// A direction uniformly distributed on the unit sphere (Marsaglia 1972, by rejection, so
/// only sqrt is used and the result is the same on every libm).
std::array<double, 3> unit_vector(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                                  RandomPurpose purpose);

/// The direction of a noise kick: uniform on the unit sphere by Marsaglia's rejection as
/// unit_vector(), with two candidate points of the disc per Philox call (words 0-1, then 2-3,
/// each coordinate (r + 1/2) 2^-31 - 1 from one 32-bit word), so that a kick needs a second
/// call once in 22 (unit_vector: once in 5). A different stream from unit_vector's.
std::array<double, 3> noise_direction(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                                      RandomPurpose purpose);

/// A coordinate of noise_direction()'s candidates from one 32-bit word r (given as a double,
/// which holds it exactly): (r + 1/2) 2^-31 - 1, exact, in (-1, 1) and never 0, so a
/// candidate is never the centre of the disc. The SIMD noise kernels call it too.
inline double noise_coordinate(double word) {
  return (word - 2147483647.5) * (1.0 / 2147483648.0);
}

}  // namespace floc
