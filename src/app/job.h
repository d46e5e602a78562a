#pragma once
// Pieces shared by `floc run` and `floc render`: the equilibration phase and the
// efficiency log, which is written as efficiency.tsv.part and renamed only when complete.

#include <cstdint>
#include <cstdio>
#include <string>

#include "sim/observables.h"
#include "sim/simulation.h"

namespace floc {

/// Runs an ordered start's equilibration (nothing for other starts), with progress, until
/// done or a stop signal. `steps` receives the number of equilibration steps.
StepStatus equilibrate_with_progress(Simulation& sim, bool quiet, std::int64_t& steps);

/// efficiency.tsv: "t E dir_x dir_y dir_z", one line per logged time.
class EfficiencyLog {
 public:
  /// Opens DIR/efficiency.tsv.part and writes the header. Throws OutputError.
  explicit EfficiencyLog(const std::string& dir);
  ~EfficiencyLog();
  EfficiencyLog(const EfficiencyLog&) = delete;
  EfficiencyLog& operator=(const EfficiencyLog&) = delete;

  /// Appends (and flushes, so a run can be followed with tail -f) one line.
  void write(double t, const Efficiency& e);
  /// Closes the file; a complete log is renamed to efficiency.tsv, an incomplete one keeps
  /// its ".part". Throws OutputError.
  void close(bool complete);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

}  // namespace floc
