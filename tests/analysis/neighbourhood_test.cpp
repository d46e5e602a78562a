// Neighbourhood quantities: the cell grid finds what comparing every pair finds, across the
// faces of the periodic cube too.

#include "analysis/neighbourhood.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace floc {
namespace {

std::vector<float> random_positions(int n, double box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, static_cast<float>(box));
  std::vector<float> p(3 * static_cast<std::size_t>(n));
  for (float& x : p) x = u(rng);
  return p;
}

double image_distance(const std::vector<float>& p, std::size_t i, std::size_t j, double box) {
  double d2 = 0;
  for (std::size_t c = 0; c < 3; ++c) {
    double d = static_cast<double>(p[3 * j + c]) - p[3 * i + c];
    d -= box * std::round(d / box);
    d2 += d * d;
  }
  return std::sqrt(d2);
}

TEST(Neighbourhood, CountsAndNearestAreThoseOfEveryPair) {
  const double box = 50, radius = 10;
  for (int n : {2, 7, 200, 1500}) {
    const auto p = random_positions(n, box, 17u + static_cast<unsigned>(n));
    const auto count = neighbour_counts(p, box, radius);
    const auto nearest = nearest_distances(p, box);
    ASSERT_EQ(count.size(), static_cast<std::size_t>(n));
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      int expected = 0;
      double best = 1e300;
      for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
        if (j == i) continue;
        const double d = image_distance(p, i, j, box);
        expected += d < radius;
        best = std::min(best, d);
      }
      EXPECT_EQ(count[i], static_cast<float>(expected)) << n << " agent " << i;
      EXPECT_NEAR(nearest[i], best, 1e-4 * best) << n << " agent " << i;
    }
  }
}

TEST(Neighbourhood, ReachesAcrossTheFaces) {
  // Agents 0 and 1 are 2 m apart through the x = 0 face; agent 2 is alone in the middle.
  const std::vector<float> p{0.5f, 10, 10, 48.5f, 10, 10, 25, 30, 30};
  EXPECT_EQ(neighbour_counts(p, 50, 3), (std::vector<float>{1, 1, 0}));
  const auto nearest = nearest_distances(p, 50);
  EXPECT_NEAR(nearest[0], 2.0f, 1e-5f);
  EXPECT_NEAR(nearest[1], 2.0f, 1e-5f);
  const std::vector<float> v{1, 0, 0, 0, 2, 0, 0, 0, 1};
  const auto order = local_order(p, v, 50, 3);
  EXPECT_FLOAT_EQ(order[0], 1.0f);    // one neighbour: its heading, unit length
  EXPECT_TRUE(std::isnan(order[2]));  // no neighbours: no value
  EXPECT_TRUE(std::isnan(nearest_distances({1, 2, 3}, 50)[0]));
}

TEST(Neighbourhood, LocalOrderIsOneWhenAlignedAndSmallWhenOpposed) {
  const double box = 20;
  const auto p = random_positions(300, box, 5);
  std::vector<float> same(p.size()), opposed(p.size());
  for (std::size_t i = 0; i < p.size() / 3; ++i) {
    same[3 * i] = 3;  // all along +x, any speed
    opposed[3 * i] = (i % 2) ? 1.0f : -1.0f;
  }
  for (float o : local_order(p, same, box, 6)) EXPECT_NEAR(o, 1.0f, 1e-6f);
  double mean = 0;
  for (float o : local_order(p, opposed, box, 6)) mean += o;
  EXPECT_LT(mean / 300, 0.3);
}

}  // namespace
}  // namespace floc
