#include "pipeline/frame_sink.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>

#include "sim/schedule.h"
#include "sim/serialize.h"

namespace floc {

std::vector<std::int64_t> render_steps(const Scene& scene, double dt) {
  SourceInfo info;
  info.live = true;
  info.dt = dt;
  info.end_time = scene.run.duration;
  struct Null : FrameConsumer {
    void consume(FrameData&&, const RenderSettings&) override {}
  } none;
  const SceneTimeline timeline(scene, dt);
  FrameSink sink(scene, timeline, none);
  sink.start(info);
  std::vector<std::int64_t> steps = sink.samples_.steps();
  steps.insert(steps.end(), sink.frames_.steps().begin(), sink.frames_.steps().end());
  steps.insert(steps.end(), sink.logs_.steps().begin(), sink.logs_.steps().end());
  steps.push_back(static_cast<std::int64_t>(std::llround(scene.run.duration / dt)));
  return StepSchedule(std::move(steps)).steps();
}

FrameSink::FrameSink(const Scene& scene, const SceneTimeline& timeline, FrameConsumer& out)
    : scene_(scene), timeline_(timeline), out_(out) {}

void FrameSink::start(const SourceInfo& info) {
  info_ = info;
  dt_ = info.dt;
  builder_.emplace(info.agents, info.box);
  const double end = scene_.frames.end > 0 ? scene_.frames.end : info.end_time;
  const bool steps = info.exact_steps && dt_ > 0;
  const auto total = steps ? static_cast<std::int64_t>(std::llround(info.end_time / dt_)) : 0;
  for (double t : frame_times(std::min(scene_.frames.start, end), end, scene_.frames.count,
                              scene_.frames.spacing == FrameSpacing::kLog)) {
    if (steps) {
      const std::int64_t k = std::clamp<std::int64_t>(std::llround(t / dt_), 0, total);
      frame_step_.push_back(k);
      frame_time_.push_back(static_cast<double>(k) * dt_);
    } else {
      frame_time_.push_back(t);
    }
  }
  // The trail kept: render.trail, or longer for highlighted agents (trail_window).
  max_trail_ = trail_window(scene_).length;
  for (double t : frame_time_)
    max_trail_ = std::max(max_trail_, trail_window(timeline_.at_time(t)).length);
  // The file's columns any frame is coloured by.
  auto want_column = [&](const RenderSettings& r) {
    if (r.color_mode != ColorMode::kColumn) return;
    const auto at = std::find(info.columns.begin(), info.columns.end(), r.color_column);
    if (at != info.columns.end())
      latest_columns_[r.color_column].first = static_cast<std::size_t>(at - info.columns.begin());
  };
  want_column(scene_.render);
  for (double t : frame_time_) want_column(timeline_.at_time(t).render);
  if (!info.live) return;
  frames_ = StepSchedule(frame_step_);
  std::vector<std::int64_t> sample;
  for (int k = 0; k < frame_count(); ++k)
    for (std::int64_t s : sample_steps(k)) sample.push_back(s);
  samples_ = StepSchedule(std::move(sample));
  if (scene_.render.overlay.plot)
    logs_ = StepSchedule(log_steps(dt_, total, scene_.run.log_per_decade));
}

TrailWindow FrameSink::trail_of(int frame) const {
  return trail_window(timeline_.at_time(frame_time_[static_cast<std::size_t>(frame)]));
}

std::vector<std::int64_t> FrameSink::sample_steps(int frame) const {
  return sample_steps(frame_step_[static_cast<std::size_t>(frame)], trail_of(frame));
}

std::vector<std::int64_t> FrameSink::sample_steps(std::int64_t frame_step,
                                                  const TrailWindow& trail) const {
  std::vector<std::int64_t> steps;
  for (double t :
       trail_times(static_cast<double>(frame_step) * dt_, trail.length, trail.samples, 0.0))
    steps.push_back(std::min<std::int64_t>(frame_step, std::llround(t / dt_)));
  return steps;
}

std::int64_t FrameSink::next_step(std::int64_t step) const {
  if (!info_.live) return kNoStep;
  return std::min({frames_.next(step), samples_.next(step), logs_.next(step)});
}

void FrameSink::observe(const Snapshot& s) {
  if (info_.live) {
    if (samples_.take(s.step)) trail_.push_back(TrailSample::of(s));
    if (logs_.take(s.step)) history_.log(s.time, s.efficiency.value);
    frames_.take(s.step);
    while (next_frame_ < frame_count() &&
           frame_step_[static_cast<std::size_t>(next_frame_)] == s.step)
      emit_live(s);
    return;
  }
  // A file: frames before this state show the previous one.
  Snapshot previous{latest_.step, latest_.time, nullptr, nullptr, latest_efficiency_};
  while (have_latest_ && next_frame_ < frame_count() &&
         frame_time_[static_cast<std::size_t>(next_frame_)] < s.time)
    emit_from_file(previous);
  trail_.push_back(TrailSample::of(s));
  latest_ = trail_.back();
  interleave(*s.velocity, latest_velocity_);
  const auto n = static_cast<std::size_t>(info_.agents);
  for (auto& [name, column] : latest_columns_) {
    column.second.assign(n, std::numeric_limits<float>::quiet_NaN());
    if (s.columns && s.columns->size() >= (column.first + 1) * n)
      for (std::size_t i = 0; i < n; ++i)
        column.second[i] = static_cast<float>((*s.columns)[column.first * n + i]);
  }
  latest_efficiency_ = s.efficiency;
  have_latest_ = true;
  if (info_.efficiency_log.empty()) history_.log(s.time, s.efficiency.value);
  Snapshot now{s.step, s.time, nullptr, nullptr, s.efficiency};
  while (next_frame_ < frame_count() &&
         frame_time_[static_cast<std::size_t>(next_frame_)] <= s.time)
    emit_from_file(now);
}

void FrameSink::emit_live(const Snapshot& now) {
  std::vector<const TrailSample*> trail;
  std::vector<float> age;
  for (std::int64_t step : sample_steps(next_frame_)) {
    const auto it =
        std::lower_bound(trail_.begin(), trail_.end(), step,
                         [](const TrailSample& a, std::int64_t b) { return a.step < b; });
    // Every sample step was shown on the way here (samples_ holds them all).
    trail.push_back(it != trail_.end() ? &*it : &trail_.back());
    age.push_back(static_cast<float>(static_cast<double>(now.step - step) * dt_));
  }
  // The live state's velocities, as the file path keeps them.
  interleave(*now.velocity, latest_velocity_);
  emit(now, std::move(trail), std::move(age));
  // Drop samples no later frame needs (with events, a later frame's longer trail may reach
  // back further).
  if (next_frame_ < frame_count()) {
    std::int64_t keep_from = sample_steps(next_frame_).front();
    if (timeline_.size() > 0)
      keep_from =
          std::min(keep_from, frame_step_[static_cast<std::size_t>(next_frame_)] -
                                  static_cast<std::int64_t>(std::ceil(max_trail_ / dt_)) - 1);
    while (!trail_.empty() && trail_.front().step < keep_from) trail_.pop_front();
  } else {
    trail_.clear();
  }
}

void FrameSink::emit_from_file(const Snapshot& now) {
  // The run's own efficiency series, up to this state.
  const auto& log = info_.efficiency_log;
  while (next_efficiency_ < log.size() && log[next_efficiency_].first <= now.time) {
    history_.log(log[next_efficiency_].first, log[next_efficiency_].second);
    ++next_efficiency_;
  }
  std::vector<const TrailSample*> trail;
  std::vector<float> age;
  // Only states up to `now` (trail_ may hold one newer state, pushed after this frame).
  auto end = trail_.end();
  while (end != trail_.begin() && std::prev(end)->time > now.time) --end;
  bool exact = info_.exact_steps && dt_ > 0;
  if (exact) {
    for (std::int64_t step : sample_steps(now.step, trail_of(next_frame_))) {
      const auto it =
          std::lower_bound(trail_.begin(), end, step,
                           [](const TrailSample& a, std::int64_t b) { return a.step < b; });
      if (it == end || it->step != step) {
        exact = false;
        break;
      }
      trail.push_back(&*it);
      age.push_back(static_cast<float>(static_cast<double>(now.step - step) * dt_));
    }
  }
  if (!exact) {
    // The stored states in the trail window nearest to the wanted sample times.
    trail.clear();
    age.clear();
    const TrailWindow f = trail_of(next_frame_);
    const double trail_length = f.length;
    const double window_start = now.time - trail_length * (1 + 1e-9) - 1e-12;
    for (double t : trail_times(now.time, trail_length, f.samples, -1e300)) {
      const TrailSample* best = nullptr;
      for (auto it = trail_.begin(); it != end; ++it) {
        if (it->time < window_start) continue;
        if (!best || std::abs(it->time - t) < std::abs(best->time - t)) best = &*it;
      }
      if (best && (trail.empty() || trail.back() != best) &&
          (trail.empty() || best->time > trail.back()->time)) {
        trail.push_back(best);
        age.push_back(static_cast<float>(now.time - best->time));
      }
    }
    if (trail_length > 0 && f.samples >= 2 &&
        static_cast<int>(trail.size()) < std::max(2, f.samples / 2)) {
      ++coarse_frames_;
      if (!warned_coarse_) {
        std::cerr << "floc: warning: the trajectory has only " << trail.size()
                  << " state(s) in the " << trail_length
                  << " s trail window of the frame at t = " << now.time
                  << " s (render.trail_samples = " << scene_.frames.trail_samples
                  << "): trails are drawn from what is there\n";
        warned_coarse_ = true;
      }
    }
  }
  emit(now, std::move(trail), std::move(age));
  // Keep only what a later frame may still need: the window of the newest state on.
  const double slack = dt_ > 0 ? 2 * dt_ : 0.0;
  const double keep_from = latest_.time - max_trail_ * (1 + 1e-9) - slack - 1e-12;
  while (trail_.size() > 1 && trail_.front().time < keep_from) trail_.pop_front();
}

void FrameSink::emit(const Snapshot& now, std::vector<const TrailSample*> trail,
                     std::vector<float> age) {
  // The curve is thinned against the plot's time axis (floc serve knows it from the start).
  const double axis = scene_.render.overlay.plot_t_max;
  history_.add_frame(now.time, now.efficiency.value, axis > 0 ? axis : info_.end_time);
  FrameInputs in;
  in.time = now.time;
  in.efficiency = now.efficiency;
  in.trail = std::move(trail);
  in.age = std::move(age);
  in.velocity = &latest_velocity_;
  // Live sources: the model as the events left it at this frame; files: what they say.
  in.parameters =
      info_.live && timeline_.size() > 0
          ? parameter_text(
                timeline_.at_time(frame_time_[static_cast<std::size_t>(next_frame_)]).sim)
          : info_.parameters;
  ++next_frame_;
  // Events that change camera.*, overlay.* and render.* keys take effect at the first frame
  // whose state is at or after their time.
  const Scene& in_force = timeline_.at_time(now.time);
  in.coloring = AgentColoring::of(in_force.render, in_force.sim.model.cutoff);
  if (in_force.render.color_mode == ColorMode::kColumn) {
    const auto column = latest_columns_.find(in_force.render.color_column);
    if (column != latest_columns_.end()) in.column = &column->second.second;
  }
  in.highlight =
      highlighted_agents(in_force.render.highlight, info_.agents, in_force.sim.start.seed);
  in.others_trail = in_force.frames.trail;
  in.view = in_force.render.camera.frame;
  out_.consume(builder_->build(in, history_), in_force.render);
}

void FrameSink::finish(JobEnd end) {
  if (end != JobEnd::kComplete || info_.live || !have_latest_) return;
  // Frames after the file's last state show that state.
  Snapshot last{latest_.step, latest_.time, nullptr, nullptr, latest_efficiency_};
  while (next_frame_ < frame_count()) emit_from_file(last);
}

std::string FrameSink::save() {
  ByteWriter w;
  w.put<std::int32_t>(next_frame_);
  w.put<std::uint64_t>(frames_.cursor());
  w.put<std::uint64_t>(samples_.cursor());
  w.put<std::uint64_t>(logs_.cursor());
  w.put<std::uint64_t>(trail_.size());
  for (const TrailSample& s : trail_) {
    w.put(s.step);
    w.put(s.time);
    w.put_vector(s.position);
  }
  w.put_vector(history_.t());
  w.put_vector(history_.e());
  return w.take();
}

void FrameSink::restore(const std::string& saved) {
  ByteReader r(saved);
  next_frame_ = r.get<std::int32_t>();
  const auto frames = r.get<std::uint64_t>(), samples = r.get<std::uint64_t>(),
             logs = r.get<std::uint64_t>();
  trail_.clear();
  const auto count = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < count; ++k) {
    TrailSample s;
    s.step = r.get<std::int64_t>();
    s.time = r.get<double>();
    s.position = r.get_vector<float>();
    trail_.push_back(std::move(s));
  }
  std::vector<double> t = r.get_vector<double>();
  std::vector<double> e = r.get_vector<double>();
  history_.assign(std::move(t), std::move(e));
  if (next_frame_ < 0 || next_frame_ > frame_count() || !frames_.set_cursor(frames) ||
      !samples_.set_cursor(samples) || !logs_.set_cursor(logs))
    throw std::invalid_argument("checkpoint does not fit this scene's frames");
}

SinkReport FrameSink::report() const {
  SinkReport r;
  if (!info_.live) r.fields.push_back({"coarse_trail_frames", std::int64_t{coarse_frames_}});
  return r;
}

std::string FrameSink::progress_detail() const {
  return "frame " + std::to_string(next_frame_) + "/" + std::to_string(frame_count());
}

}  // namespace floc
