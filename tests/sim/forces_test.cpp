// Pair force: magnitude c/r^2, equal and opposite, zero at and beyond R, minimum image.

#include "sim/forces.h"

#include <gtest/gtest.h>

#include <vector>

#include "sim_test_util.h"

namespace floc {
namespace {

// Accelerations of two agents moving at exactly v0 along x, so self-propulsion is zero.
Vec3Array two_agent_accel(double box, double cutoff, std::array<double, 3> a,
                          std::array<double, 3> b, double repulsion = 1) {
  ModelParams m;
  m.box = box;
  m.cutoff = cutoff;
  m.repulsion = repulsion;
  m.agents = 2;
  AgentState s = test::empty_state(2);
  test::set_agent(s, 0, a[0], a[1], a[2], m.speed, 0, 0);
  test::set_agent(s, 1, b[0], b[1], b[2], m.speed, 0, 0);
  NeighborList list;
  if (cutoff > 0) {
    list.configure(2, box, cutoff, 1.0);
    list.build(s.position, false);
  }
  Vec3Array out;
  ForceScratch scratch;
  out.resize(2);
  compute_accelerations(m, cutoff > 0 ? &list : nullptr, s.position, s.velocity, s.heading, {}, out,
                        scratch);
  return out;
}

TEST(PairForce, MagnitudeIsCOverRSquaredAndOppositeEqual) {
  for (double r : {0.5, 1.0, 2.0, 7.5, 9.99}) {
    const auto a = two_agent_accel(50, 10, {20, 20, 20}, {20 + r, 20, 20}, 2.0);
    EXPECT_NEAR(a.x[0], -2.0 / (r * r), 1e-12 / (r * r)) << "r = " << r;  // pushed away
    EXPECT_NEAR(a.x[1], 2.0 / (r * r), 1e-12 / (r * r));
    EXPECT_EQ(a.x[0], -a.x[1]);
    EXPECT_EQ(a.y[0], 0);
    EXPECT_EQ(a.z[1], 0);
  }
}

TEST(PairForce, DirectionIsRadial) {
  const auto a = two_agent_accel(50, 10, {20, 20, 20}, {21, 22, 22});  // r = 3
  EXPECT_NEAR(a.x[0], -1.0 / 9 * (1.0 / 3), 1e-14);
  EXPECT_NEAR(a.y[0], -1.0 / 9 * (2.0 / 3), 1e-14);
  EXPECT_NEAR(a.z[0], -1.0 / 9 * (2.0 / 3), 1e-14);
}

TEST(PairForce, ZeroAtAndBeyondCutoff) {
  for (double r : {10.0, 10.5, 14.0, 24.0}) {
    const auto a = two_agent_accel(50, 10, {10, 10, 10}, {10 + r, 10, 10});
    EXPECT_EQ(a.x[0], 0.0) << "r = " << r;
    EXPECT_EQ(a.x[1], 0.0);
  }
  const auto just_inside = two_agent_accel(50, 10, {10, 10, 10}, {19.999, 10, 10});
  EXPECT_LT(just_inside.x[0], 0.0);
}

TEST(PairForce, MinimumImageAcrossFaceEdgeAndCorner) {
  const double L = 50;
  // Face: x = 1 and x = 49 are 2 apart through x = 0; agent 0 is pushed towards +x.
  auto a = two_agent_accel(L, 10, {1, 25, 25}, {49, 25, 25});
  EXPECT_NEAR(a.x[0], 1.0 / 4, 1e-13);
  EXPECT_NEAR(a.x[1], -1.0 / 4, 1e-13);
  // Edge: across x and y.
  a = two_agent_accel(L, 10, {1, 1, 25}, {49, 49, 25});
  const double r_edge = std::sqrt(8.0), f_edge = 1.0 / 8;
  EXPECT_NEAR(a.x[0], f_edge * 2 / r_edge, 1e-13);
  EXPECT_NEAR(a.y[0], f_edge * 2 / r_edge, 1e-13);
  EXPECT_NEAR(a.z[0], 0.0, 1e-15);
  // Corner: across all three.
  a = two_agent_accel(L, 10, {0.5, 49.5, 0.5}, {49.5, 0.5, 49.5});
  const double r_corner = std::sqrt(3.0), f_corner = 1.0 / 3;
  EXPECT_NEAR(a.x[0], f_corner * 1 / r_corner, 1e-13);
  EXPECT_NEAR(a.y[0], -f_corner * 1 / r_corner, 1e-13);
  EXPECT_NEAR(a.z[0], f_corner * 1 / r_corner, 1e-13);
  // No cutoff uses the nearest image too.
  a = two_agent_accel(L, 0, {1, 25, 25}, {49, 25, 25});
  EXPECT_NEAR(a.x[0], 1.0 / 4, 1e-13);
}

TEST(SelfPropulsion, RelaxesSpeedAlongHeading) {
  ModelParams m;
  m.agents = 1;
  m.speed = 5;
  m.relaxation_time = 2;
  AgentState s = test::empty_state(1);
  test::set_agent(s, 0, 1, 1, 1, 0, 1.2, 1.6);  // |v| = 2
  Vec3Array out;
  ForceScratch scratch;
  out.resize(1);
  compute_accelerations(m, nullptr, s.position, s.velocity, s.heading, {}, out, scratch);
  // (v0 - |v|) / tau = 1.5 along (0, 0.6, 0.8)
  EXPECT_NEAR(out.x[0], 0.0, 1e-15);
  EXPECT_NEAR(out.y[0], 0.9, 1e-14);
  EXPECT_NEAR(out.z[0], 1.2, 1e-14);
}

TEST(SelfPropulsion, ZeroSpeedKeepsPreviousHeading) {
  ModelParams m;
  m.agents = 1;
  AgentState s = test::empty_state(1);
  s.heading.x[0] = 0;
  s.heading.z[0] = 1;
  Vec3Array out;
  ForceScratch scratch;
  out.resize(1);
  compute_accelerations(m, nullptr, s.position, s.velocity, s.heading, {}, out, scratch);
  EXPECT_EQ(out.x[0], 0.0);
  EXPECT_EQ(out.z[0], m.speed / m.relaxation_time);
  EXPECT_TRUE(std::isfinite(out.y[0]));
}

TEST(Noise, DrawIsKeyedByAgentIdNotStorageIndex) {
  // Large systems are stored in cell order with NoiseDraw::ids naming each stored agent: a
  // stored permutation of the agents must receive exactly the permuted kicks.
  const int n = 64;
  ModelParams m;
  m.agents = n;
  m.repulsion = 0;  // noise and self-propulsion only
  m.noise = 3;
  AgentState s = test::empty_state(n);
  for (int i = 0; i < n; ++i) test::set_agent(s, i, i * 0.5, 1, 2, m.speed, 0.1 * i, 0);
  NoiseDraw draw{2.5, 99, 17, RandomPurpose::kNoiseFull};
  Vec3Array plain, scratch_rows;
  ForceScratch scratch;
  plain.resize(n);
  compute_accelerations(m, nullptr, s.position, s.velocity, s.heading, draw, plain, scratch);
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
    order[static_cast<std::size_t>(k)] = (k * 37 + 5) % n;  // 37 coprime to 64
  AgentState p = s;
  p.position.gather(order.data(), scratch_rows);
  p.velocity.gather(order.data(), scratch_rows);
  p.heading.gather(order.data(), scratch_rows);
  draw.ids = order.data();
  Vec3Array permuted;
  permuted.resize(n);
  compute_accelerations(m, nullptr, p.position, p.velocity, p.heading, draw, permuted, scratch);
  for (int k = 0; k < n; ++k) {
    const auto a = static_cast<std::size_t>(order[static_cast<std::size_t>(k)]);
    const auto kk = static_cast<std::size_t>(k);
    EXPECT_EQ(permuted.x[kk], plain.x[a]) << k;
    EXPECT_EQ(permuted.y[kk], plain.y[a]) << k;
    EXPECT_EQ(permuted.z[kk], plain.z[a]) << k;
  }
}

}  // namespace
}  // namespace floc
