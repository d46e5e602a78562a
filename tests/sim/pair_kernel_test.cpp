// The packed pair loop (eight pairs at a time with AVX-512) gives the bits of the plain
// one-pair-at-a-time loop it replaces: pair order, minimum image, zero beyond R, reactions
// past `limit` dropped, any number of pairs (vector body and scalar tail), several blocks,
// sums gathered from the stored forces or reactions scattered.

#include "sim/pair_kernel.h"

#include "sim/neighbor_list.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

namespace floc {
namespace {

struct Pairs {
  std::vector<int> first, pi, pj;
  std::vector<int> first_incoming, incoming;  // by second member, in pair order
};

// The pairs by second member (NeighborList's first_incoming and incoming), the slow way.
void add_incoming(int n, Pairs& l) {
  l.first_incoming.assign(1, 0);
  l.incoming.clear();
  for (int j = 0; j < n; ++j) {
    for (std::size_t q = 0; q < l.pj.size(); ++q)
      if (l.pj[q] == j) l.incoming.push_back(static_cast<int>(q));
    l.first_incoming.push_back(static_cast<int>(l.incoming.size()));
  }
}

ListedPairs listed_pairs(const Pairs& l, const PairLaw& law, bool gathered) {
  ListedPairs listed;
  listed.first = l.first.data();
  listed.pi = l.pi.data();
  listed.pj = l.pj.data();
  if (gathered) {
    listed.first_incoming = l.first_incoming.data();
    listed.incoming = l.incoming.data();
  }
  listed.law = law;
  listed.agents = static_cast<int>(l.first.size()) - 1;
  return listed;
}

// Every pair i < j closer than `reach` (minimum image), grouped by i, j in a shuffled order
// within each row (the kernel must not care how a row is ordered, only follow it).
Pairs all_pairs_within(const Vec3Array& p, double box, double reach, std::mt19937& rng) {
  Pairs out;
  const int n = p.size();
  const double half = box / 2;
  out.first.push_back(0);
  for (int i = 0; i < n; ++i) {
    std::vector<int> row;
    for (int j = i + 1; j < n; ++j) {
      const auto a = static_cast<std::size_t>(i), b = static_cast<std::size_t>(j);
      const double dx = minimum_image(p.x[a] - p.x[b], box, half);
      const double dy = minimum_image(p.y[a] - p.y[b], box, half);
      const double dz = minimum_image(p.z[a] - p.z[b], box, half);
      if (dx * dx + dy * dy + dz * dz < reach * reach) row.push_back(j);
    }
    std::shuffle(row.begin(), row.end(), rng);
    for (int j : row) {
      out.pi.push_back(i);
      out.pj.push_back(j);
    }
    out.first.push_back(static_cast<int>(out.pi.size()));
  }
  return out;
}

// The reference: for each pair in order, f = c r / |r|^3 inside R (0 beyond), added to the
// first member and subtracted from the second when it is below `limit`.
void reference(const Pairs& l, int a0, int a1, int limit, const Vec3Array& p, double box,
               double cutoff2, double strength, Vec3Array& out) {
  const double half = box / 2;
  for (int q = l.first[static_cast<std::size_t>(a0)]; q < l.first[static_cast<std::size_t>(a1)];
       ++q) {
    const auto i = static_cast<std::size_t>(l.pi[static_cast<std::size_t>(q)]);
    const auto j = static_cast<std::size_t>(l.pj[static_cast<std::size_t>(q)]);
    const double dx = minimum_image(p.x[i] - p.x[j], box, half);
    const double dy = minimum_image(p.y[i] - p.y[j], box, half);
    const double dz = minimum_image(p.z[i] - p.z[j], box, half);
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double f = r2 < cutoff2 ? strength / (r2 * std::sqrt(r2)) : 0.0;
    out.x[i] += f * dx;
    out.y[i] += f * dy;
    out.z[i] += f * dz;
    if (static_cast<int>(j) < limit) {
      out.x[j] -= f * dx;
      out.y[j] -= f * dy;
      out.z[j] -= f * dz;
    }
  }
}

// n agents uniformly in the box, and sums to start from (so that order matters).
void random_agents(int n, double box, std::mt19937& rng, Vec3Array& p, Vec3Array& start) {
  std::uniform_real_distribution<double> u(0, box), a(-3, 3);
  p.resize(n);
  start.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    p.x[k] = u(rng);
    p.y[k] = u(rng);
    p.z[k] = u(rng);
    start.x[k] = a(rng);
    start.y[k] = a(rng);
    start.z[k] = a(rng);
  }
}

bool same_bits(const AlignedDoubles& a, const AlignedDoubles& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(PairKernel, EqualsOnePairAtATimeBitwise) {
  std::mt19937 rng(7);
  for (int n : {2, 9, 200, 700}) {  // 700: three blocks of agents
    const double box = 50 * std::cbrt(n / 200.0), cutoff = 10, reach = 11;
    Vec3Array p, start;
    random_agents(n, box, rng, p, start);
    if (n == 2) {  // one pair across a face, one pair: the scalar tail alone
      p.x[0] = 0.5;
      p.x[1] = box - 0.5;
      p.y[1] = p.y[0];
      p.z[1] = p.z[0];
    }
    Pairs l = all_pairs_within(p, box, reach, rng);
    add_incoming(n, l);
    // The whole range, then one thread's share (reactions on agents past it dropped); the
    // whole range both with reactions scattered and with sums gathered.
    ASSERT_LE(l.pi.size(), static_cast<std::size_t>(kGatheredPairs));
    for (int limit : {n, n / 2 + 1})
      for (bool gathered : {false, true}) {
        if (gathered && limit != n) continue;
        const ListedPairs listed = listed_pairs(l, {box, cutoff * cutoff, 1.7}, gathered);
        const int a1 = limit;
        Vec3Array want = start, got = start;
        reference(l, 0, a1, limit, p, box, cutoff * cutoff, 1.7, want);
        Packed3 packed_position, packed_sum, force;
        packed_position.reserve_slots(n + 8);  // and 8 sink slots
        packed_sum.reserve_slots(n + 8);
        add_listed_pair_forces(listed, 0, a1, limit, n, 0, p, got, packed_position, packed_sum,
                               force);
        SCOPED_TRACE("n = " + std::to_string(n) + ", limit = " + std::to_string(limit) +
                     ", pairs = " + std::to_string(l.pi.size()) +
                     (gathered ? ", gathered" : ", scattered"));
        EXPECT_TRUE(same_bits(want.x, got.x));
        EXPECT_TRUE(same_bits(want.y, got.y));
        EXPECT_TRUE(same_bits(want.z, got.z));
        // A pair across the face pushes its members apart through it.
        if (n == 2) {
          EXPECT_GT(got.x[0] - start.x[0], 0.0);
        }
      }
  }
}

// A range of more than 20000 agents takes the masked path for each agent's own pairs (rows
// too many for the branch predictor), and agents packed ahead of the window (wrap_from):
// the same bits. The list comes from NeighborList here (all pairs would be too slow).
TEST(PairKernel, ManyRowsEqualOnePairAtATimeBitwise) {
  const int n = 24000;
  const double box = 50 * std::cbrt(n / 200.0), cutoff = 10;
  std::mt19937 rng(11);
  Vec3Array p, start;
  random_agents(n, box, rng, p, start);
  NeighborList list;
  list.configure(n, box, cutoff, 1);
  list.build(p, false);
  Pairs l;
  l.first.assign(list.first_pair(), list.first_pair() + n + 1);
  l.pi.assign(list.pair_i(), list.pair_i() + list.pair_count());
  l.pj.assign(list.pair_j(), list.pair_j() + list.pair_count());
  Vec3Array want = start, got = start;
  reference(l, 0, n, n, p, box, cutoff * cutoff, 1.0, want);
  // Pairs by second member given, but too many to gather: the blocks all the same.
  l.first_incoming.assign(list.first_incoming(), list.first_incoming() + n + 1);
  l.incoming.assign(list.incoming(), list.incoming() + list.pair_count());
  ASSERT_GT(list.pair_count(), kGatheredPairs);
  ListedPairs listed = listed_pairs(l, {box, cutoff * cutoff, 1.0}, true);
  listed.wrap_from = n / 2;  // the second half packed first: the sums must not change
  Packed3 packed_position, packed_sum, force;
  packed_position.reserve_slots(n + 8);
  packed_sum.reserve_slots(n + 8);
  add_listed_pair_forces(listed, 0, n, n, n, 0, p, got, packed_position, packed_sum, force);
  EXPECT_TRUE(same_bits(want.x, got.x));
  EXPECT_TRUE(same_bits(want.y, got.y));
  EXPECT_TRUE(same_bits(want.z, got.z));
}

}  // namespace
}  // namespace floc
