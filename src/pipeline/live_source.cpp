#include "pipeline/live_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "pipeline/progress.h"
#include "pipeline/run_info.h"
#include "sim/serialize.h"

namespace floc {

namespace {

// An ordered start's equilibration (nothing for other starts), with its own progress line.
StepStatus equilibrate_with_progress(Simulation& sim, bool quiet, std::int64_t& steps,
                                     const std::function<bool()>& keep_going,
                                     const std::function<void()>& safe_point) {
  const StartParams& start = sim.config().start;
  steps = start.state == StartState::kOrdered
              ? static_cast<std::int64_t>(
                    std::llround(start.equilibration / sim.config().integrator.dt))
              : 0;
  if (steps == 0) return {};
  const auto begin = std::chrono::steady_clock::now();
  Progress progress("equilibrate", quiet);
  const StepStatus status = sim.equilibrate([&](double fraction) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
    char detail[64];
    std::snprintf(detail, sizeof detail, "t = %.6g s", sim.time());
    progress.update(fraction, detail,
                    fraction * static_cast<double>(steps) / std::max(seconds, 1e-9), "steps/s");
    const bool go = keep_going();
    if (go) safe_point();
    return go;
  });
  progress.done();
  return status;
}

}  // namespace

LiveSource::LiveSource(Simulation& sim, const Scene& scene, const SceneTimeline& timeline,
                       bool quiet)
    : timeline_(timeline), sim_(sim), scene_(scene), quiet_(quiet) {
  const double dt = scene.sim.integrator.dt;
  total_steps_ = static_cast<std::int64_t>(std::llround(scene.run.duration / dt));
  info_.live = true;
  info_.dt = dt;
  info_.exact_steps = true;
  info_.agents = scene.sim.model.agents;
  info_.box = scene.sim.model.box;
  info_.speed = scene.sim.model.speed;
  info_.end_time = scene.run.duration;
  info_.parameters = parameter_text(scene.sim);
  info_.description = "simulation";
}

void LiveSource::apply_due_events() {
  const std::size_t due = timeline_.applied_at_step(sim_.step());
  if (due <= events_applied_) return;
  events_applied_ = due;
  sim_.set_model(timeline_.after(due).sim.model);
}

JobEnd LiveSource::run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
                       const std::function<void(double, double)>& on_progress,
                       const std::function<void()>& safe_point) {
  if (!restored_) resume_from_ = std::max<std::int64_t>(0, sim_.step());
  status_ = equilibrate_with_progress(sim_, quiet_, equilibration_steps_, keep_going, safe_point);
  if (!status_.ok) return status_.stopped ? JobEnd::kInterrupted : JobEnd::kNonFinite;
  auto stop_here = [&] {
    status_.ok = false;
    status_.stopped = true;
    status_.time = sim_.time();
    status_.step = sim_.step();
    return JobEnd::kInterrupted;
  };
  // Steps between checks for progress and signals: about a millisecond at N = 200.
  constexpr std::int64_t kChunk = 20000;
  const auto begin = std::chrono::steady_clock::now();
  const std::int64_t first_step = sim_.step();
  struct Timer {  // the run's speed, however it ends
    LiveSource& self;
    std::chrono::steady_clock::time_point begin;
    std::int64_t first;
    ~Timer() {
      self.run_seconds_ =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      self.run_steps_ = self.sim_.step() - first;
    }
  } timer{*this, begin, first_step};
  for (std::int64_t from = resume_from_; from <= total_steps_;) {
    apply_due_events();
    std::int64_t want = total_steps_;
    for (Sink* s : sinks) want = std::min(want, s->next_step(from));
    while (sim_.step() < want) {
      const std::int64_t to = std::min(want, timeline_.next_event_step(events_applied_));
      status_ = sim_.advance(std::min(kChunk, to - sim_.step()));
      apply_due_events();
      if (!status_.ok) return JobEnd::kNonFinite;
      if (!keep_going()) return stop_here();
      resume_from_ = from;  // sim_.step() < want: no sink needs the steps before want
      safe_point();
      on_progress(static_cast<double>(sim_.step()) /
                      static_cast<double>(std::max<std::int64_t>(total_steps_, 1)),
                  sim_.time());
    }
    const AgentState& state = sim_.state();
    Snapshot snap{sim_.step(), sim_.time(), &state.position, &state.velocity, sim_.efficiency()};
    for (Sink* s : sinks) s->observe(snap);
    from = want + 1;
    resume_from_ = from;
    if (!keep_going()) {
      if (want == total_steps_) break;  // the last state was shown: the run is complete
      return stop_here();
    }
    safe_point();
  }
  return JobEnd::kComplete;
}

std::string LiveSource::write_section(const Section& section) {
  ByteWriter w;
  w.put<std::int64_t>(section.resume_from);
  w.put_string(section.state);
  w.put<std::uint64_t>(section.events_applied);
  return w.take();
}

LiveSource::Section LiveSource::read_section(const std::string& saved,
                                             const SceneTimeline& timeline) {
  ByteReader r(saved);
  Section s;
  s.resume_from = r.get<std::int64_t>();
  s.state = r.get_string();
  // The model as it was when the state was saved: the events applied by then.
  const auto applied = r.done() ? 0 : r.get<std::uint64_t>();
  if (applied > timeline.size())
    throw std::invalid_argument("checkpoint holds more events than the scene");
  s.events_applied = static_cast<std::size_t>(applied);
  return s;
}

std::string LiveSource::save() const {
  return write_section({resume_from_, sim_.save_state(), events_applied_});
}

void LiveSource::restore(const std::string& saved) {
  Section s = read_section(saved, timeline_);
  resume_from_ = s.resume_from;
  events_applied_ = s.events_applied;
  if (events_applied_) sim_.set_model(timeline_.after(events_applied_).sim.model);
  sim_.restore_state(s.state);
  restored_ = true;
}

RunFields LiveSource::report() const {
  return {{"equilibration_steps", equilibration_steps_},
          {"events_applied", static_cast<std::int64_t>(events_applied_)},
          {"steps", sim_.step()},
          {"simulated_time", sim_.time()},
          {"final_efficiency", sim_.efficiency().value},
          {"final_state_fingerprint", fingerprint_text(sim_.state())},
          {"neighbor_list_builds", static_cast<std::int64_t>(sim_.neighbor_builds())},
          {"steps_per_second", static_cast<double>(run_steps_) / std::max(run_seconds_, 1e-9)},
          {"microseconds_per_step",
           run_steps_ > 0 ? 1e6 * run_seconds_ / static_cast<double>(run_steps_) : 0.0}};
}

std::string LiveSource::summary() const {
  char buf[128];
  std::snprintf(buf, sizeof buf, "t = %g s, E = %g", sim_.time(), sim_.efficiency().value);
  return buf;
}

}  // namespace floc
