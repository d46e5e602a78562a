// Tests src/sim/random.cpp: Philox4x32-10 against the known answers of the Random123
// distribution (its kat_vectors file: counter, key -> output).

#include "sim/random.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <vector>

#include "sim/kernels.h"
#include "sim/simd.h"

namespace floc {
namespace {

TEST(Philox, KnownAnswers) {
  using C = std::array<std::uint32_t, 4>;
  using K = std::array<std::uint32_t, 2>;
  EXPECT_EQ(philox4x32(C{0, 0, 0, 0}, K{0, 0}),
            (C{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(
      philox4x32(C{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff}, K{0xffffffff, 0xffffffff}),
      (C{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(
      philox4x32(C{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344}, K{0xa4093822, 0x299f31d0}),
      (C{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

// The Philox words of noise_direction's draw `draw`: counter (step low, step high, agent,
// purpose << 24 | draw), key (seed low, seed high).
std::array<std::uint32_t, 4> noise_words(std::uint64_t seed, std::int64_t step, std::uint32_t id,
                                         std::uint32_t draw) {
  const auto s = static_cast<std::uint64_t>(step);
  return philox4x32({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(s >> 32), id,
                     (static_cast<std::uint32_t>(RandomPurpose::kNoiseHalf) << 24) | draw},
                    {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)});
}

// A candidate's coordinates (p + 1/2) 2^-31 - 1, written as the documentation says it.
double coordinate(std::uint32_t p) {
  return (p + 0.5) / 2147483648.0 - 1;
}

bool outside(std::uint32_t p, std::uint32_t q) {
  const double a = coordinate(p), b = coordinate(q);
  return a * a + b * b >= 1;
}

// Whether noise_direction's draw `draw` of an agent has neither candidate in the unit disc.
bool both_rejected(std::uint64_t seed, std::int64_t step, std::uint32_t id, std::uint32_t draw) {
  const auto r = noise_words(seed, step, id, draw);
  return outside(r[0], r[1]) && outside(r[2], r[3]);
}

// noise_direction is Marsaglia's map of the first candidate inside the disc, taken in the
// documented order (draw 0 words 0-1, words 2-3, then draw 1 ...): checked on agents whose
// direction comes from each of the first three candidates.
TEST(NoiseDirection, TakesTheFirstCandidateInsideTheDisc) {
  int from[3] = {0, 0, 0};
  for (std::uint32_t id = 0; id < 2000; ++id) {
    const auto r0 = noise_words(5, 77, id, 0), r1 = noise_words(5, 77, id, 1);
    const std::array<std::uint32_t, 6> words{r0[0], r0[1], r0[2], r0[3], r1[0], r1[1]};
    int c = 0;
    while (c < 3 && outside(words[2 * c], words[2 * c + 1])) ++c;
    if (c == 3) continue;
    const double a = coordinate(words[2 * c]), b = coordinate(words[2 * c + 1]);
    const double s = a * a + b * b, root = 2 * std::sqrt(1 - s);
    const auto u = noise_direction(5, 77, id, RandomPurpose::kNoiseHalf);
    ASSERT_EQ(u[0], a * root) << "agent " << id;
    ASSERT_EQ(u[1], b * root) << "agent " << id;
    ASSERT_EQ(u[2], 1 - 2 * s) << "agent " << id;
    ++from[c];
  }
  EXPECT_GT(from[0], 1000);
  EXPECT_GT(from[1], 50);  // about 2000 * 0.215 * 0.785 = 337
  EXPECT_GT(from[2], 10);  // about 2000 * 0.046 * 0.785 = 72
}

// noise_direction is uniform on the sphere: the mean of each component near 0, of its
// square near 1/3, the length 1, and about 1 call in 22 needs a second draw.
TEST(NoiseDirection, IsUniformOnTheSphere) {
  const int n = 200000;
  double m[3] = {0, 0, 0}, m2[3] = {0, 0, 0};
  int second = 0;
  for (int i = 0; i < n; ++i) {
    const auto u = noise_direction(99, 7, static_cast<std::uint32_t>(i), RandomPurpose::kNoiseHalf);
    ASSERT_NEAR(u[0] * u[0] + u[1] * u[1] + u[2] * u[2], 1.0, 1e-15);
    for (int k = 0; k < 3; ++k) {
      m[k] += u[k] / n;
      m2[k] += u[k] * u[k] / n;
    }
    second += both_rejected(99, 7, static_cast<std::uint32_t>(i), 0) ? 1 : 0;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m[k], 0.0, 5 * std::sqrt(1.0 / 3 / n)) << "component " << k;
    EXPECT_NEAR(m2[k], 1.0 / 3, 5 * std::sqrt(4.0 / 45 / n)) << "component " << k;
  }
  const double p = (1 - M_PI / 4) * (1 - M_PI / 4);  // 0.0461
  EXPECT_NEAR(second / double(n), p, 5 * std::sqrt(p / n));
}

// The noise kernel of every SIMD target adds the kicks of noise_direction bit for bit: with
// and without agent ids, over ranges of many lengths that do not start at 0 or fill whole
// blocks, with seeds and steps whose high words are set, and for enough agents that some
// reject both candidates of two draws (the kernel's scalar path).
TEST(NoiseKernel, EveryTargetAddsNoiseDirectionsBitForBit) {
  const int n = 9001;
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[static_cast<std::size_t>(i)] = (i * 7919) % n;
  const SimdTarget before = simd_target();
  int deep = 0;  // agents whose draws 0 and 1 were both rejected
  for (SimdTarget target : runnable_simd_targets()) {
    set_simd_target(target);
    for (const bool with_ids : {false, true})
      for (const std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{0x123456789abcdefULL}})
        for (const std::int64_t step : {std::int64_t{0}, std::int64_t{-5}, std::int64_t{1} << 40})
          for (const int i0 : {0, 3})
            for (const int length : {1, 7, 8, 9, 31, 33, 47, 200, n - 5}) {
              const NoiseKey key{seed, step, static_cast<std::uint32_t>(RandomPurpose::kNoiseHalf)};
              std::vector<double> x(n, 0.25), y(n, -0.0), z(n, 1e-3);
              const int i1 = i0 + length;
              simd_kernels().add_noise(i0, i1, key, with_ids ? ids.data() : nullptr, 0.75,
                                       Xyz{x.data(), y.data(), z.data()});
              for (int i = 0; i < n; ++i) {
                const auto k = static_cast<std::size_t>(i);
                if (i < i0 || i >= i1) {
                  ASSERT_EQ(x[k], 0.25);
                  ASSERT_EQ(y[k], -0.0);
                  ASSERT_EQ(z[k], 1e-3);
                  continue;
                }
                const auto id = static_cast<std::uint32_t>(with_ids ? ids[k] : i);
                const auto u = noise_direction(seed, step, id, RandomPurpose::kNoiseHalf);
                ASSERT_EQ(x[k], 0.25 + 0.75 * u[0]) << simd_target_name(target) << " agent " << i;
                ASSERT_EQ(y[k], -0.0 + 0.75 * u[1]) << simd_target_name(target) << " agent " << i;
                ASSERT_EQ(z[k], 1e-3 + 0.75 * u[2]) << simd_target_name(target) << " agent " << i;
                if (target == SimdTarget::kScalar && !with_ids && length == n - 5 && i0 == 3)
                  deep += both_rejected(seed, step, id, 0) && both_rejected(seed, step, id, 1);
              }
            }
  }
  set_simd_target(before);
  EXPECT_GT(deep, 0) << "no agent took the path after two rejected draws";
}

}  // namespace
}  // namespace floc
