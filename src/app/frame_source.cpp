#include "app/frame_source.h"

#include <algorithm>
#include <cmath>

#include "sim/observables.h"
#include "sim/schedule.h"

namespace floc {

namespace {

std::string number_text(double v, const char* unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g%s%s", v, *unit ? " " : "", unit);
  return buf;
}

}  // namespace

FrameSource::FrameSource(Simulation& sim, const Scene& scene, EfficiencyLog& log)
    : sim_(sim), scene_(scene), log_(log), dt_(scene.sim.integrator.dt) {
  const auto total = static_cast<std::int64_t>(std::llround(scene.run.duration / dt_));
  const double end = scene.frames.end > 0 ? scene.frames.end : scene.run.duration;
  for (double t : frame_times(scene.frames.start, end, scene.frames.count,
                              scene.frames.spacing == FrameSpacing::kLog))
    frame_steps_.push_back(std::clamp<std::int64_t>(std::llround(t / dt_), 0, total));
  log_steps_ = log_steps(dt_, total, scene.run.log_per_decade);
}

double FrameSource::frame_time(int k) const {
  return static_cast<double>(frame_steps_[static_cast<std::size_t>(k)]) * dt_;
}

// The steps at which frame k's trail is sampled, oldest first.
static std::vector<std::int64_t> sample_steps(std::int64_t frame_step, const FrameSettings& f,
                                              double dt) {
  std::vector<std::int64_t> steps;
  for (double t : trail_times(static_cast<double>(frame_step) * dt, f.trail, f.trail_samples, 0.0))
    steps.push_back(std::min<std::int64_t>(frame_step, std::llround(t / dt)));
  return steps;
}

void FrameSource::queue_samples_up_to(std::int64_t step) {
  // Frames are queued in order; a frame's samples all lie at or after the current step,
  // because its window opened after the previous frame (see the header).
  while (frames_queued_ < frame_count()) {
    const auto steps =
        sample_steps(frame_steps_[static_cast<std::size_t>(frames_queued_)], scene_.frames, dt_);
    if (steps.front() > step) break;
    for (std::int64_t s : steps)
      if (s >= sim_.step()) pending_.insert(s);
    ++frames_queued_;
  }
}

void FrameSource::record_sample() {
  const AgentState& st = sim_.state();
  Sample s{sim_.step(), {}};
  const std::size_t n = st.position.x.size();
  s.position.resize(3 * n);
  for (std::size_t i = 0; i < n; ++i) {
    s.position[3 * i] = static_cast<float>(st.position.x[i]);
    s.position[3 * i + 1] = static_cast<float>(st.position.y[i]);
    s.position[3 * i + 2] = static_cast<float>(st.position.z[i]);
  }
  samples_.push_back(std::move(s));
}

void FrameSource::log_efficiency() {
  const Efficiency e = sim_.efficiency();
  log_.write(sim_.time(), e);
  if (history_t_.empty() || sim_.time() > history_t_.back()) {
    history_t_.push_back(sim_.time());
    history_e_.push_back(e.value);
  }
}

bool FrameSource::advance_to(std::int64_t target) {
  for (;;) {
    const std::int64_t now = sim_.step();
    if (!pending_.empty() && *pending_.begin() <= now) {
      if (*pending_.begin() == now) record_sample();
      pending_.erase(pending_.begin());
      continue;
    }
    if (next_log_ < log_steps_.size() && log_steps_[next_log_] <= now) {
      if (log_steps_[next_log_] == now) log_efficiency();
      ++next_log_;
      continue;
    }
    if (now >= target) return true;
    std::int64_t next = target;
    if (!pending_.empty()) next = std::min(next, *pending_.begin());
    if (next_log_ < log_steps_.size()) next = std::min(next, log_steps_[next_log_]);
    status_ = sim_.advance(next - now);
    if (!status_.ok) return false;
  }
}

bool FrameSource::next(FrameData& frame) {
  if (next_frame_ >= frame_count() || !status_.ok) return false;
  const std::int64_t frame_step = frame_steps_[static_cast<std::size_t>(next_frame_)];
  queue_samples_up_to(frame_step);
  if (!advance_to(frame_step)) return false;

  const ModelParams& m = scene_.sim.model;
  const auto n = static_cast<std::size_t>(m.agents);
  const auto steps = sample_steps(frame_step, scene_.frames, dt_);
  const std::size_t S = steps.size();
  frame.time = sim_.time();
  frame.box = m.box;
  frame.agents = m.agents;
  frame.samples = static_cast<int>(S);
  frame.trail.resize(n * S * 3);
  frame.trail_age.resize(S);
  for (std::size_t s = 0; s < S; ++s) {
    const auto it = std::lower_bound(samples_.begin(), samples_.end(), steps[s],
                                     [](const Sample& a, std::int64_t b) { return a.step < b; });
    // Every sample step was recorded on the way here (queue_samples_up_to).
    const std::vector<float>& p = it->position;
    frame.trail_age[s] = static_cast<float>(static_cast<double>(frame_step - steps[s]) * dt_);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) frame.trail[(i * S + s) * 3 + c] = p[3 * i + c];
  }
  const AgentState& st = sim_.state();
  frame.velocity.resize(n * 3);
  for (std::size_t i = 0; i < n; ++i) {
    frame.velocity[3 * i] = static_cast<float>(st.velocity.x[i]);
    frame.velocity[3 * i + 1] = static_cast<float>(st.velocity.y[i]);
    frame.velocity[3 * i + 2] = static_cast<float>(st.velocity.z[i]);
  }
  const Efficiency e = sim_.efficiency();
  frame.efficiency = e.value;
  frame.heading = e.heading;
  // The plot's curve: the logged points plus the frames, thinned so it stays small.
  const double t = frame.time;
  if (history_t_.empty() ||
      (t > history_t_.back() &&
       (t >= 1.002 * history_t_.back() || t - history_t_.back() >= 1e-3 * scene_.run.duration))) {
    history_t_.push_back(t);
    history_e_.push_back(e.value);
  }
  frame.history_t = history_t_;
  frame.history_e = history_e_;
  if (frame.history_t.empty() || frame.history_t.back() < t) {
    frame.history_t.push_back(t);
    frame.history_e.push_back(e.value);
  }
  frame.parameters = {{"N", std::to_string(m.agents)},
                      {"L", number_text(m.box, "m")},
                      {"v0", number_text(m.speed, "m/s")},
                      {"tau", number_text(m.relaxation_time, "s")},
                      {"R", m.cutoff > 0 ? number_text(m.cutoff, "m") : "none"},
                      {"xi", number_text(m.noise, "")},
                      {"t_d", number_text(m.delay, "s")},
                      {"dt", number_text(scene_.sim.integrator.dt, "s")}};

  ++next_frame_;
  // Drop samples no later frame needs.
  if (next_frame_ < frame_count()) {
    const std::int64_t keep_from =
        sample_steps(frame_steps_[static_cast<std::size_t>(next_frame_)], scene_.frames, dt_)
            .front();
    while (!samples_.empty() && samples_.front().step < keep_from) samples_.pop_front();
  } else {
    samples_.clear();
  }
  return true;
}

}  // namespace floc
