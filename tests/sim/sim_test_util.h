#pragma once
// Small helpers shared by the simulation tests.

#include <gtest/gtest.h>

#include <cmath>

#include "sim/simulation.h"

namespace floc::test {

/// Two states the same bit for bit: positions, velocities and headings.
inline void expect_same_state(const AgentState& a, const AgentState& b) {
  for (auto [u, v] : {std::pair{&a.position, &b.position}, std::pair{&a.velocity, &b.velocity},
                      std::pair{&a.heading, &b.heading}}) {
    EXPECT_EQ(u->x, v->x);
    EXPECT_EQ(u->y, v->y);
    EXPECT_EQ(u->z, v->z);
  }
}

/// A config with no noise and the given geometry.
inline SimConfig config(int agents, double box, double cutoff) {
  SimConfig c;
  c.model.agents = agents;
  c.model.box = box;
  c.model.cutoff = cutoff;
  c.start.min_distance = 0;
  return c;
}

/// A state of `n` agents, all at rest at the origin, heading +x.
inline AgentState empty_state(int n) {
  AgentState s;
  s.position.resize(n);
  s.velocity.resize(n);
  s.heading.resize(n);
  for (int i = 0; i < n; ++i) s.heading.x[static_cast<std::size_t>(i)] = 1;
  return s;
}

inline void set_agent(AgentState& s, int i, double x, double y, double z, double vx, double vy,
                      double vz) {
  const auto k = static_cast<std::size_t>(i);
  s.position.x[k] = x;
  s.position.y[k] = y;
  s.position.z[k] = z;
  s.velocity.x[k] = vx;
  s.velocity.y[k] = vy;
  s.velocity.z[k] = vz;
  const double v = std::sqrt(vx * vx + vy * vy + vz * vz);
  if (v > 0) {
    s.heading.x[k] = vx / v;
    s.heading.y[k] = vy / v;
    s.heading.z[k] = vz / v;
  }
}

/// Relative closeness with an absolute floor.
inline bool near(double a, double b, double rel, double abs_floor = 1e-300) {
  return std::abs(a - b) <= std::max(abs_floor, rel * std::max(std::abs(a), std::abs(b)));
}

}  // namespace floc::test
