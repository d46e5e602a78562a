#pragma once
// The live source: a Simulation, equilibrated (ordered starts) and then advanced straight
// to each step some sink needs, up to run.duration.

#include "pipeline/pipeline.h"
#include "pipeline/scene_timeline.h"

namespace floc {

class LiveSource : public Source {
 public:
  /// `sim` and `timeline` (the scene's events) stay owned by the caller; `quiet` silences
  /// the equilibration progress line.
  LiveSource(Simulation& sim, const Scene& scene, const SceneTimeline& timeline, bool quiet);

  const SourceInfo& info() const override { return info_; }
  JobEnd run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
             const std::function<void(double, double)>& on_progress,
             const std::function<void()>& safe_point) override;
  bool can_checkpoint() const override { return true; }
  std::string save() const override;
  void restore(const std::string& saved) override;
  std::string end_message() const override { return status_.message(); }
  RunFields report() const override;
  std::string summary() const override;

  /// The checkpoint section save() writes, and what restore() reads of it: the first step
  /// the sinks were not shown, the simulation's state, the events applied by then.
  struct Section {
    std::int64_t resume_from = 0;
    std::string state;  ///< Simulation::save_state()
    std::size_t events_applied = 0;
  };
  static std::string write_section(const Section& section);
  /// Throws std::invalid_argument when `saved` holds more events than `timeline`.
  static Section read_section(const std::string& saved, const SceneTimeline& timeline);

 private:
  // The events due at the current step change the model (each once, in order); the next
  // one bounds how far a step run may go.
  void apply_due_events();
  const SceneTimeline& timeline_;
  std::size_t events_applied_ = 0;
  Simulation& sim_;
  const Scene& scene_;
  bool quiet_;
  SourceInfo info_;
  std::int64_t total_steps_ = 0;
  std::int64_t equilibration_steps_ = 0;
  StepStatus status_;
  std::int64_t resume_from_ = 0;  // the first step whose state the sinks have not been shown
  bool restored_ = false;
  double run_seconds_ = 0;  // wall time of the steps after t = 0
  std::int64_t run_steps_ = 0;
};

}  // namespace floc
