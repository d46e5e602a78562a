#pragma once
// The hot loops of a step, one table per SIMD target (kernels_impl.h, compiled once per
// target in kernels_scalar.cpp, kernels_avx2.cpp, kernels_avx512.cpp); simd.h picks the
// table at run time. Every table gives the same bits (lanes.h).

#include <cstdint>

namespace floc {

/// The key of one evaluation's noise: noise_direction(seed, step, id, purpose) of random.h.
struct NoiseKey {
  std::uint64_t seed = 0;
  std::int64_t step = 0;
  std::uint32_t purpose = 0;
};

/// The geometry and strength of the repulsion, c/m r/|r|^3 inside R.
struct PairLaw {
  double box = 0;
  double cutoff2 = 0;   ///< R^2
  double strength = 0;  ///< c / m
};

/// One cell's rows of a neighbour-list build (neighbor_list.cpp): the partners j > i within
/// reach of each member i, from the members of the cell's stencil, in stencil order and
/// within a cell in storage order.
struct CellScan {
  const double *x, *y, *z;  ///< build positions in cell order, 8 readable entries past the end
  const int* members;       ///< agents in cell order, 8 readable entries past the end
  const int* cell_start;    ///< cells + 1
  const int* stencil;       ///< cells x stencil_size
  int stencil_size;
  bool slots;  ///< rows name slots (cell order), not agents
  double box, reach2;
  int capacity;  ///< longest row stored; writes past it land in the row's 8 spare entries
  int row_stride;
  int* rows;
  int* row_count;
  double *cand_x, *cand_y, *cand_z;  ///< stencil x (most members of a cell) + 8 entries
  int* cand_id;
};

/// Three arrays of N: x, y, z.
struct Xyz {
  double *x, *y, *z;
};
struct ConstXyz {
  const double *x, *y, *z;
};

struct SimdKernels {
  /// Agents [a0, a1) of x, y, z into records (x, y, z, 0) at out + 4 a.
  void (*pack)(const double* x, const double* y, const double* z, int a0, int a1, double* out);
  /// Records [a0, a1) back into x, y, z.
  void (*unpack)(const double* in, int a0, int a1, double* x, double* y, double* z);
  /// Pairs [q0, q1) of (pi, pj): their forces from packed positions p, stored as records at
  /// g + 4 (q - q0), each subtracted from its second member's sum in s, or from one of the
  /// sink slots [sink, sink + 8) when the second member is `limit` or later.
  void (*forces_and_reactions)(const int* pi, const int* pj, int q0, int q1, int limit, int sink,
                               const PairLaw& law, const double* p, double* g, double* s);
  /// Agents [a0, a1): each adds its own pairs' forces (g, pair q at g + 4 (q - q0)) to its
  /// sum in s, in pair order. `many_rows`: too many rows for the branch predictor.
  void (*add_rows)(const int* first, int a0, int a1, int q0, const double* g, double* s,
                   bool many_rows);
  /// The forces of forces_and_reactions without the reactions.
  void (*pair_forces)(const int* pi, const int* pj, int q0, int q1, const PairLaw& law,
                      const double* p, double* g);
  /// Agents [a0, a1), with the forces of pairs 0 .. from pair_forces (pair q at g + 4 q): each
  /// subtracts the forces of the pairs it is second in (incoming, from first_incoming), then
  /// adds those of its own pairs (from first), in pair order: the terms of
  /// forces_and_reactions and add_rows in their order, gathered instead of scattered.
  void (*gather_rows)(const int* first, const int* first_incoming, const int* incoming, int a0,
                      int a1, const double* g, double* s);
  /// The rows of the members of `cell`; returns the longest (may exceed the capacity).
  int (*scan_cell)(const CellScan& scan, int cell);

  // The elementwise loops of a step over agents [i0, i1) (simulation.cpp, forces.cpp).
  /// Self-propulsion, the first term of each sum: a = u (v0 - |v|) / tau along the heading
  /// u = v / |v| (kept where |v| = 0), which is stored.
  void (*propel)(int i0, int i1, double v0, double inv_tau, ConstXyz v, Xyz heading, Xyz a);
  /// The midpoint state x_m = x + h v (wrapped), v_m = v + h a; returns the largest |v_m|^2.
  double (*midpoint_state)(int i0, int i1, double h, double box, ConstXyz x, ConstXyz v, ConstXyz a,
                           Xyz x_mid, Xyz v_mid);
  /// x' = x + dt u, v' = v + dt a (x' wrapped); returns the largest |v'|^2, or infinity when
  /// an agent became non-finite or moved a box length or more.
  double (*full_step)(int i0, int i1, double dt, double box, ConstXyz u, ConstXyz a, Xyz x, Xyz v);
  /// a += scale u for agents [i0, i1), u = noise_direction(key, id) of random.h bit for bit
  /// (id = ids[i], or i without ids): the Philox blocks of the first two draws of many agents
  /// at once, the rare agent that rejects all four candidates drawn alone.
  void (*add_noise)(int i0, int i1, const NoiseKey& key, const int* ids, double scale, Xyz a);
};

}  // namespace floc
