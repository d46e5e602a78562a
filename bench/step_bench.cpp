// Cost of one midpoint step of the paper's system and of larger systems at the same density.
//   build/release/bench/step_bench                       # all sizes, 1 and 2 threads
//   build/release/bench/step_bench --benchmark_filter=200/  # just the paper's N = 200
//   build/release/bench/step_bench --speedup               # 2 threads vs 1, interleaved
// Reported: time per step, and ns per agent per step (flat if the cost is O(N)).

#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "sim/forces.h"
#include "sim/kernels.h"
#include "sim/simd.h"
#include "sim/simulation.h"

namespace {

floc::SimConfig paper_density(int agents) {
  floc::SimConfig c;  // N = 200, L = 50, R = 10, v0 = 5, dt = 1e-3, midpoint
  c.model.agents = agents;
  c.model.box = 50 * std::cbrt(agents / 200.0);
  return c;
}

// Five runs of 0.5 s each, reported as median and min: this VM's speed moves by up to 40%
// from one second to the next, and the min is what the code can do.
void five_runs(benchmark::internal::Benchmark* b) {
  b->MinTime(0.5)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics(
          "min", [](const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); })
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

void BM_MidpointStep(benchmark::State& state) {
  const int agents = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  omp_set_num_threads(threads);
  floc::Simulation sim(paper_density(agents));
  sim.advance(200);  // past the first neighbour-list build
  const long builds0 = sim.neighbor_builds();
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
  state.counters["steps_per_build"] =
      steps / std::max(1.0, static_cast<double>(sim.neighbor_builds() - builds0));
}

BENCHMARK(BM_MidpointStep)
    ->ArgNames({"N", "threads"})
    ->Args({200, 1})
    ->Args({1000, 1})
    ->Args({10000, 1})
    ->Args({10000, 2})
    ->Args({100000, 1})
    ->Args({100000, 2})
    ->Apply(five_runs);

// What noise and delay cost: the paper's N = 200 on one thread, without either (kind 0),
// with noise xi = 50 (1), with a delay of 20 ms (2), with both (3). Min over five runs:
//   build/release/bench/step_bench --benchmark_filter=NoiseAndDelay
void BM_NoiseAndDelay(benchmark::State& state) {
  omp_set_num_threads(1);
  floc::SimConfig c = paper_density(200);
  const int kind = static_cast<int>(state.range(0));
  if (kind & 1) c.model.noise = 50;
  if (kind & 2) c.model.delay = 0.02;
  floc::Simulation sim(c);
  sim.advance(200);
  for (auto _ : state) {
    const auto status = sim.advance(1);
    benchmark::DoNotOptimize(status.ok);
  }
  state.counters["us_per_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK(BM_NoiseAndDelay)->ArgNames({"noise_delay"})->DenseRange(0, 3)->Apply(five_runs);

// The noise kicks of one evaluation of N = 200 (kernels.h add_noise): ns per agent.
void BM_NoiseKicks(benchmark::State& state) {
  const int n = 200;
  std::vector<double> x(n), y(n), z(n);
  std::int64_t step = 0;
  for (auto _ : state) {
    const floc::NoiseKey key{7, step++, 4};
    floc::simd_kernels().add_noise(0, n, key, nullptr, 1e-3,
                                   floc::Xyz{x.data(), y.data(), z.data()});
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["ns_per_agent"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n * 1e-9,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_NoiseKicks)
    ->MinTime(0.3)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true)
    ->Unit(benchmark::kMicrosecond);

// The parts of a step, for the paper's system: one force evaluation and one list build.
void BM_ForceEvaluation(benchmark::State& state) {
  omp_set_num_threads(1);
  const floc::SimConfig c = paper_density(static_cast<int>(state.range(0)));
  floc::Simulation sim(c);
  sim.advance(10);
  floc::NeighborList list;
  list.configure(c.model.agents, c.model.box, c.model.cutoff, 0.1 * c.model.cutoff);
  list.build(sim.state().position, false);
  floc::AgentState s = sim.state();
  floc::Vec3Array out;
  floc::ForceScratch scratch;
  out.resize(c.model.agents);
  for (auto _ : state) {
    floc::compute_accelerations(c.model, &list, s.position, s.velocity, s.heading, {}, out,
                                scratch);
    benchmark::DoNotOptimize(out.x.data());
  }
  state.counters["pairs"] = list.pair_count();
}
BENCHMARK(BM_ForceEvaluation)->Arg(200)->Unit(benchmark::kMicrosecond);

void BM_NeighborListBuild(benchmark::State& state) {
  const floc::SimConfig c = paper_density(static_cast<int>(state.range(0)));
  floc::Simulation sim(c);
  // Snapshots 100 steps apart, built from in turn: a build from the same positions over and
  // over lets the branch predictor learn them, which no real build can.
  std::vector<floc::Vec3Array> snapshots;
  for (int k = 0; k < 16; ++k) {
    sim.advance(100);
    snapshots.push_back(sim.state().position);
  }
  floc::NeighborList list;
  list.configure(c.model.agents, c.model.box, c.model.cutoff, 0.1 * c.model.cutoff);
  std::size_t k = 0;
  for (auto _ : state) list.build(snapshots[k++ % snapshots.size()], false);
}
BENCHMARK(BM_NeighborListBuild)->Arg(200)->Unit(benchmark::kMicrosecond);

// Two threads against one, measured in alternation: this VM's speed drifts by 15-20% over
// minutes, which swamps a ratio of two separate benchmark runs. Each round times `steps`
// steps on one thread, then on two (separate simulations of the same scene, advanced in
// step); the median of the per-round ratios is reported.
void thread_speedup(int agents, int rounds, int steps) {
  floc::Simulation one(paper_density(agents)), two(paper_density(agents));
  omp_set_num_threads(2);
  two.advance(200);
  omp_set_num_threads(1);
  one.advance(200);
  std::vector<double> ratios, t1s, t2s;
  for (int r = 0; r < rounds; ++r) {
    omp_set_num_threads(1);
    auto t0 = std::chrono::steady_clock::now();
    one.advance(steps);
    const double t1 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    omp_set_num_threads(2);
    t0 = std::chrono::steady_clock::now();
    two.advance(steps);
    const double t2 = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ratios.push_back(t1 / t2);
    t1s.push_back(t1);
    t2s.push_back(t2);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf(
      "N = %d: 1 thread %.1f ns/agent/step, 2 threads %.1f; speedup median %.2f "
      "(min %.2f, max %.2f over %d rounds of %d steps)\n",
      agents, 1e9 * median(t1s) / steps / agents, 1e9 * median(t2s) / steps / agents,
      median(ratios), *std::min_element(ratios.begin(), ratios.end()),
      *std::max_element(ratios.begin(), ratios.end()), rounds, steps);
}

}  // namespace

int main(int argc, char** argv) {
  // step_bench --speedup: the two-thread speedup at N = 10^4 and 10^5 (see thread_speedup).
  if (argc > 1 && std::strcmp(argv[1], "--speedup") == 0) {
    thread_speedup(10000, 15, 100);
    thread_speedup(100000, 9, 10);
    return 0;
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
