#include "pipeline/scene_timeline.h"

#include <algorithm>

namespace floc {

SceneTimeline::SceneTimeline(const Scene& scene, double dt) {
  Scene now = scene;
  now.events.clear();
  scenes_.push_back(now);
  for (const SceneEvent& e : scene.events) {
    now = apply_changes(now, e.set, scene.file);
    scenes_.push_back(now);
    steps_.push_back(dt > 0 ? floc::event_step(e.time, dt) : 0);
    times_.push_back(e.time);
  }
}

std::size_t SceneTimeline::applied_at_step(std::int64_t step) const {
  return static_cast<std::size_t>(std::upper_bound(steps_.begin(), steps_.end(), step) -
                                  steps_.begin());
}

std::size_t SceneTimeline::applied_at_time(double t) const {
  return static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) -
                                  times_.begin());
}

}  // namespace floc
