#pragma once
// The subcommands as configurations of the pipeline (pipeline.h): which source, which sinks.
//   run     Simulation -> efficiency log (+ trajectory)
//   render  Simulation -> efficiency log (+ trajectory) + frames -> recorder
//   render --from TRAJ   trajectory file -> frames -> recorder (+ efficiency log, trajectory)

#include <string>
#include <vector>

#include "pipeline/pipeline.h"
#include "scene/scene.h"

namespace floc {

/// Options of `floc render` beyond those of `floc run`.
struct RenderOptions {
  JobOptions job;
  std::string egl_device;  ///< "" = $FLOC_EGL_DEVICE or auto
  std::string from;        ///< a trajectory file to film instead of simulating
  double from_dt = 0;      ///< seconds per step for files that store only steps; 0 = 1 s
  /// With `from`: the scene file ("" for none) and --set values the scene came from, laid
  /// over the scene the trajectory stores (H5MD from floc), so that file alone re-renders.
  std::string scene_path;
  std::vector<std::string> sets;
};

/// `floc run`: simulates the scene. Returns an ExitCode.
int run_command(const Scene& scene, const JobOptions& options);

/// Options of `floc snapshot`.
struct SnapshotOptions {
  double at = 0;         ///< simulated time of the frame (s)
  std::string out;       ///< the PNG to write
  RenderOptions render;  ///< egl device, --from and its scene, threads, quiet
};

/// `floc snapshot`: renders the one frame at time `at`, simulating only up to it (or from a
/// trajectory with --from). Returns an ExitCode.
int snapshot_command(const Scene& scene, const SnapshotOptions& options);

/// `floc run --resume DIR` (and render): goes on from DIR/checkpoint.floc. `command` is the
/// subcommand the user typed, which must be the one that wrote the checkpoint.
int resume_command(const std::string& command, const std::string& dir, const JobOptions& options,
                   const std::string& egl_device);

/// `floc render`: simulates (or reads options.from) and records. Returns an ExitCode.
int render_command(const Scene& scene, const RenderOptions& options);

}  // namespace floc
