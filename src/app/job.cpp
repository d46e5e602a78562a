#include "app/job.h"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>

#include "app/output.h"
#include "app/progress.h"
#include "app/signals.h"

namespace floc {

StepStatus equilibrate_with_progress(Simulation& sim, bool quiet, std::int64_t& steps) {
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
    return !stop_requested();
  });
  progress.done();
  return status;
}

EfficiencyLog::EfficiencyLog(const std::string& dir) : path_(dir + "/efficiency.tsv") {
  file_ = std::fopen((path_ + ".part").c_str(), "w");
  if (!file_) throw OutputError("cannot write " + path_ + ": " + std::strerror(errno));
  std::fprintf(file_, "t\tE\tdir_x\tdir_y\tdir_z\n");
}

EfficiencyLog::~EfficiencyLog() {
  if (file_) std::fclose(file_);
}

void EfficiencyLog::write(double t, const Efficiency& e) {
  std::fprintf(file_, "%.10g\t%.17g\t%.17g\t%.17g\t%.17g\n", t, e.value, e.heading[0], e.heading[1],
               e.heading[2]);
  std::fflush(file_);
}

void EfficiencyLog::close(bool complete) {
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) throw OutputError("cannot write " + path_ + ": " + std::strerror(errno));
  if (complete && std::rename((path_ + ".part").c_str(), path_.c_str()) != 0)
    throw OutputError("cannot write " + path_ + ": " + std::strerror(errno));
}

}  // namespace floc
