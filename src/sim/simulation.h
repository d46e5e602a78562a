#pragma once
// The simulation: initial state, stepping with the explicit midpoint method or forward
// Euler, exact delays, and a non-finite guard. Holds the constant config and the mutable
// state apart (like mjModel and mjData).

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/delay_history.h"
#include "sim/forces.h"
#include "sim/neighbor_list.h"
#include "sim/observables.h"
#include "sim/params.h"
#include "sim/state.h"

namespace floc {

/// Thrown when the initial placement cannot honour the minimum distance.
class PlacementError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Places `agents` uniformly in the cube with no pair closer than `min_distance` (minimum
/// image). Throws PlacementError after too many rejected attempts.
Vec3Array place_agents(int agents, double box, double min_distance, std::uint64_t seed);

/// Result of advancing: ok, or which agents became non-finite and when.
struct StepStatus {
  bool ok = true;
  bool stopped = false;  ///< not ok because progress() asked to stop
  double time = 0;       ///< time of the state that became non-finite (s)
  std::int64_t step = 0;
  std::vector<int> bad_agents;  ///< indices with a non-finite position or velocity
  /// One line: "non-finite state at t = ... s (step ...): agents 3, 17".
  std::string message() const;
};

class Simulation {
 public:
  /// Validates `config` (std::invalid_argument), places the agents and sets their
  /// headings. An ordered start is not equilibrated yet: call equilibrate().
  explicit Simulation(const SimConfig& config);

  /// Ordered starts: runs start.equilibration seconds with noise off, ending at t = 0.
  /// `progress(fraction)` is called now and then; returning false stops early.
  template <class Progress>
  StepStatus equilibrate(Progress&& progress);
  StepStatus equilibrate() {
    return equilibrate([](double) { return true; });
  }

  /// Advances `steps` steps. Stops at the first step that leaves a non-finite state.
  StepStatus advance(std::int64_t steps);

  double time() const { return static_cast<double>(step_) * config_.integrator.dt; }
  std::int64_t step() const { return step_; }
  const SimConfig& config() const { return config_; }
  /// The state, agent i at index i. (From kParallelAgents agents on, the simulation stores
  /// the agents sorted by cell, re-sorted at each neighbour-list build, so that the force
  /// loop and every per-agent pass walk memory in order; this returns them unsorted.)
  const AgentState& state() const;
  /// Replaces the state (tests, restarts). Positions are wrapped into the cube.
  void set_state(const AgentState& state);
  /// E and the mean heading, summed in storage order.
  Efficiency efficiency() const { return floc::efficiency(state_.velocity, config_.model.speed); }
  /// The complete mutable state as bytes: agents in storage order, delay histories, step,
  /// evaluation count, and the positions the neighbour list was built from. A Simulation
  /// of the same config that restore_state()s them continues bit for bit as this one
  /// would (the random numbers are keyed by step, so they need no state).
  std::string save_state() const;
  /// Throws std::invalid_argument if `bytes` are damaged or were saved with another N,
  /// delay or method.
  void restore_state(const std::string& bytes);
  /// The agents (in agent order) of bytes from save_state(), without a Simulation: for
  /// starting another run from them. `step` receives the step they were saved at.
  static AgentState agents_of_state(const std::string& bytes, std::int64_t* step = nullptr);
  /// Changes the model between steps (a live control or a scene event): noise, delay,
  /// speed, cutoff, repulsion, relaxation time, mass and the noise convention may change;
  /// model.agents and model.box may not (std::invalid_argument, as for a bad config). The
  /// run goes on from the current state: a longer delay sees, before the oldest force it
  /// holds, that force (as the first force is seen before the start).
  void set_model(const ModelParams& model);
  /// How many times the neighbour list was rebuilt.
  long neighbor_builds() const { return list_.builds(); }

 private:
  void step_once(bool noise_on);
  /// The end of a step: the clock, the largest speed, and the rare repairs when `vmax2`
  /// (the largest |v'|^2 of the step) is not finite.
  void finish_step(double vmax2);
  void ensure_list(double reach_needed);
  void sort_agents_by_cell();
  StepStatus check_finite() const;

  SimConfig config_;
  AgentState state_;
  bool use_list_ = false;
  NeighborList list_;
  double displacement_bound_ = 0;  // an upper bound on any agent's motion since the build
  double max_speed_ = 0;           // max |v| of the current state
  DelayHistory history_start_;     // a(x, v): Euler's and the midpoint's first evaluation
  DelayHistory history_mid_;       // a(x_m, v_m): the midpoint's second evaluation
  long evaluations_ = 0;           // evaluations (per kind) since the start
  std::int64_t step_ = 0;          // t = step * dt; negative during equilibration
  bool bad_ = false;
  Vec3Array mid_position_, mid_velocity_;
  ForceScratch scratch_;  // of the force loop
  // Storage order: stored agent s is agent id_[s] (empty: the identity).
  std::vector<int> id_;
  Vec3Array list_position_;  // positions at the last list build, in storage order
  Vec3Array sort_scratch_;
  mutable AgentState agent_order_;  // state() when the agents are sorted
  mutable bool agent_order_valid_ = false;
};

template <class Progress>
StepStatus Simulation::equilibrate(Progress&& progress) {
  if (config_.start.state != StartState::kOrdered || config_.start.equilibration <= 0) return {};
  const auto total =
      static_cast<std::int64_t>(std::llround(config_.start.equilibration / config_.integrator.dt));
  if (step_ >= 0 && evaluations_ == 0) step_ = -total;  // a restored state goes on from its step
  // progress() about every 2e7 agent-steps (0.4 s at N = 200, 1 s at N = 1e5), so a stop
  // is seen as soon at any N.
  const std::int64_t chunk = std::max<std::int64_t>(1, 20000000 / std::max(1, config_.model.agents));
  while (step_ < 0) {
    const std::int64_t n = std::min<std::int64_t>(chunk, -step_);
    for (std::int64_t k = 0; k < n; ++k) {
      step_once(false);
      if (bad_) return check_finite();
    }
    if (!progress(1.0 - static_cast<double>(-step_) / static_cast<double>(total))) {
      StepStatus s;
      s.ok = false;
      s.stopped = true;
      s.step = step_;
      s.time = time();
      return s;
    }
  }
  return {};
}

}  // namespace floc
