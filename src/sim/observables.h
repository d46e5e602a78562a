#pragma once
// Observables and the logging schedule. Observers only read the state.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sim/state.h"

namespace floc {

/// E = |sum_i v_i| / (N v0) and the unit vector of sum_i v_i (zero when the sum is zero).
struct Efficiency {
  double value = 0;
  std::array<double, 3> heading{};
};

/// The efficiency of `velocity`, summed in index order (the same bits on any thread count).
Efficiency efficiency(const Vec3Array& velocity, double speed);

/// Steps at which the efficiency is logged: 0, the first step at or after each
/// t_i = 10^(i/n) (n per decade) inside the run, and the final step; sorted, distinct.
std::vector<std::int64_t> log_steps(double dt, std::int64_t total_steps, int per_decade);

/// A 64-bit FNV-1a hash of the positions' and then the velocities' bytes (x, y, z arrays in
/// agent order): two runs with the same fingerprint reached the same state, bit for bit.
std::uint64_t state_fingerprint(const AgentState& state);
/// state_fingerprint() as 16 hex digits (run.json's final_state_fingerprint).
std::string fingerprint_text(const AgentState& state);

/// Binder cumulant B = 1 - <E^4> / (3 <E^2>^2) of an ensemble of E values.
double binder_cumulant(const std::vector<double>& e);

}  // namespace floc
