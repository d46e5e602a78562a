#include "pipeline/file_source.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "pipeline/live_source.h"
#include "pipeline/run_info.h"

namespace floc {

FileSource::FileSource(const std::string& path, double dt) : path_(path), dt_(dt) {
  auto reader = open_trajectory(path, dt);
  const TrajectoryHeader& h = reader->header();
  TrajectoryFrame frame;
  std::vector<double> times;
  while (reader->next(frame)) {
    times.push_back(frame.time);
    last_time_ = frame.time;
    ++frames_;
  }
  velocities_ = h.velocities;
  spacing_ = spacing_of(times);
  first_time_ = times.empty() ? 0 : times.front();
  // What was assumed about the file, said once.
  if (h.velocities == "displacement")
    std::cerr << "floc: warning: " << path
              << " has no velocities: they are taken from the displacement between stored "
                 "states (minimum image), for E(t) and the heading colours\n";
  else if (h.velocities == "none")
    std::cerr << "floc: warning: " << path
              << " holds one state and no velocities: headings are unknown (grey) and the "
                 "E(t) plot is left out\n";
  else if (h.velocities == "momenta")
    std::cerr << "floc: warning: " << path
              << " has momenta but no masses: the velocities are the momenta (masses taken "
                 "as 1)\n";
  if (h.times_from_steps && !(dt > 0) && frames_ > 1)
    std::cerr << "floc: warning: " << path << " has no times ("
              << (h.format == "lammps" ? "ITEM: TIME" : "Time=")
              << "): t is the step number in seconds; give the seconds per step with --dt\n";
  format_ = h.format;
  info_.live = false;
  info_.dt = h.dt;
  info_.exact_steps = h.has_steps && h.dt > 0;
  info_.agents = h.agents;
  info_.box = h.box;
  info_.speed = h.speed;
  info_.end_time = last_time_;
  info_.efficiency_log = h.efficiency_log;
  info_.columns = h.columns;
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
}

FileSource::Spacing FileSource::spacing_of(const std::vector<double>& t) {
  if (t.size() < 3) return Spacing::kOther;
  // Linear: every interval within 1% of the mean; log: every ratio within 1% of the mean.
  const double mean = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  bool linear = mean > 0, log = t.front() > 0;
  const double ratio =
      log ? std::pow(t.back() / t.front(), 1.0 / static_cast<double>(t.size() - 1)) : 0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    linear = linear && std::abs((t[k] - t[k - 1]) - mean) <= 0.01 * mean;
    log = log && std::abs(t[k] / t[k - 1] - ratio) <= 0.01 * (ratio - 1);
  }
  return linear ? Spacing::kLinear : log ? Spacing::kLog : Spacing::kOther;
}

void FileSource::fit_scene(Scene& scene) const {
  OverlaySettings& o = scene.render.overlay;
  if (velocities_ == "none") o.plot = false;
  // A file floc wrote keeps its own scene's plot (a re-render is the same movie). Others: the
  // plot's time axis as the states are spaced, over their times, unless the scene says.
  if (!scene_toml_.empty()) return;
  auto given = [&](const char* key) {
    return std::find(scene.given.begin(), scene.given.end(), key) != scene.given.end();
  };
  if (!given("overlay.time_axis") && spacing_ != Spacing::kOther)
    o.plot_time_axis = spacing_ == Spacing::kLinear ? TimeAxis::kLinear : TimeAxis::kLog;
  if (!given("overlay.plot_t_min") && (o.plot_time_axis == TimeAxis::kLinear || first_time_ > 0) &&
      first_time_ < last_time_)
    o.plot_t_min = first_time_;
  if (!given("overlay.plot_t_max") && last_time_ > o.plot_t_min) o.plot_t_max = last_time_;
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
    Snapshot snap{
        frame.step,    frame.time, &frame.position, &frame.velocity, efficiency_of(frame.velocity),
        &frame.columns};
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
