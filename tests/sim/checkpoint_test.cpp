// Simulation::save_state / restore_state: a restored simulation continues bit for bit as
// the one it was saved from (agents sorted by cell, threads, delays, noise, equilibration).

#include <gtest/gtest.h>
#include <omp.h>

#include "sim/simulation.h"
#include "sim_test_util.h"

namespace floc {
namespace {

// Runs `before` steps, saves, then runs `after` more in the original and in a restored copy.
void continue_after_restore(const SimConfig& config, std::int64_t before, std::int64_t after,
                            int threads) {
  omp_set_num_threads(threads);
  Simulation a(config);
  ASSERT_TRUE(a.advance(before).ok);
  const std::string saved = a.save_state();
  Simulation b(config);
  b.restore_state(saved);
  EXPECT_EQ(b.step(), a.step());
  test::expect_same_state(a.state(), b.state());
  ASSERT_TRUE(a.advance(after).ok);
  ASSERT_TRUE(b.advance(after).ok);
  test::expect_same_state(a.state(), b.state());
  EXPECT_EQ(a.efficiency().value, b.efficiency().value);
  EXPECT_EQ(a.save_state(), b.save_state());
}

TEST(Checkpoint, RestoredSimulationContinuesBitForBit) {
  SimConfig c = test::config(200, 50, 10);
  c.model.noise = 30;
  c.model.delay = 0.01;  // ten steps of history
  c.integrator.dt = 1e-3;
  continue_after_restore(c, 737, 1500, 1);
  c.integrator.method = Method::kEuler;
  continue_after_restore(c, 313, 800, 1);
}

TEST(Checkpoint, SortedAgentsOnTwoThreadsContinueBitForBit) {
  SimConfig c = test::config(3000, 50 * std::cbrt(15.0), 10);  // the paper's density
  c.model.noise = 20;
  c.integrator.dt = 5e-3;
  continue_after_restore(c, 177, 300, 2);
  // Saved on two threads, continued on one: the same bits.
  omp_set_num_threads(2);
  Simulation a(c);
  ASSERT_TRUE(a.advance(150).ok);
  const std::string saved = a.save_state();
  ASSERT_TRUE(a.advance(150).ok);
  omp_set_num_threads(1);
  Simulation b(c);
  b.restore_state(saved);
  ASSERT_TRUE(b.advance(150).ok);
  test::expect_same_state(a.state(), b.state());
}

TEST(Checkpoint, EquilibrationGoesOnFromTheSavedStep) {
  omp_set_num_threads(1);
  // N = 200: a look for a stop every 2e7 / 200 = 100000 steps, two in 200000.
  SimConfig c = test::config(200, 60, 10);
  c.start.state = StartState::kOrdered;
  c.start.equilibration = 2000;  // 200000 steps
  c.integrator.dt = 1e-2;
  Simulation whole(c);
  ASSERT_TRUE(whole.equilibrate().ok);
  ASSERT_EQ(whole.step(), 0);
  Simulation part(c);
  const StepStatus stopped = part.equilibrate([](double) { return false; });
  ASSERT_TRUE(stopped.stopped);
  ASSERT_EQ(part.step(), -100000);
  Simulation resumed(c);
  resumed.restore_state(part.save_state());
  ASSERT_TRUE(resumed.equilibrate().ok);
  EXPECT_EQ(resumed.step(), 0);
  test::expect_same_state(whole.state(), resumed.state());
}

TEST(Checkpoint, MismatchedConfigIsRefused) {
  SimConfig c = test::config(50, 30, 10);
  Simulation a(c);
  a.advance(3);
  c.model.agents = 51;
  Simulation b(c);
  EXPECT_THROW(b.restore_state(a.save_state()), std::invalid_argument);
  EXPECT_THROW(b.restore_state(a.save_state().substr(0, 100)), std::invalid_argument);
}

}  // namespace
}  // namespace floc
