#include "python/live_simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "app/start_state.h"
#include "io/checkpoint.h"
#include "pipeline/live_source.h"
#include "pipeline/scene_timeline.h"

namespace floc::python {

namespace {

using Clock = std::chrono::steady_clock;

// How long the stepping runs between looks at keep_going (a Ctrl-C waits at most this).
constexpr double kCheckSeconds = 0.05;
// How long one stretch without the interpreter's lock aims to take.
constexpr double kStretchSeconds = 0.02;

// Headings follow the velocities (the last one kept where |v| = 0), as the model keeps them.
void headings_of(const Vec3Array& v, Vec3Array& heading) {
  for (std::size_t i = 0; i < v.x.size(); ++i) {
    const double s = std::sqrt(v.x[i] * v.x[i] + v.y[i] * v.y[i] + v.z[i] * v.z[i]);
    if (s > 0) {
      heading.x[i] = v.x[i] / s;
      heading.y[i] = v.y[i] / s;
      heading.z[i] = v.z[i] / s;
    }
  }
}

}  // namespace

LiveSimulation::LiveSimulation(const Scene& scene, const KeepGoing& keep_going,
                               const Unlocked& unlocked)
    : scene_(scene), now_(scene) {
  now_.events.clear();
  check_fits_in_memory(scene, false);
  check_color_columns(scene, nullptr, "");
  sim_ = start_simulation(scene);
  for (const SceneEvent& e : scene.events)
    event_steps_.push_back(event_step(e.time, scene.sim.integrator.dt));
  // An ordered start is equilibrated as `floc run` does it, stopping when asked to.
  StepStatus status;
  auto last = Clock::now();
  bool stopped = false;
  unlocked([&] {
    status = sim_->equilibrate([&](double) {
      if (std::chrono::duration<double>(Clock::now() - last).count() < kCheckSeconds) return true;
      last = Clock::now();
      stopped = !keep_going();
      return !stopped;
    });
  });
  if (stopped) throw Stopped();
  if (!status.ok) throw NonFiniteError(status.message());
  frames_ = std::make_unique<LiveFrames>(now_);
  frames_->observe(*sim_);
}

std::unique_ptr<LiveSimulation> LiveSimulation::from_checkpoint(const std::string& path) {
  const CheckpointSections sections = read_checkpoint(path);
  const JobRecord record = read_job_record(sections, path);
  const auto source = sections.find("source");
  if (source == sections.end())
    throw CheckpointError(path + ": the checkpoint holds no simulation state");
  std::unique_ptr<LiveSimulation> s(new LiveSimulation());
  s->scene_ = parse_scene(record.scene_toml, path);
  s->scene_.name = record.name;
  s->scene_.file = record.file;
  const SceneTimeline timeline(s->scene_, s->scene_.sim.integrator.dt);
  const LiveSource::Section saved = LiveSource::read_section(source->second, timeline);
  s->sim_ = start_simulation(s->scene_, false);
  s->applied_ = saved.events_applied;
  s->now_ = timeline.after(s->applied_);
  for (const SceneEvent& e : s->scene_.events)
    s->event_steps_.push_back(event_step(e.time, s->scene_.sim.integrator.dt));
  s->sim_->set_model(s->now_.sim.model);
  s->sim_->restore_state(saved.state);
  s->frames_ = std::make_unique<LiveFrames>(s->now_);
  s->frames_->observe(*s->sim_);
  return s;
}

void LiveSimulation::apply_due_events() {
  bool changed = false;
  while (applied_ < event_steps_.size() && event_steps_[applied_] <= sim_->step()) {
    const double trail = now_.frames.trail;
    now_ = apply_changes(now_, scene_.events[applied_].set, scene_.file);
    if (now_.frames.trail != trail) frames_->set_trail(now_);
    ++applied_;
    changed = true;
  }
  if (changed) sim_->set_model(now_.sim.model);
}

bool LiveSimulation::advance_to(std::int64_t target, const KeepGoing& keep_going,
                                const Unlocked& unlocked) {
  auto last_check = Clock::now();
  apply_due_events();
  while (sim_->step() < target) {
    const std::int64_t step = sim_->step();
    std::int64_t to = std::min(target, frames_->next_due(step));
    if (applied_ < event_steps_.size()) to = std::min(to, event_steps_[applied_]);
    to = std::min(to, step + chunk_);
    StepStatus status;
    const auto begin = Clock::now();
    if (to - step == 1) {
      status = sim_->advance(1);  // one step is shorter than handing the lock over
    } else {
      unlocked([&] { status = sim_->advance(to - step); });
    }
    const auto end = Clock::now();
    // The stretch grows towards kStretchSeconds, so a long run hands the lock back rarely.
    const double took = std::chrono::duration<double>(end - begin).count();
    if (to - step == chunk_ && took < kStretchSeconds / 2) chunk_ *= 2;
    if (took > kStretchSeconds && chunk_ > 1) chunk_ /= 2;
    frames_->observe(*sim_);
    if (!status.ok) throw NonFiniteError(status.message());
    apply_due_events();
    if (std::chrono::duration<double>(end - last_check).count() > kCheckSeconds) {
      last_check = end;
      if (!keep_going()) return false;
    }
  }
  return true;
}

std::int64_t LiveSimulation::step_of(double time) const {
  return std::llround(time / scene_.sim.integrator.dt);
}

void LiveSimulation::set(const std::string& key, const std::string& toml_value) {
  const TrailWindow before = trail_window(now_);
  const double others = now_.frames.trail;
  Scene next = apply_changes(now_, {{key, toml_value}}, "Simulation.set", true);
  check_color_columns(next, nullptr, "");
  sim_->set_model(next.sim.model);
  now_ = std::move(next);
  const TrailWindow after = trail_window(now_);
  if (after.length != before.length || after.samples != before.samples ||
      now_.frames.trail != others)
    frames_->set_trail(now_);
}

void LiveSimulation::set_positions(const Vec3Array& position) {
  AgentState state = sim_->state();
  state.position = position;
  sim_->set_state(state);
  // The trail does not jump from the old places to the new.
  frames_->trail().reset(trail_window(now_).length);
  frames_->observe(*sim_);
}

void LiveSimulation::set_velocities(const Vec3Array& velocity) {
  AgentState state = sim_->state();
  state.velocity = velocity;
  headings_of(state.velocity, state.heading);
  sim_->set_state(state);
}

void LiveSimulation::save_checkpoint(const std::string& path) const {
  // The scene in force now, live changes included, and the events still to come.
  Scene saved = now_;
  saved.events.assign(scene_.events.begin() + static_cast<std::ptrdiff_t>(applied_),
                      scene_.events.end());
  write_complete_run_checkpoint(path, saved, *sim_, 0);
}

RenderSettings LiveSimulation::render_settings() const {
  RenderSettings settings = now_.render;
  if (settings.overlay.plot_t_max <= 0) settings.overlay.plot_t_max = now_.run.duration;
  return settings;
}

}  // namespace floc::python
