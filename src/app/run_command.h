#pragma once
// `floc run`: simulate a scene and write efficiency.tsv and run.json.

#include <string>

#include "scene/scene.h"

namespace floc {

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
  kExitBadInput = 2,   ///< scene, command line, or placement
  kExitNonFinite = 3,  ///< the state became non-finite
  kExitInterrupted = 130,
};

/// Runs the scene; prints where the results went. Returns an ExitCode.
int run_command(const Scene& scene, const JobOptions& options);

/// The output directory a job uses.
std::string output_dir(const Scene& scene, const JobOptions& options);

/// Sets the OpenMP thread count (0 = all cores) and returns the count in use.
int apply_threads(int threads);

}  // namespace floc
