#pragma once
// `floc experiment`: the paper's experiments as commands that write their data (TSV).
//   ensemble   K seeds of one scene, every core busy (Figs. 4 and 5)

#include <cstdint>
#include <string>
#include <vector>

#include "app/pipeline.h"

namespace floc {

struct EnsembleOptions {
  JobOptions job;  ///< out_dir ("" = out/<scene name>-ensemble), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  int seeds = 0;                 ///< K; 0 = 30 (8 with quick)
  std::uint64_t first_seed = 1;  ///< seeds first_seed .. first_seed + K - 1
  bool quick = false;            ///< run.duration at most 2000 s: minutes here
  int jobs = 0;                  ///< runs at once; 0 = one per core
};

/// Runs each seed as its own `floc run` (so each run's files are those of running it alone),
/// `jobs` at a time, in DIR/runs/seed-S; then writes DIR/ensemble.tsv and histogram.tsv.
/// Run again after an interruption, it keeps the finished runs and resumes the others from
/// their checkpoints. Returns an ExitCode.
int ensemble_command(const EnsembleOptions& options);

}  // namespace floc
