#include "pipeline/file_source.h"

#include <cmath>
#include <cstdio>

#include "pipeline/live_source.h"
#include "pipeline/run_info.h"

namespace floc {

FileSource::FileSource(const std::string& path, double dt) : path_(path), dt_(dt) {
  auto reader = open_trajectory(path, dt);
  const TrajectoryHeader& h = reader->header();
  TrajectoryFrame frame;
  double first = 0;
  while (reader->next(frame)) {
    if (frames_ == 0) first = frame.time;
    last_time_ = frame.time;
    ++frames_;
  }
  format_ = h.format;
  info_.live = false;
  info_.dt = h.dt;
  info_.exact_steps = h.has_steps && h.dt > 0;
  info_.agents = h.agents;
  info_.box = h.box;
  info_.speed = h.speed;
  info_.end_time = last_time_;
  info_.efficiency_log = h.efficiency_log;
  info_.description = "trajectory " + path + " (" + h.format + ")";
  scene_toml_ = h.scene_toml;
  if (!h.scene_toml.empty()) {
    try {
      const Scene written = parse_scene(h.scene_toml, path + " (its floc_scene)");
      info_.parameters = parameter_text(written.sim);
      if (info_.speed <= 0) info_.speed = written.sim.model.speed;
    } catch (const SceneError&) {
      // A scene from another floc version: show what the file itself says.
    }
  }
  if (info_.parameters.empty()) {
    char box[32];
    std::snprintf(box, sizeof box, "%g m", h.box);
    info_.parameters = {{"N", std::to_string(h.agents)}, {"L", box}};
  }
  (void)first;
}

Efficiency FileSource::efficiency_of(const Vec3Array& v) const {
  if (info_.speed > 0) return efficiency(v, info_.speed);
  // v0 unknown: E normalised by the mean speed, |sum v| / sum |v|.
  double speed_sum = 0;
  for (std::size_t i = 0; i < v.x.size(); ++i)
    speed_sum += std::sqrt(v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]);
  const double mean = speed_sum / static_cast<double>(std::max<std::size_t>(1, v.x.size()));
  return mean > 0 ? efficiency(v, mean) : Efficiency{};
}

JobEnd FileSource::run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
                       const std::function<void(double, double)>& on_progress,
                       const std::function<void()>& /*safe_point*/) {
  auto reader = open_trajectory(path_, dt_);
  TrajectoryFrame frame;
  const double span = std::max(info_.end_time, 1e-300);
  while (reader->next(frame)) {
    Snapshot snap{frame.step, frame.time, &frame.position, &frame.velocity,
                  efficiency_of(frame.velocity)};
    for (Sink* s : sinks) s->observe(snap);
    ++shown_;
    last_e_ = snap.efficiency.value;
    on_progress(frame.time / span, frame.time);
    if (!keep_going()) {
      if (shown_ == frames_) break;
      char buf[96];
      std::snprintf(buf, sizeof buf, "stopped at t = %g s (frame %lld of %lld)", frame.time,
                    static_cast<long long>(shown_), static_cast<long long>(frames_));
      message_ = buf;
      return JobEnd::kInterrupted;
    }
  }
  return JobEnd::kComplete;
}

RunFields FileSource::report() const {
  return {{"trajectory", path_},
          {"trajectory_format", format_},
          {"trajectory_frames", static_cast<std::int64_t>(frames_)},
          {"simulated_time", last_time_},
          {"final_efficiency", last_e_}};
}

std::string FileSource::summary() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%lld states of %s, t = %g s, E = %g",
                static_cast<long long>(shown_), format_.c_str(), last_time_, last_e_);
  return buf;
}

}  // namespace floc
