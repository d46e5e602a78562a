#pragma once
// start.from: the agents of a checkpoint or of a trajectory state, as a run's initial state.

#include <cstddef>
#include <memory>
#include <string>

#include "io/checkpoint.h"
#include "scene/scene.h"
#include "sim/simulation.h"
#include "sim/state.h"

namespace floc {

/// What a checkpoint of `floc run` or `floc render` says of its job.
struct JobRecord {
  std::string status;   ///< "running", "interrupted", "complete"
  std::string command;  ///< "run" or "render"
  std::string scene_toml;  ///< the resolved scene the job ran
  std::string name, file;  ///< the scene's name and file
};
/// The job's own checkpoint section (JobCheckpoints::job): what to rebuild it from.
std::string job_record_section(const std::string& command, const Scene& scene);
/// The record of the checkpoint `sections` read from `path`; throws CheckpointError naming
/// `path` when it holds none.
JobRecord read_job_record(const CheckpointSections& sections, const std::string& path);
/// Writes `path` as a complete `floc run` of `scene` leaves its checkpoint.floc: the job and
/// the simulation's state (`events_applied` of the scene's events taken effect), so that
/// start.from and `--resume`'s "complete" check read it as they read a run's.
void write_complete_run_checkpoint(const std::string& path, const Scene& scene,
                                   const Simulation& sim, std::size_t events_applied);

/// The agents scene.start_from names, checked against the scene's model.agents and
/// model.box. Throws SceneError (naming start.from and what does not fit).
AgentState load_start_state(const Scene& scene);

/// The simulation a job of `scene` starts with: the agents placed (an ordered start not yet
/// equilibrated), or, with start.from and `load_from`, the stored agents (then nothing is
/// equilibrated: the stored state was). `load_from = false` for a job that restores its own
/// checkpoint. Throws SceneError or std::invalid_argument on a scene the model cannot run.
std::unique_ptr<Simulation> start_simulation(const Scene& scene, bool load_from = true);

}  // namespace floc
