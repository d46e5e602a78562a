// Neighbour-search forces equal an all-pairs minimum-image computation.

#include "sim/neighbor_list.h"

#include <gtest/gtest.h>
#include <omp.h>

#include <omp.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "sim/forces.h"
#include "sim/random.h"
#include "sim_test_util.h"

namespace floc {
namespace {

// Independent all-pairs, minimum-image repulsion written out plainly.
Vec3Array brute_force(const Vec3Array& p, double box, double cutoff) {
  const int n = p.size();
  Vec3Array a;
  a.resize(n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const auto I = static_cast<std::size_t>(i), J = static_cast<std::size_t>(j);
      double d[3] = {p.x[I] - p.x[J], p.y[I] - p.y[J], p.z[I] - p.z[J]};
      for (double& c : d) c -= box * std::round(c / box);
      const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (cutoff > 0 && r >= cutoff) continue;
      const double f = 1.0 / (r * r);
      a.x[I] += f * d[0] / r;
      a.y[I] += f * d[1] / r;
      a.z[I] += f * d[2] / r;
    }
  return a;
}

struct Geometry {
  double box_over_cutoff;
  int agents;
};

void PrintTo(const Geometry& g, std::ostream* os) {
  *os << "L/R = " << g.box_over_cutoff << ", N = " << g.agents;
}

class NeighborSearch : public ::testing::TestWithParam<Geometry> {};

TEST_P(NeighborSearch, ForcesEqualAllPairs) {
  const Geometry g = GetParam();
  const double cutoff = g.box_over_cutoff > 0 ? 10.0 : 0.0;
  const double box = g.box_over_cutoff > 0 ? 10.0 * g.box_over_cutoff : 37.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    ModelParams m;
    m.agents = g.agents;
    m.box = box;
    m.cutoff = cutoff;
    AgentState s = test::empty_state(g.agents);
    // Random positions (some pairs very close, which makes the check sharp).
    for (int i = 0; i < g.agents; ++i) {
      const auto u = uniform2(seed, 7, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
      const auto w = uniform2(seed, 7, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
      test::set_agent(s, i, u[0] * box, u[1] * box, w[0] * box, m.speed, 0, 0);
    }
    NeighborList list;
    if (cutoff > 0) {
      list.configure(g.agents, box, cutoff, 1.0);
      list.build(s.position, true);
    }
    Vec3Array got;
    ForceScratch scratch;
    got.resize(g.agents);
    compute_accelerations(m, cutoff > 0 ? &list : nullptr, s.position, s.velocity, s.heading, {},
                          got, scratch);
    const Vec3Array want = brute_force(s.position, box, cutoff);
    double scale = 0;
    for (int i = 0; i < g.agents; ++i)
      scale = std::max(scale, std::abs(want.x[static_cast<std::size_t>(i)]));
    for (int i = 0; i < g.agents; ++i) {
      const auto k = static_cast<std::size_t>(i);
      ASSERT_NEAR(got.x[k], want.x[k], 1e-11 * scale)
          << "agent " << i << " L/R " << g.box_over_cutoff;
      ASSERT_NEAR(got.y[k], want.y[k], 1e-11 * scale) << "agent " << i;
      ASSERT_NEAR(got.z[k], want.z[k], 1e-11 * scale) << "agent " << i;
    }
  }
}

// L/R = 5 (5 cells), 3.2 (3 cells, non-integer), 2.5 (2 cells: stencil wraps), 1.5 (1 cell),
// and 0 meaning no cutoff; 3000 agents take the slot-space list of the threaded path.
INSTANTIATE_TEST_SUITE_P(BoxOverCutoff, NeighborSearch,
                         ::testing::Values(Geometry{5, 300}, Geometry{3.2, 200}, Geometry{2.5, 150},
                                           Geometry{1.5, 80}, Geometry{0, 120}, Geometry{5, 3000}),
                         [](const ::testing::TestParamInfo<Geometry>& p) {
                           // "L_over_R_3p2_N200"; "no_cutoff_N120"
                           const Geometry& g = p.param;
                           std::string r = g.box_over_cutoff > 0
                                               ? "L_over_R_" + std::to_string(g.box_over_cutoff)
                                               : std::string("no_cutoff");
                           if (g.box_over_cutoff > 0) {
                             r.erase(r.find_last_not_of('0') + 1);
                             if (r.back() == '.') r.pop_back();
                           }
                           for (char& c : r)
                             if (c == '.') c = 'p';
                           return r + "_N" + std::to_string(g.agents);
                         });

// Agents at uniform random positions, all moving at v0 along x (so no self-propulsion).
AgentState random_gas(const ModelParams& m, std::uint64_t seed) {
  AgentState s = test::empty_state(m.agents);
  for (int i = 0; i < m.agents; ++i) {
    const auto u = uniform2(seed, 3, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
    const auto w = uniform2(seed, 3, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
    test::set_agent(s, i, u[0] * m.box, u[1] * m.box, w[0] * m.box, m.speed, 0, 0);
  }
  return s;
}

// The repulsion of every listed pair added by hand in pair order (c = 1, R = 10), the pair
// members mapped to indices of `s` by `index` (null: they are indices already).
Vec3Array hand_scatter(const NeighborList& list, const AgentState& s, double box,
                       const int* index) {
  Vec3Array want;
  want.resize(s.position.size());
  const double half = box / 2;
  for (int q = 0; q < list.pair_count(); ++q) {
    const int pi = list.pair_i()[q], pj = list.pair_j()[q];
    const auto i = static_cast<std::size_t>(index ? index[pi] : pi);
    const auto j = static_cast<std::size_t>(index ? index[pj] : pj);
    const double dx = minimum_image(s.position.x[i] - s.position.x[j], box, half);
    const double dy = minimum_image(s.position.y[i] - s.position.y[j], box, half);
    const double dz = minimum_image(s.position.z[i] - s.position.z[j], box, half);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double f = r2 < 100 ? 1.0 / (r2 * std::sqrt(r2)) : 0.0;
    want.x[i] += f * dx;
    want.y[i] += f * dy;
    want.z[i] += f * dz;
    want.x[j] -= f * dx;
    want.y[j] -= f * dy;
    want.z[j] -= f * dz;
  }
  return want;
}

// 3000 agents at the paper's density: above kParallelAgents, where lists number slots.
ModelParams threaded_gas_model() {
  ModelParams m;
  m.agents = 3000;
  m.box = 50 * std::cbrt(m.agents / 200.0);
  return m;
}

// The slot-space list of `s` that the threaded force loop uses (skin 1).
NeighborList threaded_list(const ModelParams& m, const AgentState& s) {
  NeighborList list;
  list.configure(m.agents, m.box, m.cutoff, 1.0);
  list.build(s.position, true);
  return list;
}

// A slot-space list (N >= 2048) on agents not stored in slot order: the forces must be the
// bits of a plain serial scatter in pair order, by hand here.
TEST(NeighborList, SlotListOnUnsortedAgentsEqualsSerialScatterBitwise) {
  const ModelParams m = threaded_gas_model();
  AgentState s = random_gas(m, 5);
  NeighborList list = threaded_list(m, s);
  Vec3Array got;
  ForceScratch scratch;
  got.resize(m.agents);
  compute_accelerations(m, &list, s.position, s.velocity, s.heading, {}, got, scratch);
  ASSERT_TRUE(list.slots());  // the threaded list numbers slots: map them to agents
  const Vec3Array want = hand_scatter(list, s, m.box, list.order());
  EXPECT_EQ(got.x, want.x);
  EXPECT_EQ(got.y, want.y);
  EXPECT_EQ(got.z, want.z);
}

// The simulation stores large systems in slot order (relabel_agents_as_slots); the force loop
// then scatters on each thread over its own range of agents. On 1, 2 and 3 threads that must
// give the bits of a plain serial scatter in pair order.
TEST(NeighborList, RangeScatterOnSortedAgentsEqualsSerialScatterBitwise) {
  const ModelParams m = threaded_gas_model();
  AgentState s = random_gas(m, 7);
  NeighborList list = threaded_list(m, s);
  Vec3Array scratch_rows;
  s.position.gather(list.order(), scratch_rows);
  s.velocity.gather(list.order(), scratch_rows);
  s.heading.gather(list.order(), scratch_rows);
  list.relabel_agents_as_slots();
  ASSERT_TRUE(list.identity_order());
  const Vec3Array want = hand_scatter(list, s, m.box, nullptr);
  ForceScratch scratch;
  for (int threads : {1, 2, 3}) {
    omp_set_num_threads(threads);
    Vec3Array got;
    got.resize(m.agents);
    compute_accelerations(m, &list, s.position, s.velocity, s.heading, {}, got, scratch);
    EXPECT_EQ(got.x, want.x) << threads << " threads";
    EXPECT_EQ(got.y, want.y) << threads << " threads";
    EXPECT_EQ(got.z, want.z) << threads << " threads";
  }
  omp_set_num_threads(omp_get_num_procs());
}

TEST(NeighborList, FewCellsPerSideCountEachPairOnce) {
  for (double box : {25.0, 15.0, 32.0}) {
    NeighborList list;
    list.configure(2, box, 10, 1);
    AgentState s = test::empty_state(2);
    test::set_agent(s, 0, 1, 1, 1, 0, 0, 0);
    test::set_agent(s, 1, 3, 1, 1, 0, 0, 0);
    list.build(s.position, false);
    int found = 0;
    for (int k = 0; k < list.pair_count(); ++k)
      found += list.pair_i()[k] == 0 && list.pair_j()[k] == 1;
    EXPECT_EQ(list.pair_count(), 1);
    list.build(s.position, true);
    EXPECT_EQ(list.pair_count(), 1);
    EXPECT_EQ(found, 1) << "box " << box << " cells " << list.cells_per_side();
  }
}

// The order of each row is part of the results (it is the order of the force sums), so it is
// pinned down here, recomputed independently: the cells of the agent's 3 x 3 x 3 stencil in
// (dz, dy, dx) order, each cell once, and in each cell the later agents within reach in
// increasing index order.
TEST(NeighborList, RowsListPartnersInStencilThenIndexOrder) {
  const double box = 50, reach = 11;
  for (int n : {200, 1500}) {
    const double side_box = box * std::cbrt(n / 200.0);
    AgentState s = test::empty_state(n);
    for (int i = 0; i < n; ++i) {
      const auto u = uniform2(5, 1, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
      const auto w = uniform2(5, 1, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
      test::set_agent(s, i, u[0] * side_box, u[1] * side_box, w[0] * side_box, 0, 0, 0);
    }
    NeighborList list;
    list.configure(n, side_box, 10, 1);
    list.build(s.position, false);
    const int side = list.cells_per_side();
    auto coord = [&](double x) {
      return std::min(side - 1, static_cast<int>(x * side / side_box));
    };
    auto cell_of = [&](int i) {
      const auto k = static_cast<std::size_t>(i);
      return std::array<int, 3>{coord(s.position.x[k]), coord(s.position.y[k]),
                                coord(s.position.z[k])};
    };
    std::vector<int> want;
    for (int i = 0; i < n; ++i) {
      const auto c = cell_of(i);
      std::vector<std::array<int, 3>> seen;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const std::array<int, 3> o{(c[0] + dx + side) % side, (c[1] + dy + side) % side,
                                       (c[2] + dz + side) % side};
            if (std::find(seen.begin(), seen.end(), o) != seen.end()) continue;
            seen.push_back(o);
            for (int j = i + 1; j < n; ++j) {
              if (cell_of(j) != o) continue;
              const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
              const double half = side_box / 2;
              const double ex = minimum_image(s.position.x[a] - s.position.x[b], side_box, half);
              const double ey = minimum_image(s.position.y[a] - s.position.y[b], side_box, half);
              const double ez = minimum_image(s.position.z[a] - s.position.z[b], side_box, half);
              if (ex * ex + ey * ey + ez * ez < reach * reach) want.push_back(j);
            }
          }
      const std::vector<int> got(list.pair_j() + list.first_pair()[i],
                                 list.pair_j() + list.first_pair()[i + 1]);
      const std::vector<int> expected(want.begin(), want.end());
      ASSERT_EQ(got, expected) << "row of agent " << i << " of " << n;
      want.clear();
    }
  }
}

// The pairs by second member: every pair once, under its second member, in pair order,
// for lists in agent space and in slot space.
TEST(NeighborList, IncomingListsEachPairUnderItsSecondMemberInPairOrder) {
  const int n = 600;
  const double box = 50 * std::cbrt(n / 200.0);
  AgentState s = test::empty_state(n);
  for (int i = 0; i < n; ++i) {
    const auto u = uniform2(9, 1, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 0);
    const auto w = uniform2(9, 1, static_cast<std::uint32_t>(i), RandomPurpose::kPlacement, 1);
    test::set_agent(s, i, u[0] * box, u[1] * box, w[0] * box, 0, 0, 0);
  }
  for (bool threaded : {false, true}) {
    NeighborList list;
    list.configure(n, box, 10, 1);
    list.build(s.position, threaded);
    ASSERT_GT(list.pair_count(), n);
    EXPECT_EQ(list.first_incoming()[0], 0);
    EXPECT_EQ(list.first_incoming()[n], list.pair_count());
    for (int j = 0; j < n; ++j) {
      std::vector<int> want;
      for (int q = 0; q < list.pair_count(); ++q)
        if (list.pair_j()[q] == j) want.push_back(q);
      const std::vector<int> got(list.incoming() + list.first_incoming()[j],
                                 list.incoming() + list.first_incoming()[j + 1]);
      ASSERT_EQ(got, want) << "agent " << j << (threaded ? " (slots)" : "");
    }
  }
}

}  // namespace
}  // namespace floc
