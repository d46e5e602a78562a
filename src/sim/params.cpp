#include "sim/params.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace floc {

int delay_steps(const SimConfig& config) {
  return static_cast<int>(std::llround(config.model.delay / config.integrator.dt));
}

namespace {

void require(bool ok, const char* key, double value, const char* allowed) {
  if (ok) return;
  std::ostringstream msg;
  msg << key << " = " << value << " is out of range (allowed: " << allowed << ")";
  throw std::invalid_argument(msg.str());
}

}  // namespace

void validate(const SimConfig& c) {
  const ModelParams& m = c.model;
  require(m.agents >= 1, "model.agents", m.agents, "1 <= agents");
  require(std::isfinite(m.box) && m.box > 0, "model.box", m.box, "0 < box");
  require(std::isfinite(m.cutoff) && m.cutoff >= 0, "model.cutoff", m.cutoff,
          "0 <= cutoff, 0 meaning no cutoff");
  require(std::isfinite(m.speed) && m.speed > 0, "model.speed", m.speed, "0 < speed");
  require(m.relaxation_time > 0, "model.relaxation_time", m.relaxation_time, "0 < relaxation_time");
  require(std::isfinite(m.repulsion) && m.repulsion >= 0, "model.repulsion", m.repulsion,
          "0 <= repulsion");
  require(std::isfinite(m.mass) && m.mass > 0, "model.mass", m.mass, "0 < mass");
  require(std::isfinite(m.noise) && m.noise >= 0, "model.noise", m.noise, "0 <= noise");
  require(std::isfinite(m.delay) && m.delay >= 0 && m.delay <= 10, "model.delay", m.delay,
          "0 <= delay <= 10 s");
  const double dt = c.integrator.dt;
  require(std::isfinite(dt) && dt > 0 && dt <= 1, "integrator.dt", dt, "0 < dt <= 1 s");
  const double k = m.delay / dt;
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
