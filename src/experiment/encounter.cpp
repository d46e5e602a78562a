#include "experiment/encounter.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/simulation.h"

namespace floc {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Pair {
  double dx, dy, dz;  // agent 2 - agent 1, minimum image
};

Pair separation(const AgentState& s, double box) {
  auto image = [box](double d) { return d - box * std::round(d / box); };
  return {image(s.position.x[1] - s.position.x[0]), image(s.position.y[1] - s.position.y[0]),
          image(s.position.z[1] - s.position.z[0])};
}

double total_momentum(const AgentState& s, double mass) {
  const double px = s.velocity.x[0] + s.velocity.x[1], py = s.velocity.y[0] + s.velocity.y[1],
               pz = s.velocity.z[0] + s.velocity.z[1];
  return mass * std::sqrt(px * px + py * py + pz * pz);
}

double angle_degrees(const AgentState& s) {
  const double ax = s.velocity.x[0], ay = s.velocity.y[0], az = s.velocity.z[0];
  const double bx = s.velocity.x[1], by = s.velocity.y[1], bz = s.velocity.z[1];
  const double dot = ax * bx + ay * by + az * bz;
  const double cx = ay * bz - az * by, cy = az * bx - ax * bz, cz = ax * by - ay * bx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), dot) * 180 / kPi;
}

}  // namespace

SimConfig encounter_config(const SimConfig& base, const EncounterSetup& g) {
  if (base.model.agents != 2)
    throw std::invalid_argument("model.agents = " + std::to_string(base.model.agents) +
                                " for the encounter (allowed: 2)");
  if (!(g.d >= 0) || !std::isfinite(g.d))
    throw std::invalid_argument("the encounter's d must be >= 0 m");
  if (!(g.phi > 0 && g.phi < 180))
    throw std::invalid_argument("the encounter's phi must be between 0 and 180 degrees");
  if (!(g.start_distance > 0) || !(g.stop_distance > 0) || !std::isfinite(g.stop_distance))
    throw std::invalid_argument("the encounter's start and stop distances must be > 0 m");
  const double reach = std::sqrt(std::max(g.start_distance, g.stop_distance) *
                                     std::max(g.start_distance, g.stop_distance) +
                                 g.d * g.d);
  // run_encounter stops a pair 0.4 box apart: the cube must hold the whole encounter below.
  if (!(base.model.box > 2.5 * reach))
    throw std::invalid_argument(
        "model.box must be more than 2.5 times the encounter's largest "
        "distance (" +
        std::to_string(2.5 * reach) + " m)");
  SimConfig c = base;
  const double centre = base.model.box / 2, half = g.start_distance / 2;
  const double a = g.phi * kPi / 360;  // half the angle
  const double v0 = base.model.speed;
  c.start.positions = {{centre - half, centre, centre - g.d / 2},
                       {centre + half, centre, centre + g.d / 2}};
  c.start.velocities = {{v0 * std::sin(a), v0 * std::cos(a), 0.0},
                        {-v0 * std::sin(a), v0 * std::cos(a), 0.0}};
  validate(c);
  return c;
}

EncounterResult run_encounter(const SimConfig& config, double stop_distance,
                              const std::function<bool()>& keep_going) {
  Simulation sim(config);
  const double box = config.model.box, dt = config.integrator.dt, mass = config.model.mass;
  EncounterResult r;
  const double momentum0 = total_momentum(sim.state(), mass);
  auto in_plane = [&](const Pair& p) { return std::sqrt(p.dx * p.dx + p.dy * p.dy); };
  Pair p = separation(sim.state(), box);
  double last = in_plane(p);
  r.closest = std::sqrt(p.dx * p.dx + p.dy * p.dy + p.dz * p.dz);
  bool departing = false;
  // 100 times the time to cross the start distance at speed v0.
  const double time_limit = 100 * std::max(last, stop_distance) / config.model.speed;
  std::int64_t since_asked = 0;
  for (;;) {
    // In-plane distance changes at most |v1 - v2| <= 2 max|v| per second: steps that cannot
    // reach the stop distance are taken in one advance (with a margin for speed changes).
    const AgentState& s = sim.state();
    double vmax = 0;
    for (int i = 0; i < 2; ++i)
      vmax = std::max(
          vmax, std::sqrt(s.velocity.x[i] * s.velocity.x[i] + s.velocity.y[i] * s.velocity.y[i] +
                          s.velocity.z[i] * s.velocity.z[i]));
    double steps = 1;
    if (departing) {
      steps = (stop_distance - last) / (4 * vmax * dt);
    } else {
      // Approaching: steps of at most 1/100 of the distance, closer than 10 m one at a time,
      // so that the closest distance is seen.
      steps = last > 10 ? last / (200 * vmax * dt) : 1;
    }
    // Clamped as a double (vmax = 0 gives infinity, a NaN nothing): then a whole number.
    const auto chunk =
        static_cast<std::int64_t>(std::clamp(std::isfinite(steps) ? steps : 1e6, 1.0, 1e6));
    const StepStatus status = sim.advance(chunk);
    r.steps += chunk;
    if (!status.ok) {
      r.error = status.message();
      return r;
    }
    p = separation(sim.state(), box);
    const double now = in_plane(p);
    r.closest = std::min(r.closest, std::sqrt(p.dx * p.dx + p.dy * p.dy + p.dz * p.dz));
    const double apart = std::sqrt(p.dx * p.dx + p.dy * p.dy + p.dz * p.dz);
    if (apart > 0.4 * box) {  // the force would soon come from the periodic image
      r.error = "the agents are " + std::to_string(static_cast<long long>(apart)) +
                " m apart before their in-plane distance reached the stop distance (at t = " +
                std::to_string(static_cast<long long>(sim.time())) +
                " s): raise model.box beyond 2.5 times that";
      return r;
    }
    if (sim.time() > time_limit) {
      r.error = "the in-plane distance did not reach the stop distance within " +
                std::to_string(static_cast<long long>(time_limit)) + " s";
      return r;
    }
    if (!departing && now > last) departing = true;
    last = now;
    if (departing && now >= stop_distance) break;
    since_asked += chunk;
    if (since_asked >= 1000000) {
      since_asked = 0;
      if (!keep_going()) {
        r.error = "stopped";
        return r;
      }
    }
  }
  r.ok = true;
  r.t_end = sim.time();
  r.delta_i = total_momentum(sim.state(), mass) - momentum0;
  r.final_angle = angle_degrees(sim.state());
  return r;
}

}  // namespace floc
