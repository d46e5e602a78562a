// Simulation::set_model: the model changed between steps (scene events, `floc serve`).

#include <gtest/gtest.h>

#include <stdexcept>

#include "sim/delay_history.h"
#include "sim/simulation.h"
#include "sim_test_util.h"

namespace floc {
namespace {

SimConfig noisy_delayed() {
  SimConfig c = test::config(120, 30, 8);
  c.model.noise = 20;
  c.model.delay = 0.01;
  return c;
}

TEST(SetModel, TheSameValuesChangeNothing) {
  const SimConfig c = noisy_delayed();
  Simulation a(c), b(c);
  ASSERT_TRUE(a.advance(600).ok);
  ASSERT_TRUE(b.advance(300).ok);
  b.set_model(c.model);
  ASSERT_TRUE(b.advance(300).ok);
  test::expect_same_state(a.state(), b.state());
}

TEST(SetModel, NoiseTakesEffectOnceTheDelayHasPassed) {
  SimConfig c = noisy_delayed();
  Simulation quiet(c), loud(c);
  ASSERT_TRUE(quiet.advance(200).ok);
  ASSERT_TRUE(loud.advance(200).ok);
  ModelParams m = c.model;
  m.noise = 400;
  loud.set_model(m);
  EXPECT_EQ(loud.config().model.noise, 400);
  test::expect_same_state(quiet.state(), loud.state());  // the state itself is not touched
  // The noise is part of the force, which acts 10 steps (model.delay) after it is drawn.
  ASSERT_TRUE(quiet.advance(10).ok);
  ASSERT_TRUE(loud.advance(10).ok);
  test::expect_same_state(quiet.state(), loud.state());
  ASSERT_TRUE(quiet.advance(1).ok);
  ASSERT_TRUE(loud.advance(1).ok);
  EXPECT_NE(quiet.state().velocity.x, loud.state().velocity.x);
}

TEST(SetModel, ANewCutoffIsAsIfTheRunStartedFromThisStateWithIt) {
  for (double cutoff : {0.0, 5.0, 14.0}) {
    const SimConfig c = test::config(150, 30, 8);
    Simulation a(c);
    ASSERT_TRUE(a.advance(300).ok);
    SimConfig with = c;
    with.model.cutoff = cutoff;
    Simulation fresh(with);
    fresh.set_state(a.state());
    a.set_model(with.model);
    ASSERT_TRUE(a.advance(300).ok);
    ASSERT_TRUE(fresh.advance(300).ok);
    test::expect_same_state(a.state(), fresh.state());
  }
}

TEST(SetModel, RefusesAnotherAgentCountOrBoxAndBadValuesAndKeepsTheModel) {
  const SimConfig c = noisy_delayed();
  Simulation sim(c);
  ModelParams m = c.model;
  m.agents = 121;
  EXPECT_THROW(sim.set_model(m), std::invalid_argument);
  m = c.model;
  m.box = 31;
  EXPECT_THROW(sim.set_model(m), std::invalid_argument);
  m = c.model;
  m.noise = -1;
  EXPECT_THROW(sim.set_model(m), std::invalid_argument);
  m = c.model;
  m.delay = 0.0105;  // not a whole number of steps
  EXPECT_THROW(sim.set_model(m), std::invalid_argument);
  EXPECT_EQ(sim.config().model.noise, 20);
  EXPECT_EQ(sim.config().model.delay, 0.01);
}

// A ring of one agent whose evaluation q holds the value q.
double value_of(const Vec3Array& v) {
  return v.x[0];
}

TEST(SetModel, ALongerDelaySeesTheOldestForceHeldAShorterOneKeepsTheNewest) {
  DelayHistory h;
  h.reset(2, 1);
  long count = 0;
  auto evaluate = [&] {
    h.write_slot(count).x[0] = static_cast<double>(count);
    if (count == 0) h.fill_from_first();
    const double seen = value_of(h.delayed(count));
    ++count;
    return seen;
  };
  for (int k = 0; k < 5; ++k) evaluate();  // counts 0..4; the ring holds 2, 3, 4
  h.resize(4, count);                      // reaches back to count 1, which is gone
  EXPECT_EQ(evaluate(), 2);                // count 5 sees count 1 -> the oldest held, 2
  EXPECT_EQ(evaluate(), 2);                // count 6 sees count 2
  EXPECT_EQ(evaluate(), 3);
  EXPECT_EQ(evaluate(), 4);
  h.resize(1, count);  // count 9 sees count 8
  EXPECT_EQ(evaluate(), 8);
  EXPECT_EQ(evaluate(), 9);
  h.resize(0, count);
  EXPECT_EQ(evaluate(), 11);  // no delay: its own value
}

TEST(SetModel, ADelayChangeBeforeTheFirstStepIsAFreshRing) {
  SimConfig c = noisy_delayed();
  SimConfig longer = c;
  longer.model.delay = 0.02;
  Simulation a(c), b(longer);
  a.set_model(longer.model);
  ASSERT_TRUE(a.advance(200).ok);
  ASSERT_TRUE(b.advance(200).ok);
  test::expect_same_state(a.state(), b.state());
}

TEST(SetModel, ARestoredSimulationWithTheChangedModelGoesOnBitForBit) {
  const SimConfig c = noisy_delayed();
  Simulation a(c);
  ASSERT_TRUE(a.advance(200).ok);
  ModelParams m = c.model;
  m.delay = 0.03;
  m.noise = 5;
  a.set_model(m);
  ASSERT_TRUE(a.advance(100).ok);
  const std::string saved = a.save_state();
  Simulation b(c);
  b.set_model(m);
  b.restore_state(saved);
  ASSERT_TRUE(a.advance(200).ok);
  ASSERT_TRUE(b.advance(200).ok);
  test::expect_same_state(a.state(), b.state());
}

}  // namespace
}  // namespace floc
