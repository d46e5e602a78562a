#pragma once
// The scene's [[events]] resolved once: the scene in force at every step (or time) of a run.
// The source applies the model of the scene in force, the frame maker takes each frame's
// trail length and text block from it, the recorder each frame's camera and overlay: they
// all ask this one timeline instead of applying the events themselves.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "pipeline/step_schedule.h"
#include "scene/scene.h"

namespace floc {

class SceneTimeline {
 public:
  /// Applies every event of `scene` in order, each on top of those before it (as the scene
  /// was validated when read); `dt` maps event times to the steps they take effect at
  /// (event_step). Throws SceneError, as apply_changes does.
  SceneTimeline(const Scene& scene, double dt);

  /// How many events there are.
  std::size_t size() const { return steps_.size(); }
  /// The scene after the first `applied` events (0: the scene as written). Its own event
  /// list is empty: it is the settings in force, not a schedule.
  const Scene& after(std::size_t applied) const { return scenes_[applied]; }

  /// How many events have taken effect by step `step` (event step <= step).
  std::size_t applied_at_step(std::int64_t step) const;
  /// How many events have taken effect by time `t` (event time <= t), for sources whose
  /// states have times but no step numbers.
  std::size_t applied_at_time(double t) const;
  const Scene& at_step(std::int64_t step) const { return after(applied_at_step(step)); }
  const Scene& at_time(double t) const { return after(applied_at_time(t)); }

  /// The step event `k` takes effect at.
  std::int64_t event_step(std::size_t k) const { return steps_[k]; }
  /// The step of the first event after the first `applied`; kNoStep when none is left.
  std::int64_t next_event_step(std::size_t applied) const {
    return applied < steps_.size() ? steps_[applied] : kNoStep;
  }

 private:
  std::vector<Scene> scenes_;        // size() + 1: the scene before and after each event
  std::vector<std::int64_t> steps_;  // per event
  std::vector<double> times_;        // per event
};

}  // namespace floc
