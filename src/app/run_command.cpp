#include "app/run_command.h"

#include <omp.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <fstream>
#include <iostream>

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

namespace {

void write_efficiency_line(std::FILE* f, double t, const Efficiency& e) {
  std::fprintf(f, "%.10g\t%.17g\t%.17g\t%.17g\t%.17g\n", t, e.value, e.heading[0], e.heading[1],
               e.heading[2]);
  std::fflush(f);  // a run can be followed with tail -f
}

}  // namespace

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

  const double dt = scene.sim.integrator.dt;
  const auto eq_steps = scene.sim.start.state == StartState::kOrdered
                            ? static_cast<std::int64_t>(std::llround(scene.sim.start.equilibration / dt))
                            : 0;
  StepStatus status;
  if (eq_steps > 0) {
    Progress progress("equilibrate", options.quiet);
    status = sim.equilibrate([&](double fraction) {
      const double done = fraction * static_cast<double>(eq_steps);
      progress.update(fraction, "t = " + std::to_string(sim.time()) + " s", done / wall(),
                      "steps/s");
      return !stop_requested();
    });
    progress.done();
  }

  const std::string tsv_path = dir + "/efficiency.tsv";
  const std::string tsv_part = tsv_path + ".part";
  std::FILE* tsv = std::fopen(tsv_part.c_str(), "w");
  if (!tsv) throw OutputError("cannot write " + tsv_path + ": " + std::strerror(errno));
  std::fprintf(tsv, "t\tE\tdir_x\tdir_y\tdir_z\n");

  const auto total = static_cast<std::int64_t>(std::llround(scene.run.duration / dt));
  const auto logs = log_steps(dt, total, scene.run.log_per_decade);
  const double run_start = wall();
  Progress progress("run", options.quiet);
  constexpr std::int64_t kChunk = 20000;  // steps between checks for progress and signals
  if (status.ok) {
    for (std::size_t next = 0; next < logs.size();) {
      if (sim.step() == logs[next]) {
        write_efficiency_line(tsv, sim.time(), sim.efficiency());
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
      progress.update(static_cast<double>(sim.step()) / static_cast<double>(std::max<std::int64_t>(total, 1)),
                      "t = " + std::to_string(sim.time()) + " s",
                      static_cast<double>(sim.step()) / std::max(elapsed, 1e-9), "steps/s");
    }
  }
  progress.done();
  const double run_seconds = wall() - run_start;
  const bool complete = status.ok;
  const bool closed_ok = std::fclose(tsv) == 0;
  if (!closed_ok) throw OutputError("cannot write " + tsv_path + ": " + std::strerror(errno));
  // Only a finished run gets the real name; a stopped one keeps ".part".
  if (complete && std::rename(tsv_part.c_str(), tsv_path.c_str()) != 0)
    throw OutputError("cannot write " + tsv_path + ": " + std::strerror(errno));

  const double steps = static_cast<double>(sim.step());
  write_file_atomic(
      dir + "/run.json",
      run_json(scene, {{"command", json_string("run")},
                       {"status", json_string(complete ? "complete"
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
