#pragma once
// The trail of a live view that is not told its frames in advance (`floc serve`): a state is
// kept every `every` steps, the spacing of the trail's samples (every step when the samples
// are not a whole number of steps apart and that fits in memory), for as long as a trail
// reaches back, and a frame's samples are picked at the very steps the frame sink uses for a
// frame at that step (trail_times). When the frame's step is a multiple of `every` and every
// sample step is kept, the frame is the one `floc snapshot` draws at that step.

#include <cstdint>
#include <deque>
#include <vector>

#include "pipeline/frame_builder.h"

namespace floc {

class RollingTrail {
 public:
  /// `trail`: render.trail (s); `samples`: render.trail_samples. With `agents` given, a trail
  /// whose samples are not a whole number of steps apart keeps every step's state when that
  /// takes at most kKeepAllBytes (then every frame is the one `floc snapshot` draws).
  RollingTrail(double dt, double trail, int samples, int agents = 0);
  static constexpr double kKeepAllBytes = 64.0 * 1024 * 1024;

  /// Steps between kept states (>= 1).
  std::int64_t every() const { return every_; }
  /// The first step > `step` at which a state is due.
  std::int64_t next_sample(std::int64_t step) const { return (step / every_ + 1) * every_; }
  /// Keeps the state when it is due (its step a multiple of every()); drops the states no
  /// trail reaches any more.
  void observe(const Snapshot& state);
  /// The samples of a frame of state `now` (its own TrailSample), oldest first, `now` last,
  /// with their ages (s).
  void frame_trail(const TrailSample& now, std::vector<const TrailSample*>& trail,
                   std::vector<float>& age) const;
  /// A new start: nothing kept.
  void reset(double trail);
  /// render.trail changed while the view goes on: the kept states stay, the spacing of new
  /// ones follows the new trail.
  void set_trail(double trail);
  /// The trail and its sample count changed (render.trail, render.highlight_trail): as
  /// set_trail. A longer trail fills in as the view goes on.
  void set_window(double trail, int samples) {
    samples_ = samples;
    set_trail(trail);
  }

 private:
  double dt_, trail_;
  int samples_;
  int agents_;
  std::int64_t every_ = 1;
  std::deque<TrailSample> kept_;  // oldest first
};

}  // namespace floc
