#include "pipeline/frame_builder.h"

namespace floc {

TrailSample TrailSample::of(const Snapshot& state) {
  TrailSample out{state.step, state.time, {}};
  interleave(*state.position, out.position);
  return out;
}

void EfficiencyHistory::log(double t, double e) {
  if (t_.empty() || t > t_.back()) {
    t_.push_back(t);
    e_.push_back(e);
  }
}

void EfficiencyHistory::add_frame(double t, double e, double span) {
  if (t_.empty() || (t > t_.back() && (t >= 1.002 * t_.back() || t - t_.back() >= 1e-3 * span))) {
    t_.push_back(t);
    e_.push_back(e);
  }
}

void EfficiencyHistory::clear() {
  t_.clear();
  e_.clear();
}

void EfficiencyHistory::assign(std::vector<double> t, std::vector<double> e) {
  t_ = std::move(t);
  e_ = std::move(e);
}

FrameData FrameBuilder::build(const FrameInputs& in, const EfficiencyHistory& history) const {
  FrameData frame;
  const auto n = static_cast<std::size_t>(agents_);
  const std::size_t S = in.trail.size();
  frame.time = in.time;
  frame.box = box_;
  frame.agents = agents_;
  frame.samples = static_cast<int>(S);
  // Agent-major: each agent's samples side by side, as the trail geometry reads them.
  frame.trail.resize(n * S * 3);
  for (std::size_t s = 0; s < S; ++s) {
    const std::vector<float>& p = in.trail[s]->position;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) frame.trail[(i * S + s) * 3 + c] = p[3 * i + c];
  }
  frame.trail_age = in.age;
  if (in.velocity) frame.velocity = *in.velocity;
  frame.efficiency = in.efficiency.value;
  frame.heading = in.efficiency.heading;
  frame.history_t = history.t();
  frame.history_e = history.e();
  if (frame.history_t.empty() || frame.history_t.back() < in.time) {
    frame.history_t.push_back(in.time);
    frame.history_e.push_back(in.efficiency.value);
  }
  frame.parameters = in.parameters;
  return frame;
}

}  // namespace floc
