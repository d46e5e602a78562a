// Cost of one midpoint step of the paper's system and of larger systems at the same density.
//   build/release/step_bench                       # all sizes, 1 and 2 threads
//   build/release/step_bench --benchmark_filter=200/  # just the paper's N = 200
// Reported: time per step, and ns per agent per step (flat if the cost is O(N)).

#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <map>
#include <memory>

#include "sim/simulation.h"

namespace {

floc::SimConfig paper_density(int agents) {
  floc::SimConfig c;  // N = 200, L = 50, R = 10, v0 = 5, dt = 1e-3, midpoint
  c.model.agents = agents;
  c.model.box = 50 * std::cbrt(agents / 200.0);
  return c;
}

void BM_MidpointStep(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  floc::Simulation sim(paper_density(agents));
  sim.advance(200);  // past the first neighbour-list build
  for (auto _ : state) {
    const auto status = sim.advance(1);
    benchmark::DoNotOptimize(status.ok);
  }
  const double steps = static_cast<double>(state.iterations());
  state.counters["us_per_step"] =
      benchmark::Counter(steps * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_agent"] = benchmark::Counter(
      steps * agents * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["threads"] = threads;
}

BENCHMARK(BM_MidpointStep)
    ->ArgNames({"N", "threads"})
    ->Args({200, 1})
    ->Args({1000, 1})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->MinTime(2.0)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
