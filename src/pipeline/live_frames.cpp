#include "pipeline/live_frames.h"

#include <algorithm>
#include <cmath>

#include "sim/observables.h"

namespace floc {

namespace {

// How far the plot's log steps reach (s): beyond any run a live view makes.
constexpr double kLogHorizon = 1e9;

StepSchedule log_schedule(const Scene& scene) {
  const double dt = scene.sim.integrator.dt;
  return StepSchedule(
      log_steps(dt, std::llround(kLogHorizon / dt), std::max(1, scene.run.log_per_decade)));
}

}  // namespace

LiveFrames::LiveFrames(const Scene& scene)
    : trail_(scene.sim.integrator.dt, trail_window(scene).length, trail_window(scene).samples,
             scene.sim.model.agents),
      logs_(log_schedule(scene)),
      builder_(scene.sim.model.agents, scene.sim.model.box),
      seed_(scene.sim.start.seed),
      highlight_key_(scene.render.highlight),
      highlight_(
          highlighted_agents(scene.render.highlight, scene.sim.model.agents, scene.sim.start.seed)),
      others_trail_(scene.frames.trail) {}

void LiveFrames::set_trail(const Scene& scene) {
  others_trail_ = scene.frames.trail;
  const TrailWindow w = trail_window(scene);
  trail_.set_window(w.length, w.samples);
}

void LiveFrames::reset(const Scene& scene) {
  *this = LiveFrames(scene);
}

bool LiveFrames::observe(const Simulation& sim) {
  const AgentState& state = sim.state();
  const Snapshot snap{sim.step(), sim.time(), &state.position, &state.velocity, {}};
  trail_.observe(snap);
  if (!logs_.take(sim.step())) return false;
  history_.log(sim.time(), sim.efficiency().value);
  return true;
}

std::int64_t LiveFrames::next_due(std::int64_t step) const {
  return std::min(trail_.next_sample(step), logs_.next(step + 1));
}

FrameData LiveFrames::frame(const Simulation& sim, const EfficiencyHistory& curve,
                            const RenderSettings& render) {
  const AgentState& st = sim.state();
  TrailSample current{sim.step(), sim.time(), {}};
  interleave(st.position, current.position);
  interleave(st.velocity, velocity_);
  FrameInputs in;
  in.time = sim.time();
  in.efficiency = sim.efficiency();
  trail_.frame_trail(current, in.trail, in.age);
  in.velocity = &velocity_;
  in.parameters = parameter_text(sim.config());
  in.coloring = AgentColoring::of(render, sim.config().model.cutoff);
  in.view = render.camera.frame;
  if (!(render.highlight == highlight_key_)) {
    highlight_key_ = render.highlight;
    highlight_ = highlighted_agents(render.highlight, st.position.size(), seed_);
  }
  in.highlight = highlight_;
  in.others_trail = others_trail_;
  return builder_.build(in, curve);
}

}  // namespace floc
