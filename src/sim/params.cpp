#include "sim/params.h"

#include <cstdio>

#include "sim/neighbor_list.h"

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
  if (c.integrator.program == Program::kFijFloc2016 && c.integrator.method != Method::kMidpoint)
    throw std::invalid_argument(
        "integrator.program = \"fij-floc-2016\" is the published midpoint update (allowed: "
        "integrator.method = \"midpoint\" with it)");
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
  auto check_vectors = [&](const std::vector<std::array<double, 3>>& list, const char* key) {
    if (!list.empty() && list.size() != static_cast<std::size_t>(m.agents)) {
      std::ostringstream msg;
      msg << key << " has " << list.size() << " entries for model.agents = " << m.agents
          << " (allowed: none, or one [x, y, z] per agent)";
      throw std::invalid_argument(msg.str());
    }
    for (std::size_t i = 0; i < list.size(); ++i)
      for (double v : list[i])
        if (!(std::abs(v) <= kLargest)) {
          std::ostringstream msg;
          msg << key << " of agent " << i + 1 << " has " << shortest(v)
              << " (allowed: finite, |value| <= 1e100)";
          throw std::invalid_argument(msg.str());
        }
  };
  check_vectors(c.start.positions, "start.positions");
  check_vectors(c.start.velocities, "start.velocities");
}

MemoryEstimate estimate_memory(const SimConfig& c) {
  const ModelParams& m = c.model;
  const double n = m.agents;
  MemoryEstimate e;
  // ~40 doubles an agent: positions, velocities, headings, midpoint state, sorting scratch,
  // packed copies.
  e.agents = n * 40 * 8;
  const double histories = c.integrator.method == Method::kMidpoint ? 2 : 1;
  e.history = n * histories * (std::round(m.delay / c.integrator.dt) + 1) * 24;
  if (m.cutoff > 0) {
    e.partners =
        std::min(n - 1, mean_within_reach(m.agents, m.box, m.cutoff + list_skin(m.cutoff)));
    // Each row's room (4 bytes a partner) and the pairs (8 bytes, half the partners).
    e.neighbors = n * e.partners * (4 + 4);
  }
  return e;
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

namespace {

std::string number_text(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g%s%s", v, *unit ? " " : "", unit);
  return buf;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parameter_text(const SimConfig& config) {
  const ModelParams& m = config.model;
  std::vector<std::pair<std::string, std::string>> text{
          {"N", std::to_string(m.agents)},
          {"L", number_text(m.box, "m")},
          {"v0", number_text(m.speed, "m/s")},
          {"tau", number_text(m.relaxation_time, "s")},
          {"R", m.cutoff > 0 ? number_text(m.cutoff, "m") : "none"},
          {"xi", number_text(m.noise, "")},
          {"t_d", number_text(m.delay, "s")},
          {"dt", number_text(config.integrator.dt, "s")}};
  if (config.integrator.program == Program::kFijFloc2016) text.emplace_back("program", "fij-floc-2016");
  return text;
}

}  // namespace floc
