#include "app/frame_sink.h"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "app/live_source.h"
#include "sim/schedule.h"
#include "sim/serialize.h"

namespace floc {

std::vector<std::int64_t> render_steps(const Scene& scene, double dt) {
  SourceInfo info;
  info.live = true;
  info.dt = dt;
  info.end_time = scene.run.duration;
  struct Null : FrameConsumer {
    void consume(FrameData&&) override {}
  } none;
  FrameSink sink(scene, none);
  sink.start(info);
  std::vector<std::int64_t> steps;
  for (std::size_t k = 0; k < sink.frame_step_.size(); ++k)
    for (std::int64_t s : sink.sample_steps(static_cast<int>(k))) steps.push_back(s);
  steps.insert(steps.end(), sink.frame_step_.begin(), sink.frame_step_.end());
  steps.insert(steps.end(), sink.log_step_.begin(), sink.log_step_.end());
  steps.push_back(static_cast<std::int64_t>(std::llround(scene.run.duration / dt)));
  std::sort(steps.begin(), steps.end());
  steps.erase(std::unique(steps.begin(), steps.end()), steps.end());
  return steps;
}

FrameSink::FrameSink(const Scene& scene, FrameConsumer& out) : scene_(scene), out_(out) {}

void FrameSink::start(const SourceInfo& info) {
  info_ = info;
  dt_ = info.dt;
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
  if (info.live && scene_.render.overlay.plot)
    log_step_ = log_steps(dt_, total, scene_.run.log_per_decade);
  // Events may change render.trail and the model parameters of the text block: each frame
  // then has its own (only when some event does).
  max_trail_ = scene_.frames.trail;
  if (!scene_.events.empty()) {
    Scene now = scene_;
    now.events.clear();
    std::size_t applied = 0;
    for (double t : frame_time_) {
      bool changed = false;
      while (applied < scene_.events.size() && scene_.events[applied].time <= t) {
        now = apply_changes(now, scene_.events[applied++].set, scene_.file);
        changed = true;
      }
      frame_trail_.push_back(now.frames.trail);
      max_trail_ = std::max(max_trail_, now.frames.trail);
      if (info.live && (changed || frame_parameters_.empty()))
        frame_parameters_.push_back(parameter_text(now.sim));
      else if (info.live)
        frame_parameters_.push_back(frame_parameters_.back());
    }
  }
}

double FrameSink::trail_of(int frame) const {
  return frame_trail_.empty() ? scene_.frames.trail : frame_trail_[static_cast<std::size_t>(frame)];
}

std::vector<std::int64_t> FrameSink::sample_steps(int frame) const {
  return sample_steps(frame_step_[static_cast<std::size_t>(frame)], trail_of(frame));
}

std::vector<std::int64_t> FrameSink::sample_steps(std::int64_t frame_step, double trail) const {
  std::vector<std::int64_t> steps;
  for (double t :
       trail_times(static_cast<double>(frame_step) * dt_, trail, scene_.frames.trail_samples, 0.0))
    steps.push_back(std::min<std::int64_t>(frame_step, std::llround(t / dt_)));
  return steps;
}

void FrameSink::queue_samples_up_to(std::int64_t step) const {
  // Frames are queued in order, each once the longest trail of any frame would reach back
  // to `step`: its samples all lie after the frame before the one just emitted (its window
  // opened after that frame), so none is missed.
  const auto reach = static_cast<std::int64_t>(std::ceil(max_trail_ / dt_)) + 1;
  while (frames_queued_ < frame_count()) {
    if (frame_step_[static_cast<std::size_t>(frames_queued_)] - reach > step) break;
    const auto steps = sample_steps(frames_queued_);
    for (std::int64_t s : steps) pending_.insert(s);
    ++frames_queued_;
  }
}

std::int64_t FrameSink::next_step(std::int64_t step) const {
  if (!info_.live) return kNoStep;
  std::int64_t r = kNoStep;
  if (next_frame_ < frame_count()) {
    queue_samples_up_to(frame_step_[static_cast<std::size_t>(next_frame_)]);
    r = frame_step_[static_cast<std::size_t>(next_frame_)];
  }
  if (auto it = pending_.lower_bound(step); it != pending_.end()) r = std::min(r, *it);
  const auto log = std::lower_bound(log_step_.begin() + static_cast<std::ptrdiff_t>(next_log_),
                                    log_step_.end(), step);
  if (log != log_step_.end()) r = std::min(r, *log);
  return r;
}

FrameSink::Sample FrameSink::sample_of(const Snapshot& s) {
  Sample out{s.step, s.time, {}};
  interleave(*s.position, out.position);
  return out;
}

void FrameSink::add_history(double t, double e) {
  if (history_t_.empty() || t > history_t_.back()) {
    history_t_.push_back(t);
    history_e_.push_back(e);
  }
}

void FrameSink::observe(const Snapshot& s) {
  if (info_.live) {
    while (!pending_.empty() && *pending_.begin() < s.step) pending_.erase(pending_.begin());
    if (!pending_.empty() && *pending_.begin() == s.step) {
      samples_.push_back(sample_of(s));
      pending_.erase(pending_.begin());
    }
    while (next_log_ < log_step_.size() && log_step_[next_log_] < s.step) ++next_log_;
    if (next_log_ < log_step_.size() && log_step_[next_log_] == s.step) {
      add_history(s.time, s.efficiency.value);
      ++next_log_;
    }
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
  samples_.push_back(sample_of(s));
  latest_ = samples_.back();
  interleave(*s.velocity, latest_velocity_);
  latest_efficiency_ = s.efficiency;
  have_latest_ = true;
  if (info_.efficiency_log.empty()) add_history(s.time, s.efficiency.value);
  Snapshot now{s.step, s.time, nullptr, nullptr, s.efficiency};
  while (next_frame_ < frame_count() &&
         frame_time_[static_cast<std::size_t>(next_frame_)] <= s.time)
    emit_from_file(now);
}

void FrameSink::emit_live(const Snapshot& now) {
  const auto steps = sample_steps(next_frame_);
  std::vector<const Sample*> trail;
  std::vector<float> age;
  for (std::int64_t step : steps) {
    const auto it = std::lower_bound(samples_.begin(), samples_.end(), step,
                                     [](const Sample& a, std::int64_t b) { return a.step < b; });
    // Every sample step was recorded on the way here (queue_samples_up_to).
    trail.push_back(it != samples_.end() ? &*it : &samples_.back());
    age.push_back(static_cast<float>(static_cast<double>(now.step - step) * dt_));
  }
  // The live state's velocities, as the file path keeps them.
  interleave(*now.velocity, latest_velocity_);
  emit(now, trail, age);
  // Drop samples no later frame needs.
  if (next_frame_ < frame_count()) {
    std::int64_t keep_from = sample_steps(next_frame_).front();
    if (!frame_trail_.empty())  // a later frame's longer trail may reach back further
      keep_from =
          std::min(keep_from, frame_step_[static_cast<std::size_t>(next_frame_)] -
                                  static_cast<std::int64_t>(std::ceil(max_trail_ / dt_)) - 1);
    while (!samples_.empty() && samples_.front().step < keep_from) samples_.pop_front();
  } else {
    samples_.clear();
  }
}

void FrameSink::emit_from_file(const Snapshot& now) {
  // The run's own efficiency series, up to this state.
  const auto& log = info_.efficiency_log;
  while (next_efficiency_ < log.size() && log[next_efficiency_].first <= now.time) {
    add_history(log[next_efficiency_].first, log[next_efficiency_].second);
    ++next_efficiency_;
  }
  std::vector<const Sample*> trail;
  std::vector<float> age;
  // Only states up to `now` (samples_ may hold one newer state, pushed after this frame).
  auto end = samples_.end();
  while (end != samples_.begin() && std::prev(end)->time > now.time) --end;
  bool exact = info_.exact_steps && dt_ > 0;
  if (exact) {
    for (std::int64_t step : sample_steps(now.step, trail_of(next_frame_))) {
      const auto it = std::lower_bound(samples_.begin(), end, step,
                                       [](const Sample& a, std::int64_t b) { return a.step < b; });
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
    const FrameSettings& f = scene_.frames;
    const double trail_length = trail_of(next_frame_);
    const double window_start = now.time - trail_length * (1 + 1e-9) - 1e-12;
    for (double t : trail_times(now.time, trail_length, f.trail_samples, -1e300)) {
      const Sample* best = nullptr;
      for (auto it = samples_.begin(); it != end; ++it) {
        if (it->time < window_start) continue;
        if (!best || std::abs(it->time - t) < std::abs(best->time - t)) best = &*it;
      }
      if (best && (trail.empty() || trail.back() != best) &&
          (trail.empty() || best->time > trail.back()->time)) {
        trail.push_back(best);
        age.push_back(static_cast<float>(now.time - best->time));
      }
    }
    if (trail_length > 0 && f.trail_samples >= 2 &&
        static_cast<int>(trail.size()) < std::max(2, f.trail_samples / 2)) {
      ++coarse_frames_;
      if (!warned_coarse_) {
        std::cerr << "floc: warning: the trajectory has only " << trail.size()
                  << " state(s) in the " << trail_length
                  << " s trail window of the frame at t = " << now.time
                  << " s (render.trail_samples = " << f.trail_samples
                  << "): trails are drawn from what is there\n";
        warned_coarse_ = true;
      }
    }
  }
  emit(now, trail, age);
  // Keep only what a later frame may still need: the window of the newest state on.
  const double slack = dt_ > 0 ? 2 * dt_ : 0.0;
  const double keep_from = latest_.time - max_trail_ * (1 + 1e-9) - slack - 1e-12;
  while (samples_.size() > 1 && samples_.front().time < keep_from) samples_.pop_front();
}

void FrameSink::emit(const Snapshot& now, const std::vector<const Sample*>& trail,
                     const std::vector<float>& age) {
  FrameData frame;
  const auto n = static_cast<std::size_t>(info_.agents);
  const std::size_t S = trail.size();
  frame.time = now.time;
  frame.box = info_.box;
  frame.agents = info_.agents;
  frame.samples = static_cast<int>(S);
  frame.trail.resize(n * S * 3);
  frame.trail_age = age;
  for (std::size_t s = 0; s < S; ++s) {
    const std::vector<float>& p = trail[s]->position;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t c = 0; c < 3; ++c) frame.trail[(i * S + s) * 3 + c] = p[3 * i + c];
  }
  frame.velocity = latest_velocity_;
  frame.efficiency = now.efficiency.value;
  frame.heading = now.efficiency.heading;
  // The plot's curve: the logged points plus the frames, thinned so it stays small.
  const double t = frame.time;
  const double span = info_.end_time;
  if (history_t_.empty() || (t > history_t_.back() && (t >= 1.002 * history_t_.back() ||
                                                       t - history_t_.back() >= 1e-3 * span))) {
    history_t_.push_back(t);
    history_e_.push_back(now.efficiency.value);
  }
  frame.history_t = history_t_;
  frame.history_e = history_e_;
  if (frame.history_t.empty() || frame.history_t.back() < t) {
    frame.history_t.push_back(t);
    frame.history_e.push_back(now.efficiency.value);
  }
  frame.parameters = frame_parameters_.empty()
                         ? info_.parameters
                         : frame_parameters_[static_cast<std::size_t>(next_frame_)];
  ++next_frame_;
  out_.consume(std::move(frame));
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
  w.put<std::int32_t>(frames_queued_);
  w.put<std::uint64_t>(next_log_);
  w.put_vector(std::vector<std::int64_t>(pending_.begin(), pending_.end()));
  w.put<std::uint64_t>(samples_.size());
  for (const Sample& s : samples_) {
    w.put(s.step);
    w.put(s.time);
    w.put_vector(s.position);
  }
  w.put_vector(history_t_);
  w.put_vector(history_e_);
  return w.take();
}

void FrameSink::restore(const std::string& saved) {
  ByteReader r(saved);
  next_frame_ = r.get<std::int32_t>();
  frames_queued_ = r.get<std::int32_t>();
  next_log_ = static_cast<std::size_t>(r.get<std::uint64_t>());
  const auto pending = r.get_vector<std::int64_t>();
  pending_ = std::set<std::int64_t>(pending.begin(), pending.end());
  samples_.clear();
  const auto count = r.get<std::uint64_t>();
  for (std::uint64_t k = 0; k < count; ++k) {
    Sample s;
    s.step = r.get<std::int64_t>();
    s.time = r.get<double>();
    s.position = r.get_vector<float>();
    samples_.push_back(std::move(s));
  }
  history_t_ = r.get_vector<double>();
  history_e_ = r.get_vector<double>();
  if (next_frame_ < 0 || next_frame_ > frame_count() || frames_queued_ < next_frame_ ||
      frames_queued_ > frame_count() || next_log_ > log_step_.size())
    throw std::invalid_argument("checkpoint does not fit this scene's frames");
}

SinkReport FrameSink::report() const {
  SinkReport r;
  if (!info_.live) r.fields.push_back({"coarse_trail_frames", std::to_string(coarse_frames_)});
  return r;
}

std::string FrameSink::progress_detail() const {
  return "frame " + std::to_string(next_frame_) + "/" + std::to_string(frame_count());
}

}  // namespace floc
