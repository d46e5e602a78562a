// Tests src/sim/random.cpp: Philox4x32-10 against the known answers of the Random123
// distribution (its kat_vectors file: counter, key -> output).

#include "sim/random.h"

#include <gtest/gtest.h>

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

// The noise kernel of every SIMD target adds the kicks of unit_vector bit for bit: with and
// without agent ids, over ranges that do not start at 0 or fill whole blocks, with seeds and
// steps whose high words are set, and for enough agents that some reject four draws.
TEST(NoiseKernel, EveryTargetAddsUnitVectorsBitForBit) {
  const int n = 3001;
  std::vector<int> ids(n);
  for (int i = 0; i < n; ++i) ids[static_cast<std::size_t>(i)] = (i * 7919) % n;
  const SimdTarget before = simd_target();
  int deep = 0;  // agents whose first four draws were all rejected
  for (SimdTarget target : runnable_simd_targets()) {
    set_simd_target(target);
    for (const bool with_ids : {false, true})
      for (const std::uint64_t seed : {std::uint64_t{1}, std::uint64_t{0x123456789abcdefULL}})
        for (const std::int64_t step : {std::int64_t{0}, std::int64_t{-5}, std::int64_t{1} << 40}) {
          const NoiseKey key{seed, step, static_cast<std::uint32_t>(RandomPurpose::kNoiseHalf)};
          std::vector<double> x(n, 0.25), y(n, -0.0), z(n, 1e-3);
          const int i0 = 3, i1 = n - 2;
          simd_kernels().add_noise(i0, i1, key, with_ids ? ids.data() : nullptr, 0.75,
                                   Xyz{x.data(), y.data(), z.data()});
          for (int i = 0; i < n; ++i) {
            const auto k = static_cast<std::size_t>(i);
            if (i < i0 || i >= i1) {
              ASSERT_EQ(x[k], 0.25);
              continue;
            }
            const auto id = static_cast<std::uint32_t>(with_ids ? ids[k] : i);
            const auto u = unit_vector(seed, step, id, RandomPurpose::kNoiseHalf);
            ASSERT_EQ(x[k], 0.25 + 0.75 * u[0]) << simd_target_name(target) << " agent " << i;
            ASSERT_EQ(y[k], -0.0 + 0.75 * u[1]) << simd_target_name(target) << " agent " << i;
            ASSERT_EQ(z[k], 1e-3 + 0.75 * u[2]) << simd_target_name(target) << " agent " << i;
            if (target == SimdTarget::kScalar && !with_ids) {
              int rejected = 0;
              for (std::uint32_t d = 0; d < 4; ++d) {
                const auto v = uniform2(seed, step, id, RandomPurpose::kNoiseHalf, d);
                const double a = 2 * v[0] - 1, b = 2 * v[1] - 1, s2 = a * a + b * b;
                rejected += (s2 >= 1 || s2 == 0) ? 1 : 0;
              }
              deep += rejected == 4 ? 1 : 0;
            }
          }
        }
  }
  set_simd_target(before);
  EXPECT_GT(deep, 0) << "no agent took the path after four rejected draws";
}

}  // namespace
}  // namespace floc
