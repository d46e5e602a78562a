// integrator.program = "fij-floc-2016": the authors' published update, where it differs from
// the model as written (params.h, Program).

#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>

#include "sim/simulation.h"
#include "sim_test_util.h"

namespace floc {
namespace {

SimConfig published(int agents, double box) {
  SimConfig c = test::config(agents, box, 0);
  c.integrator.program = Program::kFijFloc2016;
  c.integrator.dt = 0.01;
  return c;
}

// With no force at all (no repulsion, every agent at v0), the published step moves an agent
// dt/2 v to the midpoint and then dt v from there (1.5 dt of motion per dt of clock), and z
// by the midpoint's y-velocity.
TEST(PublishedProgram, TheSecondHalfStartsFromTheMidpointAndZMovesWithVy) {
  SimConfig c = published(2, 100);
  c.model.repulsion = 0;
  c.model.speed = 5;
  Simulation sim(c);
  AgentState s = test::empty_state(2);
  test::set_agent(s, 0, 10, 20, 30, 3, 4, 0);
  test::set_agent(s, 1, 50, 50, 50, 0, 3, 4);
  sim.set_state(s);
  ASSERT_TRUE(sim.advance(1).ok);
  const double h = 0.005, dt = 0.01;
  const AgentState& a = sim.state();
  EXPECT_EQ(a.position.x[0], (10 + h * 3) + dt * 3);
  EXPECT_EQ(a.position.y[0], (20 + h * 4) + dt * 4);
  EXPECT_EQ(a.position.z[0], (30 + h * 0) + dt * 4);  // z moved by v_y
  EXPECT_EQ(a.position.z[1], (50 + h * 4) + dt * 3);
  EXPECT_EQ(a.velocity.x[0], 3);
  EXPECT_EQ(a.velocity.z[1], 4);
  // The model as written: x' = x + dt v_m.
  c.integrator.program = Program::kModel;
  Simulation model(c);
  model.set_state(s);
  ASSERT_TRUE(model.advance(1).ok);
  EXPECT_EQ(model.state().position.x[0], 10 + dt * 3);
  EXPECT_EQ(model.state().position.z[0], 30);
}

// With a delay of d steps, the published program's history before the first step is zero:
// for d steps no force acts (the model as written sees the first force there instead).
TEST(PublishedProgram, TheDelayHistoryBeforeTheStartIsZero) {
  SimConfig c = published(2, 100);
  c.model.delay = 0.03;  // 3 steps
  c.model.speed = 5;
  Simulation sim(c);
  AgentState s = test::empty_state(2);
  test::set_agent(s, 0, 10, 10, 10, 1, 0, 0);  // slow: the self-propulsion pushes
  test::set_agent(s, 1, 11, 10, 10, 1, 0, 0);  // 1 m away: the repulsion pushes
  sim.set_state(s);
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(sim.advance(1).ok);
    EXPECT_EQ(sim.state().velocity.x[0], 1) << "step " << k + 1;
    EXPECT_EQ(sim.state().velocity.x[1], 1) << "step " << k + 1;
  }
  ASSERT_TRUE(sim.advance(1).ok);  // the first step's forces arrive
  EXPECT_NE(sim.state().velocity.x[0], 1);
  c.integrator.program = Program::kModel;
  Simulation model(c);
  model.set_state(s);
  ASSERT_TRUE(model.advance(1).ok);
  EXPECT_NE(model.state().velocity.x[0], 1);
}

TEST(PublishedProgram, IsTheMidpointMethodOnly) {
  SimConfig c = published(2, 100);
  c.integrator.method = Method::kEuler;
  EXPECT_THROW(validate(c), std::invalid_argument);
}

// The same bits on one and two threads, as every update.
TEST(PublishedProgram, GivesTheSameBitsOnAnyThreadCount) {
  SimConfig c = published(400, 30);
  c.model.cutoff = 5;
  c.model.delay = 0.02;
  c.model.noise = 20;
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    Simulation sim(c);
    EXPECT_TRUE(sim.advance(200).ok);
    return sim.state();
  };
  const AgentState one = run(1);
  test::expect_same_state(one, run(2));
}

}  // namespace
}  // namespace floc
