#pragma once
// The pipeline: one source of flock states feeding any set of sinks (docs/architecture.md,
// "The pipeline"). A source is a live Simulation or a trajectory file; sinks are the
// efficiency log, trajectory writers, the frame maker in front of the recorder, and so on.
// Sinks only observe: nothing a sink does changes the states it is shown.
//
// With a live source each sink says which step it needs next (next_step); the job advances
// the simulation straight to the nearest such step and shows the state there to every sink
// (each ignores the steps it did not ask for). A file source shows every stored state, in
// file order, and sinks pick by time. Progress, stop signals, run.json and the summary of
// files written belong to the job (run_job), written once for every command.

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "pipeline/run_info.h"
#include "pipeline/step_schedule.h"
#include "scene/scene.h"
#include "sim/observables.h"
#include "sim/simulation.h"

namespace floc {

/// One state of the flock as the sinks see it. Arrays are in agent order (agent i at i).
struct Snapshot {
  std::int64_t step = 0;  ///< step number (file sources without steps: the frame's index)
  double time = 0;        ///< simulated time (s)
  const Vec3Array* position = nullptr;  ///< wrapped into [0, L) (N x 3)
  const Vec3Array* velocity = nullptr;  ///< m/s (N x 3)
  Efficiency efficiency;                ///< E and the flock heading at this state
  /// File sources: the values of SourceInfo::columns, column after column (N each).
  const std::vector<double>* columns = nullptr;
};

/// What sinks may know of the source before the first state.
struct SourceInfo {
  bool live = true;         ///< a Simulation (steps on request) or a file (every stored state)
  double dt = 0;            ///< seconds per step; 0 when a file does not say
  bool exact_steps = true;  ///< Snapshot::step is a real step number (t = step * dt)
  int agents = 0;
  double box = 0;
  double speed = 0;     ///< v0, for E (0 when unknown: E then normalised by the mean speed)
  double end_time = 0;  ///< time of the last state the source will show (s)
  /// The efficiency series of the run that made a file (log-spaced t, E), when it was stored.
  std::vector<std::pair<double, double>> efficiency_log;
  /// The text block's (label, value) pairs: the model parameters as far as they are known.
  std::vector<std::pair<std::string, std::string>> parameters;
  std::string description;  ///< "simulation" or "trajectory FILE (format)"
  /// File sources: the file's own per-agent columns (TrajectoryHeader::columns).
  std::vector<std::string> columns;
};

/// How a job ended, as sinks are told in finish().
enum class JobEnd { kComplete, kInterrupted, kNonFinite, kFailed };

/// run.json fields and the files a part wrote, for the summary.
struct SinkReport {
  RunFields fields;
  std::vector<std::string> files;
};

/// A part of a job's lifecycle: finished, reported, checkpointed and committed by the job.
/// Parts that only take what a sink hands them (the recorder takes the frame sink's frames)
/// are JobParts; parts that observe the source's states are Sinks.
class JobPart {
 public:
  virtual ~JobPart() = default;
  /// The source is done (or stopped). A complete job's part writes its final files; an
  /// incomplete one leaves what it has in a form that says so. Throws on write errors.
  virtual void finish(JobEnd end) = 0;
  /// run.json fields and files written; called after finish().
  virtual SinkReport report() const { return {}; }
  /// A short progress detail ("frame 12/300"), empty for none.
  virtual std::string progress_detail() const { return {}; }
  /// True when the part failed in a thread of its own and the job should stop (its
  /// finish() then throws the error).
  virtual bool failed() const { return false; }

  /// Checkpoints. name() keys the part's section; save() makes what the part wrote durable
  /// and returns where it stands (called between states: every state before the source's
  /// resume point was shown); restore(), after start(), goes on from a saved position (the
  /// part was constructed for resuming). Parts without files keep the defaults.
  virtual std::string name() const = 0;
  virtual std::string save() { return {}; }
  virtual void restore(const std::string& /*saved*/) {}
  /// After a complete job's final checkpoint: what was kept only for a resume (segments of
  /// the movie or trajectory) can go.
  virtual void commit() {}
};

/// A part that observes the source's states. Sinks only observe: nothing a sink does changes
/// the states it is shown.
class Sink : public JobPart {
 public:
  /// Called once before any state, with what is known of the source.
  virtual void start(const SourceInfo& info) = 0;
  /// Live sources: the first step >= `step` at which this sink needs the state (from its
  /// StepSchedule); kNoStep for none. Must not decrease as the run goes on.
  virtual std::int64_t next_step(std::int64_t step) const = 0;
  /// A state. Live sources show the steps some sink asked for, in order; file sources
  /// every stored state, in order.
  virtual void observe(const Snapshot& state) = 0;
};

/// What a job writes: the sinks, then the parts fed by them. The job finishes every sink
/// before any part, so the last frames a sink hands on reach the parts first.
struct JobOutputs {
  std::vector<std::unique_ptr<Sink>> sinks;
  std::vector<std::unique_ptr<JobPart>> parts;
};

/// Options of a job, from the command line.
struct JobOptions {
  std::string out_dir;  ///< "" = out/<scene name>
  bool force = false;
  bool quiet = false;
  int threads = 0;  ///< 0 = all cores
};

/// Exit codes shared by the subcommands.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,    ///< the environment failed (EGL, files, encoder)
  kExitBadInput = 2,   ///< scene, command line, placement, broken trajectory file
  kExitNonFinite = 3,  ///< the state became non-finite
  kExitInterrupted = 130,
};

/// A source of states. Implementations: LiveSource (a Simulation), FileSource (a trajectory).
class Source {
 public:
  virtual ~Source() = default;
  virtual const SourceInfo& info() const = 0;
  /// Runs the source to its end, showing states to `sinks`; `keep_going()` is polled between
  /// states (and every few thousand steps), and so is `safe_point()`, where the job may take
  /// a checkpoint (save() of the source and the sinks). Returns how it ended.
  virtual JobEnd run(std::vector<Sink*>& sinks, const std::function<bool()>& keep_going,
                     const std::function<void(double fraction, double time)>& on_progress,
                     const std::function<void()>& safe_point) = 0;
  /// Checkpoints: whether the source can be saved, its state, and going on from one.
  virtual bool can_checkpoint() const { return false; }
  virtual std::string save() const { return {}; }
  virtual void restore(const std::string& /*saved*/) {}
  /// One line on why the run is not complete ("stopped at t = ...", "non-finite ...").
  virtual std::string end_message() const = 0;
  /// run.json fields of the source (steps, final E, ...).
  virtual RunFields report() const = 0;
  /// "t = 12.5 s, E = 0.98" for the closing line.
  virtual std::string summary() const = 0;
};

/// Checkpoints of a job: where, how often, and (when resuming) the one to go on from.
struct JobCheckpoints {
  std::string path;    ///< "" = none
  double minutes = 0;  ///< wall-clock period; 0 = only at the end and on a stop signal
  std::string job;     ///< the job's own section (command, scene), stored as it is
  const std::map<std::string, std::string>* resume = nullptr;  ///< sections to go on from
};

/// A checkpoint's "job" section: the job's status when written ("running", "interrupted",
/// "complete") and the job's own section (JobCheckpoints::job).
std::string job_checkpoint_section(const std::string& status, const std::string& job);
/// Its two parts; throws std::runtime_error when `bytes` are not such a section.
std::pair<std::string, std::string> read_job_checkpoint_section(const std::string& bytes);

/// The job: `source` into `sinks`, with progress on stderr (labelled `command`), stop
/// signals, and run.json in `dir` (always written once the sinks are started, whatever the
/// end). Prints the files written on stdout. Returns an ExitCode. Exceptions from sinks
/// propagate after run.json records "failed".
int run_job(const std::string& command, const Scene& scene, Source& source, JobOutputs& outputs,
            const std::string& dir, const JobOptions& options, RunFields fields,
            const JobCheckpoints& checkpoints = {});

/// The output directory a job uses.
std::string output_dir(const Scene& scene, const JobOptions& options);

/// Sets the OpenMP thread count (0 = all cores) and returns the count in use.
int apply_threads(int threads);

}  // namespace floc
