#include "app/commands.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <optional>

#include "app/start_state.h"
#include "io/checkpoint.h"
#include "pipeline/file_source.h"
#include "pipeline/live_source.h"
#include "pipeline/log_sinks.h"
#include "pipeline/output.h"
#include "pipeline/progress.h"
#include "pipeline/recorder.h"
#include "pipeline/signals.h"
#include "pipeline/trajectory_sink.h"
#include "record/mp4_encoder.h"
#include "sim/serialize.h"

namespace floc {

namespace {

// Sinks every job may have, whatever its source.
// A sink's saved position in the checkpoint being resumed (null when not resuming).
const std::string* saved_position(const CheckpointSections* resume, const std::string& dir,
                                  const char* sink, const char* what) {
  if (!resume) return nullptr;
  const auto it = resume->find(std::string("sink:") + sink);
  if (it == resume->end())
    throw CheckpointError(dir + "/checkpoint.floc: no " + what + " position in the checkpoint");
  return &it->second;
}

void add_common_sinks(const Scene& scene, const std::string& dir, const SourceInfo& source,
                      std::vector<std::unique_ptr<Sink>>& sinks,
                      const CheckpointSections* resume = nullptr) {
  sinks.push_back(std::make_unique<EfficiencySink>(scene, dir, resume != nullptr));
  if (scene.output.structure) {
    if (resume) saved_position(resume, dir, "structure", "structure log");
    sinks.push_back(std::make_unique<StructureSink>(scene, dir, resume != nullptr));
  }
  if (!scene.output.trajectory.empty()) {
    sinks.push_back(std::make_unique<TrajectorySink>(
        scene, dir, source, saved_position(resume, dir, "trajectory", "trajectory")));
  }
}

const char* kCheckpointFile = "checkpoint.floc";

int render_job_of(Scene scene, const RenderOptions& options, const CheckpointSections* resume);

int run_job_of(const Scene& scene, const JobOptions& options, const std::string& dir,
               const CheckpointSections* resume) {
  const int threads = apply_threads(options.threads);
  install_stop_handlers();
  const std::unique_ptr<Simulation> sim = start_simulation(scene, !resume);
  const SceneTimeline timeline(scene, scene.sim.integrator.dt);
  LiveSource source(*sim, scene, timeline, options.quiet);
  JobOutputs outputs;
  add_common_sinks(scene, dir, source.info(), outputs.sinks, resume);
  JobCheckpoints checkpoints;
  if (scene.run.checkpoint_minutes > 0 || resume) {
    checkpoints.path = dir + "/" + kCheckpointFile;
    checkpoints.minutes = scene.run.checkpoint_minutes;
  }
  checkpoints.job = job_record_section("run", scene);
  checkpoints.resume = resume;
  return run_job("run", scene, source, outputs, dir, options, {{"threads", std::int64_t{threads}}},
                 checkpoints);
}

// With --from the trajectory fixes the motion: keys that would change it are refused.
// A scene filming a trajectory: its camera, render, overlay and output keys are used. Keys
// of the motion (model, integrator, start, run) asked for with --set are refused; those of a
// scene file (the very scene the run used, say) are checked where the file says the same
// (N, the box) and otherwise named once as not used.
void check_film_only(const Scene& scene, const RenderOptions& options, const SourceInfo& file) {
  std::vector<std::string> unused;
  for (const std::string& key : scene.given) {
    const std::string section = key.substr(0, key.find('.'));
    if (section != "model" && section != "integrator" && section != "start" && section != "run")
      continue;
    const bool asked = std::any_of(options.sets.begin(), options.sets.end(),
                                   [&](const auto& s) { return s.rfind(key + "=", 0) == 0; });
    if (asked)
      throw SceneError("floc render --from: " + key +
                       " does not apply (the trajectory fixes N, the box and the motion; only "
                       "camera, render, overlay and output keys do): remove it");
    if (key == "model.agents" && file.agents > 0 && scene.sim.model.agents != file.agents)
      throw SceneError(options.scene_path +
                       ": model.agents = " + std::to_string(scene.sim.model.agents) + " but " +
                       options.from + " holds " + std::to_string(file.agents) +
                       " agents (allowed: the trajectory's scene, or a scene without model keys)");
    if (key == "model.box" && file.box > 0 &&
        std::abs(scene.sim.model.box - file.box) > 1e-9 * file.box)
      throw SceneError(options.scene_path +
                       ": model.box = " + shortest_float_text(scene.sim.model.box) + " but " +
                       options.from + " has a box of " + shortest_float_text(file.box) +
                       " (allowed: the trajectory's scene, or a scene without model keys)");
    if (key != "model.agents" && key != "model.box") unused.push_back(key);
  }
  if (!unused.empty() && !options.job.quiet) {
    std::string list;
    for (const std::string& k : unused) list += (list.empty() ? "" : ", ") + k;
    std::cerr << "floc: note: " << options.from << " fixes the motion; not used from "
              << options.scene_path << ": " << list << "\n";
  }
}

}  // namespace

int run_command(const Scene& scene, const JobOptions& options) {
  // A stop signal from the moment the output directory exists stops cleanly.
  install_stop_handlers();
  // Everything that can fail on bad input happens before the output directory exists.
  check_fits_in_memory(scene, false);
  (void)start_simulation(scene);
  const std::string dir = output_dir(scene, options);
  prepare_output_dir(dir, options.force);
  return run_job_of(scene, options, dir, nullptr);
}

int resume_command(const std::string& command, const std::string& dir, const JobOptions& options,
                   const std::string& egl_device) {
  const std::string path = dir + "/" + kCheckpointFile;
  const CheckpointSections sections = read_checkpoint(path);
  const JobRecord record = read_job_record(sections, path);
  const std::string& status = record.status;
  const std::string& saved_command = record.command;
  if (status == "complete")
    throw CheckpointError(path +
                          ": the job is complete, there is nothing to resume (start.from = \"" +
                          path + "\" starts a new run from its end)");
  if (saved_command != command)
    throw CheckpointError(path + ": written by floc " + saved_command + ", not floc " + command +
                          " (use floc " + saved_command + " --resume " + dir + ")");
  Scene scene = parse_scene(record.scene_toml, path);
  scene.name = record.name;
  scene.file = record.file;
  if (command == "run") return run_job_of(scene, options, dir, &sections);
  RenderOptions render;
  render.job = options;
  render.job.out_dir = dir;
  render.egl_device = egl_device;
  return render_job_of(scene, render, &sections);
}

namespace {

// The render job of a prepared scene; `resume`: the checkpoint to go on from (dir exists).
int render_job_of(Scene scene, const RenderOptions& options, const CheckpointSections* resume) {
  const JobOptions& job = options.job;
  const int threads = apply_threads(job.threads);
  install_stop_handlers();
  set_ffmpeg_log_verbose(false);  // libx264's statistics are noise on a terminal

  // Everything that can fail on bad input or a missing GL happens before any file exists.
  check_fits_in_memory(scene, true);
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Source> source;
  std::optional<SceneTimeline> timeline;
  if (options.from.empty()) {
    check_color_columns(scene, nullptr, "");
    sim = start_simulation(scene, !resume);
  } else {
    auto file = std::make_unique<FileSource>(options.from, options.from_dt);
    check_film_only(scene, options, file->info());
    if (!file->scene_toml().empty()) {
      // The run's own scene under the one given: the file alone re-renders its movie.
      const Scene given = scene;
      scene = load_scene_onto(file->scene_toml(), options.from + " (its floc_scene)",
                              options.scene_path, options.sets);
      scene.name = given.name;
      scene.given = given.given;
      // The run's own trajectory is not written again unless asked for.
      if (std::find(given.given.begin(), given.given.end(), "output.trajectory") ==
          given.given.end())
        scene.output.trajectory.clear();
    }
    scene.run.duration = file->info().end_time;
    file->fit_scene(scene);
    check_color_columns(scene, &file->info().columns, options.from);
    if (file->info().agents > 0) check_agent_indices(scene, file->info().agents, options.from);
    source = std::move(file);
  }
  if (scene.render.overlay.plot_t_max <= 0) scene.render.overlay.plot_t_max = scene.run.duration;
  // The scene is final: its events resolved once, for the source and the sinks.
  timeline.emplace(scene, scene.sim.integrator.dt);
  if (sim) source = std::make_unique<LiveSource>(*sim, scene, *timeline, job.quiet);
  auto recorder = std::make_unique<Recorder>(scene, options.egl_device, job.quiet);
  if (!job.quiet) std::cerr << "floc render: " << recorder->gl_description() << "\n";
  const std::string dir = resume ? job.out_dir : output_dir(scene, job);
  if (!resume) prepare_output_dir(dir, job.force);
  recorder->open(dir, saved_position(resume, dir, "recorder", "movie"));
  JobOutputs outputs;
  add_common_sinks(scene, dir, source->info(), outputs.sinks, resume);
  outputs.sinks.push_back(std::make_unique<FrameSink>(scene, *timeline, *recorder));
  outputs.parts.push_back(std::move(recorder));
  JobCheckpoints checkpoints;
  if (options.from.empty() && (scene.run.checkpoint_minutes > 0 || resume)) {
    checkpoints.path = dir + "/" + kCheckpointFile;
    checkpoints.minutes = scene.run.checkpoint_minutes;
  }
  checkpoints.job = job_record_section("render", scene);
  checkpoints.resume = resume;
  return run_job("render", scene, *source, outputs, dir, job, {{"threads", std::int64_t{threads}}},
                 checkpoints);
}

}  // namespace

int render_command(const Scene& scene, const RenderOptions& options) {
  return render_job_of(scene, options, nullptr);
}

int snapshot_command(const Scene& scene_in, const SnapshotOptions& o) {
  const RenderOptions& options = o.render;
  // A PNG, and no file replaced unless asked (as the other commands' output directories).
  std::string extension = std::filesystem::path(o.out).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension != ".png")
    throw OutputError("-o " + o.out +
                      ": floc snapshot writes PNG (allowed: a file name ending in .png)");
  std::error_code exists_error;
  if (std::filesystem::exists(o.out, exists_error) && !options.job.force)
    throw OutputError(o.out + " exists (allowed: --force to replace it, or another -o)");
  apply_threads(options.job.threads);
  install_stop_handlers();
  Scene scene = scene_in;
  check_fits_in_memory(scene, true);
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Source> source;
  std::optional<SceneTimeline> timeline;
  if (options.from.empty()) {
    // The plot's time axis as in the scene's movie; the run only as long as the frame needs.
    if (scene.render.overlay.plot_t_max <= 0) scene.render.overlay.plot_t_max = scene.run.duration;
    scene.run.duration = o.at;
    check_color_columns(scene, nullptr, "");
    sim = start_simulation(scene);
  } else {
    auto file = std::make_unique<FileSource>(options.from, options.from_dt);
    check_film_only(scene, options, file->info());
    if (!file->scene_toml().empty()) {
      const std::string name = scene.name;
      scene = load_scene_onto(file->scene_toml(), options.from + " (its floc_scene)",
                              options.scene_path, options.sets);
      scene.name = name;
    }
    scene.run.duration = file->info().end_time;
    file->fit_scene(scene);
    check_color_columns(scene, &file->info().columns, options.from);
    if (file->info().agents > 0) check_agent_indices(scene, file->info().agents, options.from);
    if (scene.render.overlay.plot_t_max <= 0) scene.render.overlay.plot_t_max = scene.run.duration;
    source = std::move(file);
  }
  scene.frames.count = 1;
  scene.frames.spacing = FrameSpacing::kLinear;
  scene.frames.start = scene.frames.end = o.at;
  scene.output.movie.clear();
  scene.output.png = scene.output.still = false;
  scene.output.trajectory.clear();
  timeline.emplace(scene, scene.sim.integrator.dt);
  if (sim) source = std::make_unique<LiveSource>(*sim, scene, *timeline, options.job.quiet);
  Recorder recorder(scene, options.egl_device, true);
  const std::filesystem::path parent = std::filesystem::path(o.out).parent_path();
  std::error_code ec;
  if (!parent.empty()) std::filesystem::create_directories(parent, ec);
  if (ec) throw OutputError("cannot create " + parent.string() + ": " + ec.message());
  if (access(parent.empty() ? "." : parent.c_str(), W_OK) != 0)
    throw OutputError("cannot write " + o.out + ": " + std::strerror(errno));
  recorder.open_snapshot(o.out);
  FrameSink frames(scene, *timeline, recorder);
  std::vector<Sink*> sinks{&frames};
  frames.start(source->info());
  // The run to the frame, with the progress line every job shows.
  Progress progress("snapshot", options.job.quiet);
  const auto begin = std::chrono::steady_clock::now();
  const JobEnd end = source->run(
      sinks, [&] { return !stop_requested() && !recorder.failed(); },
      [&](double fraction, double time) {
        char detail[64];
        std::snprintf(detail, sizeof detail, "t = %.6g s of %.6g s", time, o.at);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
        progress.update(fraction, detail, time / std::max(wall, 1e-9), "sim s/s");
      },
      [] {});
  progress.done();
  frames.finish(end);  // the frame sink's last frame reaches the recorder first
  recorder.finish(end);
  if (end != JobEnd::kComplete) {
    std::cerr << "floc snapshot: " << source->end_message() << "\n";
    return end == JobEnd::kInterrupted ? kExitInterrupted : kExitNonFinite;
  }
  std::cout << o.out << "\n";
  return kExitOk;
}

}  // namespace floc
