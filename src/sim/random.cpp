#include "sim/random.h"

#include <cmath>

namespace floc {

std::array<std::uint32_t, 4> philox4x32(std::array<std::uint32_t, 4> c,
                                        std::array<std::uint32_t, 2> k) {
  constexpr std::uint64_t kM0 = 0xD2511F53u, kM1 = 0xCD9E8D57u;
  constexpr std::uint32_t kW0 = 0x9E3779B9u, kW1 = 0xBB67AE85u;
  for (int round = 0; round < 10; ++round) {
    const std::uint64_t p0 = kM0 * c[0];
    const std::uint64_t p1 = kM1 * c[2];
    const auto hi0 = static_cast<std::uint32_t>(p0 >> 32), lo0 = static_cast<std::uint32_t>(p0);
    const auto hi1 = static_cast<std::uint32_t>(p1 >> 32), lo1 = static_cast<std::uint32_t>(p1);
    c = {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
    k[0] += kW0;
    k[1] += kW1;
  }
  return c;
}

namespace {

// The 128 bits of one draw: counter (step low, step high, agent, purpose << 24 | draw), key
// (seed low, seed high). The draw index takes the low 24 bits beside the purpose: 16 million
// draws per key.
std::array<std::uint32_t, 4> draw_words(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                                        RandomPurpose purpose, std::uint32_t draw) {
  const auto s = static_cast<std::uint64_t>(step);
  return philox4x32({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(s >> 32), agent,
                     (static_cast<std::uint32_t>(purpose) << 24) | (draw & 0xFFFFFFu)},
                    {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)});
}

}  // namespace

std::array<double, 2> uniform2(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                               RandomPurpose purpose, std::uint32_t draw) {
  const auto r = draw_words(seed, step, agent, purpose, draw);
  const std::uint64_t a = (std::uint64_t{r[0]} << 32) | r[1];
  const std::uint64_t b = (std::uint64_t{r[2]} << 32) | r[3];
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return {static_cast<double>(a >> 11) * kTwoToMinus53,
          static_cast<double>(b >> 11) * kTwoToMinus53};
}

std::array<double, 3> unit_vector(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                                  RandomPurpose purpose) {
  for (std::uint32_t draw = 0;; ++draw) {
    const auto u = uniform2(seed, step, agent, purpose, draw);
    const double x1 = 2 * u[0] - 1, x2 = 2 * u[1] - 1;
    const double s = x1 * x1 + x2 * x2;
    if (s >= 1 || s == 0) continue;  // accepted with probability pi/4
    const double root = 2 * std::sqrt(1 - s);
    return {x1 * root, x2 * root, 1 - 2 * s};
  }
}

std::array<double, 3> noise_direction(std::uint64_t seed, std::int64_t step, std::uint32_t agent,
                                      RandomPurpose purpose) {
  for (std::uint32_t draw = 0;; ++draw) {
    const auto r = draw_words(seed, step, agent, purpose, draw);
    for (int c = 0; c < 4; c += 2) {
      const double x1 = noise_coordinate(r[c]), x2 = noise_coordinate(r[c + 1]);
      const double sum = x1 * x1 + x2 * x2;
      if (sum >= 1) continue;  // accepted with probability pi/4
      const double root = 2 * std::sqrt(1 - sum);
      return {x1 * root, x2 * root, 1 - 2 * sum};
    }
  }
}

}  // namespace floc
