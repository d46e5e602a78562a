#include "sim/observables.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace floc {
namespace {

TEST(Efficiency, AlignedIsOneOpposedIsZero) {
  Vec3Array v;
  v.resize(4);
  for (std::size_t i = 0; i < 4; ++i) v.y[i] = 5;
  Efficiency e = efficiency(v, 5);
  EXPECT_DOUBLE_EQ(e.value, 1.0);
  EXPECT_DOUBLE_EQ(e.heading[1], 1.0);
  v.y[1] = v.y[3] = -5;
  e = efficiency(v, 5);
  EXPECT_EQ(e.value, 0.0);
  EXPECT_EQ(e.heading[0], 0.0);
}

TEST(LogSteps, DecadesZeroAndFinal) {
  const auto s = log_steps(1e-3, 12345, 10);  // t_end = 12.345 s
  EXPECT_EQ(s.front(), 0);
  EXPECT_EQ(s.back(), 12345);
  for (std::size_t i = 1; i < s.size(); ++i) EXPECT_LT(s[i - 1], s[i]);
  // 1 s, 10 s, 0.01 s, 0.1 s are on the grid exactly.
  for (std::int64_t want : {10, 100, 1000, 10000})
    EXPECT_NE(std::find(s.begin(), s.end(), want), s.end()) << want;
  // 10 per decade from 1e-3 to 10 s: below ~5 ms several decade points fall on one step and
  // are logged once. Expected: 0, the distinct ceil(t_i / dt), and the final step.
  std::vector<std::int64_t> want{0};
  for (int i = -30; i <= 10; ++i) {
    const auto step = static_cast<std::int64_t>(std::ceil(std::pow(10.0, i / 10.0) / 1e-3 - 1e-6));
    if (step != want.back()) want.push_back(step);
  }
  want.push_back(12345);
  EXPECT_EQ(s, want);
}

TEST(Binder, StandardDefinition) {
  // All equal: <E^4> = <E^2>^2, B = 2/3.
  EXPECT_NEAR(binder_cumulant({0.5, 0.5, 0.5}), 2.0 / 3.0, 1e-15);
  const std::vector<double> e{0.1, 0.9};
  const double m2 = (0.01 + 0.81) / 2, m4 = (1e-4 + 0.6561) / 2;
  EXPECT_NEAR(binder_cumulant(e), 1 - m4 / (3 * m2 * m2), 1e-15);
}

}  // namespace
}  // namespace floc
