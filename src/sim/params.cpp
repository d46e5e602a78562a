#include "sim/params.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace floc {

int delay_steps(const SimConfig& config) {
  return static_cast<int>(std::llround(config.model.delay / config.integrator.dt));
}

namespace {

// The shortest text that reads back as v (1e-320, not 9.99989e-321).
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void require(bool ok, const char* key, double value, const char* allowed) {
  if (ok) return;
  throw std::invalid_argument(std::string(key) + " = " + shortest(value) +
                              " is out of range (allowed: " + allowed + ")");
}

// Lengths, speeds and the other scales stay within [1e-100, 1e100]: |r|^2, |v|^2 and
// c / r^3 of such values are finite, normal doubles.
constexpr double kSmallest = 1e-100, kLargest = 1e100;
constexpr const char* kScaleRange =
    "1e-100 <= value <= 1e100, so that squares and cubes stay "
    "finite doubles";
// Delay history slots (each N x 3 doubles): their count must fit an int.
constexpr double kMostDelaySteps = 1e9;

bool scale(double v) {
  return v >= kSmallest && v <= kLargest;
}
bool scale_or_zero(double v) {
  return v == 0 || scale(v);
}

}  // namespace

void validate(const SimConfig& c) {
  const ModelParams& m = c.model;
  require(m.agents >= 1, "model.agents", m.agents, "1 <= agents");
  require(scale(m.box), "model.box", m.box, kScaleRange);
  require(scale_or_zero(m.cutoff), "model.cutoff", m.cutoff,
          "0 (no cutoff) or 1e-100 <= cutoff <= 1e100");
  require(scale(m.speed), "model.speed", m.speed, kScaleRange);
  // Only their inverses enter (1/tau, c/m, xi/m): any finite value from 1e-100 on.
  require(std::isfinite(m.relaxation_time) && m.relaxation_time >= kSmallest,
          "model.relaxation_time", m.relaxation_time, "1e-100 <= relaxation_time, finite");
  require(scale_or_zero(m.repulsion), "model.repulsion", m.repulsion,
          "0 or 1e-100 <= repulsion <= 1e100");
  require(std::isfinite(m.mass) && m.mass >= kSmallest, "model.mass", m.mass,
          "1e-100 <= mass, finite");
  require(scale_or_zero(m.noise), "model.noise", m.noise, "0 or 1e-100 <= noise <= 1e100");
  require(std::isfinite(m.delay) && m.delay >= 0 && m.delay <= 10, "model.delay", m.delay,
          "0 <= delay <= 10 s");
  const double dt = c.integrator.dt;
  require(dt >= kSmallest && dt <= 1, "integrator.dt", dt, "1e-100 <= dt <= 1 s");
  const double k = m.delay / dt;
  if (k > kMostDelaySteps) {
    std::ostringstream msg;
    msg << "model.delay = " << shortest(m.delay) << " is " << shortest(k)
        << " steps of integrator.dt = " << shortest(dt)
        << " (allowed: at most 1e9 steps of force history)";
    throw std::invalid_argument(msg.str());
  }
  if (std::abs(k - std::round(k)) > 1e-6 * std::max(1.0, k)) {
    std::ostringstream msg;
    msg << "model.delay = " << m.delay << " is not a whole multiple of integrator.dt = " << dt;
    throw std::invalid_argument(msg.str());
  }
  require(std::isfinite(c.start.equilibration) && c.start.equilibration >= 0, "start.equilibration",
          c.start.equilibration, "0 <= equilibration");
  require(std::isfinite(c.start.min_distance) && c.start.min_distance >= 0, "start.min_distance",
          c.start.min_distance, "0 <= min_distance");
}

double listed_partners(const SimConfig& c) {
  const ModelParams& m = c.model;
  if (m.cutoff == 0) return 0;
  const double reach = 1.1 * m.cutoff;  // R + the list's skin R/10
  const double pi = 3.14159265358979323846;
  const double ratio = reach / m.box;  // finite: both within [1e-100, 1e100]
  const double sphere = ratio > 1 ? 4.0 / 3.0 * pi : 4.0 / 3.0 * pi * ratio * ratio * ratio;
  return std::min(static_cast<double>(m.agents) - 1, m.agents * sphere);
}

double estimated_bytes(const SimConfig& c) {
  const double n = c.model.agents;
  const double histories = c.integrator.method == Method::kMidpoint ? 2 : 1;
  const double slots = std::round(c.model.delay / c.integrator.dt) + 1;
  // Positions, velocities, headings, midpoint state, sorting scratch, packed copies: ~40
  // doubles an agent; the force history; the list's rows (both halves' worth of room) and
  // pairs (8 bytes each, half the partners), and a pair force buffer per block.
  const double per_agent = 40 * 8 + histories * slots * 24 + listed_partners(c) * (4 + 4);
  return n * per_agent;
}

const char* to_string(NoiseConvention c) {
  return c == NoiseConvention::kPaper ? "paper" : "wiener";
}
const char* to_string(Method m) {
  return m == Method::kMidpoint ? "midpoint" : "euler";
}
const char* to_string(StartState s) {
  return s == StartState::kDisordered ? "disordered" : "ordered";
}

}  // namespace floc
