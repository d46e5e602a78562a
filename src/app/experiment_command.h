#pragma once
// `floc experiment`: the paper's experiments as commands that write their data (TSV).
//   ensemble   K seeds of one scene, every core busy (Figs. 4 and 5)
//   noise      final E against the noise, from ordered and disordered starts (Fig. 6)
//   delay      mean E(t) for each delay, from ordered and disordered starts (Fig. 7)
//   encounter  the symmetric two-agent encounter on a grid of d and phi (Fig. 3)
//   structure  the flock's order, shape, spacing and bond order over time (beyond the paper)

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "app/cluster.h"
#include "experiment/figures.h"
#include "pipeline/pipeline.h"

namespace floc {

/// How an experiment's runs are spread: --shard K/N and --merge (see app/cluster.h).
struct ShareOptions {
  std::string shard;  ///< "" or "K/N"
  bool merge = false;
};

struct EnsembleOptions {
  FigureStyle figure;  ///< --figure-size, --dpi, --title (font: the shipped one)
  ShareOptions share;
  JobOptions job;  ///< out_dir ("" = out/<scene name>-ensemble), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  int seeds = 0;                 ///< K; 0 = 30 (8 with quick)
  std::uint64_t first_seed = 1;  ///< seeds first_seed .. first_seed + K - 1
  bool quick = false;            ///< run.duration at most 2000 s: minutes here
  int jobs = 0;                  ///< runs at once; 0 = one per core
  /// One ensemble per N at the scene's density (DIR/N-<n>/...); empty = the scene's N only.
  std::vector<int> agents;
};

/// One `floc run` of an experiment: its directory name, the scene and the changes made to it
/// (key, value as TOML text), applied in order as --set applies them.
struct RunSpec {
  std::string name;
  std::string scene_path;
  std::vector<std::pair<std::string, std::string>> changes;
  /// The spec with more changes after its own.
  RunSpec with(std::string run_name,
               const std::vector<std::pair<std::string, std::string>>& more) const;
  /// `floc run` arguments: the scene and one --set per change.
  std::vector<std::string> args() const;
};

/// Runs `specs` as `floc run SCENE --set ... -o RUNS/NAME --threads 1 -q`, `jobs` at a time
/// (0: one per core), each logging to RUNS/NAME.log. Complete runs are kept, runs with a checkpoint
/// are resumed; a stop signal is passed on. Returns kExitOk once every run is complete, else the
/// exit code (130 after a stop, with a line saying how many are complete).
int run_pool(const std::filesystem::path& runs, const std::vector<RunSpec>& specs, int jobs,
             bool quiet, const std::string& what);

/// Runs each seed as its own `floc run` (so each run's files are those of running it alone),
/// `jobs` at a time, in DIR/runs/seed-S; then writes DIR/ensemble.tsv and histogram.tsv.
/// With `agents`, the same for each N in DIR/N-<n>/ (model.box scaled to the scene's
/// density), and the figures of the largest N with every N's B/N in Fig. 5's inset.
/// Run again after an interruption, it keeps the finished runs and resumes the others from
/// their checkpoints. Returns an ExitCode.
int ensemble_command(const EnsembleOptions& options);

struct NoiseOptions {
  FigureStyle figure;  ///< --figure-size, --dpi, --title (font: the shipped one)
  ShareOptions share;
  JobOptions job;  ///< out_dir ("" = out/<scene name>-noise), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  std::vector<double> noise;  ///< the xi values; empty = 0, 25, 50, 75, 100, 150, 200
  int seeds = 0;              ///< K per xi and start; 0 = 30 (4 with quick)
  bool quick = false;         ///< run.duration and start.equilibration at most 1000 s
  int jobs = 0;
  /// One equilibrated flock for every ordered start (faster, the runs then differ only by
  /// their noise); default: each seed's flock equilibrated on its own, as the paper does.
  bool shared_equilibration = false;
};

/// For each xi: K ordered starts (seed k from flock k, equilibrated without noise: DIR/
/// equilibrated-k; with shared_equilibration all from DIR/equilibrated) and K disordered
/// starts; DIR/noise.tsv (xi, start, mean and spread of the final E) and DIR/final.tsv (every
/// run's final E). Goes on after an interruption as ensemble_command does.
int noise_command(const NoiseOptions& options);

struct DelayOptions {
  FigureStyle figure;  ///< --figure-size, --dpi, --title (font: the shipped one)
  ShareOptions share;
  JobOptions job;  ///< out_dir ("" = out/<scene name>-delay), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  /// t_d values (s) of both starts; empty = 0, 0.01, 0.02, 0.05 for the ordered starts and
  /// 0, 0.001, 0.002, 0.01, 0.02, 0.05 for the disordered ones.
  std::vector<double> delays;
  /// integrator.program values, each running the whole sweep (a program column in
  /// delay.tsv, DIR/fig7-delay-PROGRAM.*); empty = the scene's.
  std::vector<std::string> programs;
  int seeds = 0;               ///< K per delay and start; 0 = 30 (4 with quick)
  bool quick = false;          ///< run.duration at most 1000 s
  int jobs = 0;
};

/// For each delay: K ordered starts (the scene's start.equilibration, 0 in fig7-delay.toml)
/// and K disordered starts; DIR/delay.tsv: mean and spread of E(t) per delay and start.
int delay_command(const DelayOptions& options);

struct EncounterOptions {
  FigureStyle figure;  ///< --figure-size, --dpi, --title (font: the shipped one)
  ShareOptions share;
  JobOptions job;  ///< out_dir ("" = out/<scene name>-encounter), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  std::vector<double> d;    ///< plane distances (m); empty = 0.25, 0.5, 1, 1.5, 2, 3
  std::vector<double> phi;  ///< angles (degrees); empty = 10, 20, ..., 170
  bool quick = false;       ///< integrator.dt = 1e-4 and d = 0.5, 1, 2; phi = 20, 40, ..., 160
  int jobs = 0;             ///< points at once; 0 = one per core
};

/// Each (d, phi) of the grid run at integrator.dt and at 10 dt (Euler, the scene's model):
/// DIR/encounter.tsv (Delta I and more per point), DIR/threshold.tsv (per d, the angle where
/// Delta I turns positive) and DIR/encounter.json (the largest |Delta I(dt) - Delta I(10 dt)|).
/// Finished points are kept in DIR/points.tsv: run again after an interruption, it goes on.
int encounter_command(const EncounterOptions& options);

struct StructureOptions {
  FigureStyle figure;  ///< --figure-size, --dpi, --title (font: the shipped one)
  ShareOptions share;
  JobOptions job;  ///< out_dir ("" = out/<scene name>-structure), quiet
  std::string scene_path;
  std::vector<std::string> sets;
  bool quick = false;  ///< start.equilibration and run.duration at most 2000 s
};

/// One `floc run` of the scene with output.structure (DIR/run: structure.tsv, gr.tsv), then
/// DIR/structure.json (the last state's q4, q6 beside those of the crystals with 12
/// neighbours: the nearest, and "crystal" when within 0.05 of it, else "none") and the
/// figures fig-structure (order against time) and fig-gr (g(r)).
int structure_command(const StructureOptions& options);

}  // namespace floc
