#pragma once
// The right-hand side of the equation of motion, divided by the mass:
//   a_i = (1/tau) u_i (v0 - |v_i|)  +  (1/m) sum_{j != i} c r_ij / |r_ij|^3 [r_ij < R]  +  xi_i / m
// with u_i = v_i / |v_i| (the last heading when |v_i| = 0) and r_ij = r_i - r_j in minimum
// image, so the repulsion pushes i away from j.

#include <cstdint>

#include <vector>

#include "sim/neighbor_list.h"
#include "sim/pair_kernel.h"
#include "sim/params.h"
#include "sim/random.h"
#include "sim/state.h"

namespace floc {

/// Where the noise of one evaluation comes from.
struct NoiseDraw {
  double magnitude = 0;  ///< |xi| of this evaluation (already scaled by the step length)
  std::uint64_t seed = 0;
  std::int64_t step = 0;
  RandomPurpose purpose = RandomPurpose::kNoiseFull;
  /// Agent ids of the stored agents (the simulation keeps large systems in cell order);
  /// null: stored agent i is agent i. The draw is keyed by the id, not the storage index.
  const int* ids = nullptr;
};

/// The noise force magnitude for an evaluation covering a step of length h.
double noise_magnitude(const ModelParams& model, double h);

/// Working space of compute_accelerations, grown as needed.
struct ForceScratch {
  /// Positions and sums in the neighbour list's slot order (a slot list on agents stored
  /// in another order).
  Vec3Array sorted_position, sorted_sum;
  /// The threaded scatter (agents stored in slot order): thread t owns agents
  /// [range[t], range[t + 1]) and first subtracts the reactions of the pairs of earlier
  /// ranges that reach into its own, (cross_i[e], cross_j[e]) from e = cross_first[t] on, in
  /// pair order. Valid for the list build `built_for` on `threads` threads.
  std::vector<int> range, cross_i, cross_j, cross_first;
  /// The agents past thread t's range its own pairs reach: beyond[beyond_first[t] ..).
  std::vector<int> beyond, beyond_first;
  long built_for = -1;
  int threads = 0;
  /// Packed positions (per thread) and sums (agents, then 8 sink slots per thread) of the
  /// pair loop.
  std::vector<Packed3> packed_position;
  Packed3 packed_sum;
  std::vector<Packed3> pair_force;  ///< per thread: a block's pair forces
};

/// Accelerations a(x, v) of every agent into `out` (N x 3). `list` must be valid for
/// `position` (null when model.cutoff == 0: all pairs). Updates `heading` where |v| > 0.
void compute_accelerations(const ModelParams& model, const NeighborList* list,
                           const Vec3Array& position, const Vec3Array& velocity, Vec3Array& heading,
                           const NoiseDraw& noise, Vec3Array& out, ForceScratch& scratch);

/// The threaded form of compute_accelerations(), for callers that run a whole step in one
/// parallel region: readies `scratch` for `threads` threads, or returns false when that
/// path does not apply (no list or no repulsion, agents not stored in the list's slot order,
/// or one thread): then call compute_accelerations().
bool prepare_thread_accelerations(const ModelParams& model, const NeighborList* list, int n,
                                  int threads, ForceScratch& scratch);

/// Thread t's share of compute_accelerations() (after prepare_thread_accelerations(), by
/// every thread of a region of that many threads): `out` and `heading` of the agents of
/// range t, [scratch.range[t], scratch.range[t + 1]). Reads every agent's position.
void thread_accelerations(const ModelParams& model, const NeighborList& list,
                          const Vec3Array& position, const Vec3Array& velocity, Vec3Array& heading,
                          const NoiseDraw& noise, Vec3Array& out, ForceScratch& scratch, int t);

}  // namespace floc
