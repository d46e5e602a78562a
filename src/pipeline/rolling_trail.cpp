#include "pipeline/rolling_trail.h"

#include <algorithm>
#include <cmath>

#include "sim/schedule.h"

namespace floc {

RollingTrail::RollingTrail(double dt, double trail, int samples, int agents)
    : dt_(dt), samples_(samples), agents_(agents) {
  reset(trail);
}

void RollingTrail::reset(double trail) {
  kept_.clear();
  set_trail(trail);
}

void RollingTrail::set_trail(double trail) {
  trail_ = trail;
  const int s = std::max(2, samples_);
  const double spacing = trail / (s - 1) / dt_;
  every_ = std::max<std::int64_t>(1, std::llround(spacing));
  // Samples between the steps of the grid: keep every step if it is affordable.
  const double kept_bytes = (std::ceil(trail / dt_) + 2) * agents_ * 3.0 * sizeof(float);
  const bool whole = std::abs(spacing - std::round(spacing)) <= 1e-9 * spacing;
  if (!whole && agents_ > 0 && kept_bytes <= kKeepAllBytes) every_ = 1;
}

void RollingTrail::observe(const Snapshot& state) {
  if (state.step % every_ != 0) return;
  if (!kept_.empty() && kept_.back().step >= state.step) return;
  kept_.push_back(TrailSample::of(state));
  // Keep one sample more than the longest reach, so a frame between samples has its oldest.
  const auto reach = static_cast<std::int64_t>(std::ceil(trail_ / dt_)) + every_;
  while (kept_.size() > 1 && kept_.front().step < state.step - reach) kept_.pop_front();
}

void RollingTrail::frame_trail(const TrailSample& now, std::vector<const TrailSample*>& trail,
                               std::vector<float>& age) const {
  trail.clear();
  age.clear();
  // The frame sink's sample steps for a frame at now.step (sample_steps, frame_sink.cpp).
  for (double t : trail_times(static_cast<double>(now.step) * dt_, trail_, samples_, 0.0)) {
    const std::int64_t want = std::min<std::int64_t>(now.step, std::llround(t / dt_));
    const TrailSample* pick = &now;
    if (want < now.step) {
      // The kept state at that step, else the newest one before it.
      const auto it =
          std::upper_bound(kept_.begin(), kept_.end(), want,
                           [](std::int64_t s, const TrailSample& a) { return s < a.step; });
      if (it != kept_.begin())
        pick = &*std::prev(it);
      else if (!kept_.empty())
        pick = &kept_.front();
      if (pick->step > now.step) pick = &now;
    }
    trail.push_back(pick);
    age.push_back(static_cast<float>(static_cast<double>(now.step - pick->step) * dt_));
  }
}

}  // namespace floc
