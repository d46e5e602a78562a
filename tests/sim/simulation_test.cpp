// The integrators and the model against independent expectations.

#include "sim/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim_test_util.h"

namespace floc {
namespace {

using test::config;
using test::empty_state;
using test::set_agent;

double speed_of(const AgentState& s, int i) {
  const auto k = static_cast<std::size_t>(i);
  return std::sqrt(s.velocity.x[k] * s.velocity.x[k] + s.velocity.y[k] * s.velocity.y[k] +
                   s.velocity.z[k] * s.velocity.z[k]);
}

TEST(Relaxation, OneAgentFollowsExponentialAndKeepsHeading) {
  SimConfig c = config(1, 50, 10);
  c.model.speed = 5;
  c.model.relaxation_time = 1;
  Simulation sim(c);
  AgentState s = empty_state(1);
  set_agent(s, 0, 10, 10, 10, 0.8, 0.0, 0.6);  // |v| = 1
  sim.set_state(s);
  for (int k = 1; k <= 4; ++k) {
    ASSERT_TRUE(sim.advance(500).ok);
    const double t = sim.time();
    const double expected = 5 + (1 - 5) * std::exp(-t / 1.0);
    EXPECT_NEAR(speed_of(sim.state(), 0), expected, 1e-6) << "t = " << t;
    const double v = speed_of(sim.state(), 0);
    EXPECT_NEAR(sim.state().velocity.x[0] / v, 0.8, 1e-13);
    EXPECT_NEAR(sim.state().velocity.y[0] / v, 0.0, 1e-13);
    EXPECT_NEAR(sim.state().velocity.z[0] / v, 0.6, 1e-13);
  }
}

TEST(Relaxation, SpeedThroughZeroStaysFinite) {
  // An agent at rest: the heading is undefined, the previous one is kept.
  SimConfig c = config(1, 50, 10);
  Simulation sim(c);
  AgentState s = empty_state(1);
  set_agent(s, 0, 10, 10, 10, 0, 0, 0);
  s.heading.x[0] = 0;
  s.heading.y[0] = 1;
  sim.set_state(s);
  ASSERT_TRUE(sim.advance(10).ok);
  EXPECT_TRUE(std::isfinite(sim.state().velocity.x[0]));
  EXPECT_EQ(sim.state().velocity.x[0], 0.0);
  EXPECT_GT(sim.state().velocity.y[0], 0.0);
}

TEST(NonFinite, StopsWithTimeAndAgents) {
  SimConfig c = config(5, 50, 10);
  Simulation sim(c);
  AgentState s = sim.state();
  s.velocity.x[3] = std::numeric_limits<double>::quiet_NaN();
  sim.set_state(s);
  const StepStatus st = sim.advance(100);
  ASSERT_FALSE(st.ok);
  ASSERT_EQ(st.bad_agents.size(), 1u);
  EXPECT_EQ(st.bad_agents[0], 3);
  EXPECT_EQ(st.step, 1);
  EXPECT_NE(st.message().find("non-finite state at t = 0.001 s"), std::string::npos)
      << st.message();
  EXPECT_NE(st.message().find("agent 3"), std::string::npos) << st.message();
}

// Two agents on a smooth, interacting path; returns the state at t_end.
AgentState two_body(Method method, double dt, double t_end, double tau = 1) {
  SimConfig c = config(2, 1000, 0);
  c.integrator.method = method;
  c.integrator.dt = dt;
  c.model.speed = 1;
  c.model.relaxation_time = tau;
  Simulation sim(c);
  AgentState s = empty_state(2);
  set_agent(s, 0, 500, 500, 500, 1, 0.2, 0);
  set_agent(s, 1, 503, 500.5, 500, -1, 0, 0.1);
  sim.set_state(s);
  EXPECT_TRUE(sim.advance(std::llround(t_end / dt)).ok);
  return sim.state();
}

double distance(const AgentState& a, const AgentState& b) {
  double d = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    d = std::max({d, std::abs(a.position.x[i] - b.position.x[i]),
                  std::abs(a.position.y[i] - b.position.y[i]),
                  std::abs(a.velocity.x[i] - b.velocity.x[i]),
                  std::abs(a.velocity.y[i] - b.velocity.y[i])});
  }
  return d;
}

TEST(Integrator, MidpointIsSecondOrderEulerFirst) {
  const double t_end = 2.0;
  for (Method m : {Method::kMidpoint, Method::kEuler}) {
    const AgentState reference = two_body(m, 1e-5, t_end);
    const double e1 = distance(two_body(m, 4e-3, t_end), reference);
    const double e2 = distance(two_body(m, 2e-3, t_end), reference);
    const double e3 = distance(two_body(m, 1e-3, t_end), reference);
    const double ratio_a = e1 / e2, ratio_b = e2 / e3;
    if (m == Method::kMidpoint) {
      EXPECT_NEAR(ratio_a, 4.0, 0.6) << e1 << " " << e2;
      EXPECT_NEAR(ratio_b, 4.0, 0.6) << e2 << " " << e3;
    } else {
      EXPECT_NEAR(ratio_a, 2.0, 0.3) << e1 << " " << e2;
      EXPECT_NEAR(ratio_b, 2.0, 0.3) << e2 << " " << e3;
    }
  }
}

// Without self-propulsion two agents conserve momentum exactly and energy to O(dt^2).
struct Conserved {
  double momentum_error, energy_error;
};
Conserved conservation(double dt) {
  SimConfig c = config(2, 100, 10);
  c.model.relaxation_time = 1e300;  // self-propulsion off
  c.integrator.dt = dt;
  Simulation sim(c);
  AgentState s = empty_state(2);
  set_agent(s, 0, 48, 50, 50, 1, 0.05, 0);
  set_agent(s, 1, 52, 50.3, 50, -1, -0.05, 0);
  sim.set_state(s);
  auto energy = [&](const AgentState& st) {
    const double dx = st.position.x[0] - st.position.x[1], dy = st.position.y[0] - st.position.y[1],
                 dz = st.position.z[0] - st.position.z[1];
    const double r = std::sqrt(dx * dx + dy * dy + dz * dz);
    EXPECT_LT(r, 10.0);
    return 0.5 * (speed_of(st, 0) * speed_of(st, 0) + speed_of(st, 1) * speed_of(st, 1)) + 1.0 / r -
           1.0 / 10.0;
  };
  const double e0 = energy(sim.state());
  EXPECT_TRUE(sim.advance(std::llround(3.0 / dt)).ok);
  const AgentState& st = sim.state();
  Conserved out;
  out.momentum_error = std::abs(st.velocity.x[0] + st.velocity.x[1]) +
                       std::abs(st.velocity.y[0] + st.velocity.y[1]) +
                       std::abs(st.velocity.z[0] + st.velocity.z[1]);
  out.energy_error = std::abs(energy(st) - e0);
  return out;
}

TEST(Conservation, MomentumExactEnergySecondOrder) {
  const Conserved a = conservation(2e-3), b = conservation(1e-3);
  EXPECT_LT(a.momentum_error, 1e-12);
  EXPECT_LT(b.momentum_error, 1e-12);
  EXPECT_LT(b.energy_error, 1e-4);
  EXPECT_NEAR(a.energy_error / b.energy_error, 4.0, 1.0) << a.energy_error << " " << b.energy_error;
}

// The delayed midpoint scheme for one agent moving along x, written out by hand:
//   a0_n = f(v_n), v_m = v_n + dt/2 a0_{n-k}, a1_n = f(v_m), v_{n+1} = v_n + dt a1_{n-k},
// with a_{n-k} = a_0 while n < k (the history holds the first evaluation).
std::vector<double> hand_delayed_speeds(int k, int steps, double dt, double v_start) {
  auto f = [](double v) { return (5.0 - std::abs(v)) / 1.0 * (v >= 0 ? 1 : -1); };
  std::vector<double> v{v_start}, a0, a1;
  for (int n = 0; n < steps; ++n) {
    a0.push_back(f(v[static_cast<std::size_t>(n)]));
    const double a0d = a0[static_cast<std::size_t>(std::max(0, n - k))];
    const double vm = v[static_cast<std::size_t>(n)] + dt / 2 * a0d;
    a1.push_back(f(vm));
    const double a1d = a1[static_cast<std::size_t>(std::max(0, n - k))];
    v.push_back(v[static_cast<std::size_t>(n)] + dt * a1d);
  }
  return v;
}

TEST(Delay, MatchesHandComputationAndZeroIsNoDelay) {
  const double dt = 0.01;
  for (int k : {0, 1, 3, 5}) {
    SimConfig c = config(1, 50, 10);
    c.integrator.dt = dt;
    c.model.delay = k * dt;
    Simulation sim(c);
    AgentState s = empty_state(1);
    set_agent(s, 0, 10, 10, 10, 1.0, 0, 0);
    sim.set_state(s);
    const auto want = hand_delayed_speeds(k, 12, dt, 1.0);
    for (int n = 1; n <= 12; ++n) {
      ASSERT_TRUE(sim.advance(1).ok);
      EXPECT_NEAR(sim.state().velocity.x[0], want[static_cast<std::size_t>(n)], 1e-14)
          << "k = " << k << " step " << n;
    }
  }
  // The delay changes the path: k = 3 differs from k = 0 after 4 steps.
  EXPECT_NE(hand_delayed_speeds(3, 6, dt, 1.0)[5], hand_delayed_speeds(0, 6, dt, 1.0)[5]);
}

// With a delay of k steps every step is kicked by the acceleration evaluated k steps earlier,
// and before the start by the first evaluation: one agent at twice v0 (self-propulsion
// alone, Euler) gets the same kick for its first k + 1 steps, then other ones.
TEST(Delay, KicksComeFromKStepsEarlier) {
  SimConfig c = config(1, 50, 0);
  c.integrator.method = Method::kEuler;
  c.integrator.dt = 1e-2;
  c.model.delay = 0.05;  // k = 5
  Simulation a(c);
  AgentState s = test::empty_state(1);
  test::set_agent(s, 0, 10, 10, 10, 2 * c.model.speed, 0, 0);
  a.set_state(s);
  const double a0 = (c.model.speed - 2 * c.model.speed) / c.model.relaxation_time;  // m = 1
  double v = 2 * c.model.speed;
  for (int n = 1; n <= 6; ++n) {
    ASSERT_TRUE(a.advance(1).ok);
    v = v + c.integrator.dt * a0;  // the same operations as the integrator's
    EXPECT_EQ(a.state().velocity.x[0], v) << "step " << n;
  }
  // Step 7 is kicked by the evaluation of step 1, made at a lower speed.
  ASSERT_TRUE(a.advance(1).ok);
  EXPECT_NE(a.state().velocity.x[0], v + c.integrator.dt * a0);
  // Without the delay the second kick already differs.
  c.model.delay = 0;
  Simulation b(c);
  b.set_state(s);
  ASSERT_TRUE(b.advance(2).ok);
  EXPECT_NE(b.state().velocity.x[0], 2 * c.model.speed + 2 * c.integrator.dt * a0);
}

// One step of noninteracting agents at v0 with self-propulsion off: the velocity change is
// the noise alone.
std::vector<std::array<double, 3>> noise_kicks(NoiseConvention conv, Method method, double xi,
                                               double dt, int n) {
  SimConfig c = config(n, 100, 10);
  c.model.repulsion = 0;
  c.model.relaxation_time = 1e300;
  c.model.noise = xi;
  c.model.noise_convention = conv;
  c.integrator.method = method;
  c.integrator.dt = dt;
  Simulation sim(c);
  const AgentState before = sim.state();
  EXPECT_TRUE(sim.advance(1).ok);
  std::vector<std::array<double, 3>> kicks;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    kicks.push_back({sim.state().velocity.x[i] - before.velocity.x[i],
                     sim.state().velocity.y[i] - before.velocity.y[i],
                     sim.state().velocity.z[i] - before.velocity.z[i]});
  return kicks;
}

TEST(Noise, KickMagnitudeOfEachConventionAndMeanZero) {
  const double xi = 40, dt = 1e-3;
  const int n = 20000;
  struct Case {
    NoiseConvention conv;
    Method method;
    double magnitude;
  } cases[] = {{NoiseConvention::kPaper, Method::kMidpoint, xi * std::pow(dt, 1.5)},
               {NoiseConvention::kPaper, Method::kEuler, xi * std::pow(dt, 1.5)},
               {NoiseConvention::kWiener, Method::kMidpoint, xi * std::sqrt(dt)},
               {NoiseConvention::kWiener, Method::kEuler, xi * std::sqrt(dt)}};
  for (const Case& cs : cases) {
    const auto kicks = noise_kicks(cs.conv, cs.method, xi, dt, n);
    double mean[3] = {0, 0, 0};
    for (const auto& k : kicks) {
      const double m = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
      ASSERT_NEAR(m, cs.magnitude, 1e-9 * cs.magnitude);
      for (int d = 0; d < 3; ++d) mean[d] += k[static_cast<std::size_t>(d)] / n;
    }
    // Each component of a uniform unit vector has variance 1/3: 5 sigma of the mean.
    const double bound = 5 * cs.magnitude / std::sqrt(3.0 * n);
    for (double m : mean) EXPECT_LT(std::abs(m), bound);
  }
}

TEST(SortedStorage, StateKeepsEachAgentsIdentityAcrossListBuilds) {
  // From kParallelAgents on, the agents are stored sorted by cell and re-sorted at every
  // list build; state() must still give agent i at index i. Between two looks every agent
  // moved at most dt * steps * |v|max: a mixed-up index would jump across the box.
  SimConfig c;
  c.model.agents = 3000;
  c.model.box = 50 * std::cbrt(3000 / 200.0);
  c.model.noise = 5;
  Simulation sim(c);
  AgentState before = sim.state();
  const long builds_before = sim.neighbor_builds();
  const double box = c.model.box;
  for (int look = 0; look < 30; ++look) {
    ASSERT_TRUE(sim.advance(10).ok);
    const AgentState& now = sim.state();
    double vmax = 0;
    for (int i = 0; i < 3000; ++i) vmax = std::max(vmax, speed_of(now, i));
    const double reach = 10 * c.integrator.dt * 2 * std::max(vmax, c.model.speed);
    for (int i = 0; i < 3000; ++i) {
      const auto k = static_cast<std::size_t>(i);
      const double dx = minimum_image(now.position.x[k] - before.position.x[k], box, box / 2);
      const double dy = minimum_image(now.position.y[k] - before.position.y[k], box, box / 2);
      const double dz = minimum_image(now.position.z[k] - before.position.z[k], box, box / 2);
      ASSERT_LE(std::sqrt(dx * dx + dy * dy + dz * dz), reach)
          << "agent " << i << ", look " << look;
    }
    before = now;
  }
  EXPECT_GE(sim.neighbor_builds() - builds_before, 2);  // the agents were re-sorted
}

TEST(Placement, HonoursMinimumDistance) {
  const int n = 500;
  const double box = 50, d = 0.6 * box / std::cbrt(n);
  const Vec3Array p = place_agents(n, box, d, 9);
  double closest = 1e300;
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      double e[3] = {p.x[i] - p.x[j], p.y[i] - p.y[j], p.z[i] - p.z[j]};
      for (double& c : e) c -= box * std::round(c / box);
      closest = std::min(closest, std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
      ASSERT_GE(p.x[i], 0);
      ASSERT_LT(p.x[i], box);
    }
  EXPECT_GE(closest, d);
  EXPECT_LT(closest, 1.5 * d);  // the check is not vacuous: some pair comes close
}

TEST(Placement, ImpossibleDensityFailsClearly) {
  try {
    place_agents(200, 50, 1.9 * 50 / std::cbrt(200.0), 1);
    FAIL() << "expected PlacementError";
  } catch (const PlacementError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot place agent"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("start.min_distance"), std::string::npos) << e.what();
  }
}

TEST(OrderedStart, EfficiencyIsOneAndStaysOrderedWithoutNoise) {
  SimConfig c = config(200, 50, 10);
  c.start.state = StartState::kOrdered;
  c.start.equilibration = 0;
  c.start.min_distance = 0.6;
  Simulation sim(c);
  EXPECT_NEAR(sim.efficiency().value, 1.0, 1e-14);
  ASSERT_TRUE(sim.advance(20000).ok);  // 20 s
  EXPECT_GT(sim.efficiency().value, 0.99);
}

TEST(OrderedStart, EquilibrationEndsAtTimeZero) {
  SimConfig c = config(100, 40, 10);
  c.start.state = StartState::kOrdered;
  c.start.equilibration = 2;
  c.model.noise = 1000;  // equilibration is noise-free whatever xi says
  Simulation sim(c);
  ASSERT_TRUE(sim.equilibrate().ok);
  EXPECT_EQ(sim.step(), 0);
  EXPECT_EQ(sim.time(), 0.0);
  EXPECT_GT(sim.efficiency().value, 0.999);
}

TEST(DisorderedStart, RandomHeadingsAtSpeedV0) {
  SimConfig c = config(2000, 100, 10);
  c.start.min_distance = 0.6;
  Simulation sim(c);
  for (int i = 0; i < 2000; ++i) ASSERT_NEAR(speed_of(sim.state(), i), 5.0, 1e-12);
  EXPECT_LT(sim.efficiency().value, 5.0 / std::sqrt(2000.0));  // ~1/sqrt(N) for random headings
}

}  // namespace
}  // namespace floc
