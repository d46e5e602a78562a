#pragma once
// The frames of a simulation that is stepped by hand and not told its frames in advance
// (`floc serve`, the Python module): the trail kept on its sample grid (RollingTrail), the
// plot's E(t) at log-spaced steps, and FrameBuilder. A frame at a step on the trail's grid is
// the frame `floc snapshot` draws at that step.

#include <cstdint>
#include <vector>

#include "pipeline/frame_builder.h"
#include "pipeline/rolling_trail.h"
#include "pipeline/step_schedule.h"
#include "scene/scene.h"
#include "sim/simulation.h"

namespace floc {

class LiveFrames {
 public:
  /// The frames of `scene`'s simulation from its current state on (observe() it first).
  explicit LiveFrames(const Scene& scene);

  /// What a new start of `scene` needs: nothing kept, the log steps from step 0.
  void reset(const Scene& scene);
  /// Takes the state `sim` has reached: kept for the trail when on its grid, logged for the
  /// plot at a log step. Returns true when it was logged.
  bool observe(const Simulation& sim);
  /// The first step after `step` at which observe() keeps or logs something: a simulation
  /// stepped by hand must stop there (and observe) for its frames to be those of a render.
  std::int64_t next_due(std::int64_t step) const;
  /// The frame of the state `sim` is in, its plot curve `curve` (history(), or a
  /// recording's own) plus this frame's point, its agents coloured as `render` says.
  FrameData frame(const Simulation& sim, const EfficiencyHistory& curve,
                  const RenderSettings& render);
  FrameData frame(const Simulation& sim, const RenderSettings& render) {
    return frame(sim, history_, render);
  }

  const EfficiencyHistory& history() const { return history_; }
  RollingTrail& trail() { return trail_; }
  /// render.trail, render.highlight or render.highlight_trail changed while the view runs:
  /// the kept states stay, a longer trail fills in from now on.
  void set_trail(const Scene& scene);
  const RollingTrail& trail() const { return trail_; }

 private:
  RollingTrail trail_;
  EfficiencyHistory history_;
  StepSchedule logs_;
  FrameBuilder builder_;
  std::uint64_t seed_;          // sim.start.seed, which picks render.highlight's random ones
  Highlight highlight_key_;     // render.highlight as last resolved
  std::vector<int> highlight_;  // ... and its agents
  double others_trail_ = 0;     // render.trail (the kept trail may be longer)
  std::vector<float> velocity_;
};

}  // namespace floc
