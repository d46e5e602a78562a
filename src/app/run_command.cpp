#include "app/run_command.h"

#include <omp.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>

#include "app/job.h"
#include "app/output.h"
#include "app/progress.h"
#include "app/run_info.h"
#include "app/signals.h"
#include "sim/observables.h"
#include "sim/simulation.h"

namespace floc {

std::string output_dir(const Scene& scene, const JobOptions& options) {
  return options.out_dir.empty() ? "out/" + scene.name : options.out_dir;
}

int apply_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
}

int run_command(const Scene& scene, const JobOptions& options) {
  const int threads = apply_threads(options.threads);
  install_stop_handlers();
  // Everything that can fail on bad input happens before the output directory exists.
  Simulation sim(scene.sim);
  const std::string dir = output_dir(scene, options);
  prepare_output_dir(dir, options.force);
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };

  std::int64_t eq_steps = 0;
  StepStatus status = equilibrate_with_progress(sim, options.quiet, eq_steps);
  EfficiencyLog tsv(dir);

  const double dt = scene.sim.integrator.dt;
  const auto total = static_cast<std::int64_t>(std::llround(scene.run.duration / dt));
  const auto logs = log_steps(dt, total, scene.run.log_per_decade);
  const double run_start = wall();
  Progress progress("run", options.quiet);
  constexpr std::int64_t kChunk = 20000;  // steps between checks for progress and signals
  if (status.ok) {
    for (std::size_t next = 0; next < logs.size();) {
      if (sim.step() == logs[next]) {
        tsv.write(sim.time(), sim.efficiency());
        ++next;
        continue;
      }
      status = sim.advance(std::min(kChunk, logs[next] - sim.step()));
      if (!status.ok) break;
      if (stop_requested()) {
        status.ok = false;
        status.stopped = true;
        status.time = sim.time();
        status.step = sim.step();
        break;
      }
      const double elapsed = wall() - run_start;
      progress.update(
          static_cast<double>(sim.step()) / static_cast<double>(std::max<std::int64_t>(total, 1)),
          "t = " + std::to_string(sim.time()) + " s",
          static_cast<double>(sim.step()) / std::max(elapsed, 1e-9), "steps/s");
    }
  }
  progress.done();
  const double run_seconds = wall() - run_start;
  const bool complete = status.ok;
  tsv.close(complete);  // a stopped run keeps efficiency.tsv.part

  const double steps = static_cast<double>(sim.step());
  write_file_atomic(
      dir + "/run.json",
      run_json(scene, {{"command", json_string("run")},
                       {"status", json_string(complete         ? "complete"
                                              : status.stopped ? "interrupted"
                                                               : "non-finite state")},
                       {"message", json_string(complete ? "" : status.message())},
                       {"threads", std::to_string(threads)},
                       {"equilibration_steps", std::to_string(eq_steps)},
                       {"steps", std::to_string(sim.step())},
                       {"simulated_time", json_number(sim.time())},
                       {"final_efficiency", json_number(sim.efficiency().value)},
                       {"neighbor_list_builds", std::to_string(sim.neighbor_builds())},
                       {"wall_seconds", json_number(wall())},
                       {"steps_per_second", json_number(steps / std::max(run_seconds, 1e-9))},
                       {"microseconds_per_step",
                        json_number(steps > 0 ? 1e6 * run_seconds / steps : 0)}}));
  if (!complete) {
    std::cerr << "floc run: " << status.message() << "; partial results in " << dir
              << " (efficiency.tsv.part, run.json)\n";
    return status.stopped ? kExitInterrupted : kExitNonFinite;
  }
  if (!options.quiet)
    std::cerr << "floc run: t = " << sim.time() << " s, E = " << sim.efficiency().value << ", "
              << format_duration(wall()) << " (" << 1e6 * run_seconds / std::max(steps, 1.0)
              << " us/step)\n";
  std::cout << dir << "/efficiency.tsv\n" << dir << "/run.json\n";
  return kExitOk;
}

}  // namespace floc
