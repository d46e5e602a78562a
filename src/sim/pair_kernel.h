#pragma once
// The innermost loop of the force evaluation: listed pairs -> forces -> both agents' sums.
//
// Agents are packed four doubles each (x, y, z, 0), so one load fetches an agent and one
// add updates its sum. Pairs run in list order; pair q = (i, j) adds f_q to agent i and
// subtracts it from agent j (Newton's third law), each agent's sum therefore taking its
// terms in pair order. f_q = c/m r/|r|^3 for r = x_i - x_j in minimum image, 0 from R on
// (lanes.h). The loops themselves are kernels.h's, for the SIMD target in use (simd.h):
// eight pairs' forces at once with AVX-512, four with AVX2, one without. All do the same
// IEEE operations in the same order, so the sums have the same bits.

#include <cstddef>
#include <vector>

#include "sim/kernels.h"
#include "sim/state.h"

namespace floc {

/// A Vec3Array's arrays, as the kernels take them.
inline ConstXyz cxyz(const Vec3Array& v) {
  return {v.x.data(), v.y.data(), v.z.data()};
}
inline Xyz xyz(Vec3Array& v) {
  return {v.x.data(), v.y.data(), v.z.data()};
}

/// N agents' three-vectors packed as (x, y, z, 0), 32 bytes each, plus `extra` spare slots.
struct Packed3 {
  AlignedDoubles v;
  double* data() { return v.data(); }
  const double* data() const { return v.data(); }
  void reserve_slots(int slots) {
    if (v.size() < 4 * static_cast<std::size_t>(slots))
      v.assign(4 * static_cast<std::size_t>(slots), 0.0);
  }
};

/// Copies agents [a0, a1) of `from` into their slots of `to` (already large enough).
void pack(const Vec3Array& from, int a0, int a1, Packed3& to);
/// Copies slots [a0, a1) of `from` back into `to`.
void unpack(const Packed3& from, int a0, int a1, Vec3Array& to);

/// A neighbour list's pairs, grouped by first member: agent a's are [first[a], first[a + 1]),
/// each (pi[q] = a, pj[q] > a).
struct ListedPairs {
  const int* first = nullptr;
  const int* pi = nullptr;
  const int* pj = nullptr;
  PairLaw law;
  /// Agents [wrap_from, agents) are reached by pairs that wrap around the box from far
  /// earlier agents (agents sorted by cell: the last layer of cells pairs with the first);
  /// the pair loop packs them first. Unused unless wrap_from < agents.
  int wrap_from = 0;
  int agents = 0;
  /// The same pairs by second member (NeighborList::first_incoming, incoming); without them
  /// (null) the sums are built by scattering each reaction.
  const int* first_incoming = nullptr;
  const int* incoming = nullptr;
};

/// The most pairs whose sums add_listed_pair_forces gathers (when it has the pairs by second
/// member and one thread does every agent): 256 KiB of forces, which stay in L2.
inline constexpr int kGatheredPairs = 8192;

/// For the pairs of agents [a0, a1), in pair order: adds f_q to out[a] and subtracts it from
/// out[pj[q]], or from the scratch slots [sink, sink + 8) when pj[q] >= limit (an agent
/// another thread owns). `out` holds the sums so far; agents [a0, max(a1, limit)) of it are
/// updated. Agents [a0, packed_to) are packed already (position, and sum from out); the
/// others are packed as the pairs first reach them. The packed arrays need room for every
/// agent the pairs reach and for the sink slots; `force` is working space.
void add_listed_pair_forces(const ListedPairs& pairs, int a0, int a1, int limit, int sink,
                            int packed_to, const Vec3Array& position, Vec3Array& out,
                            Packed3& packed_position, Packed3& packed_sum, Packed3& force);

/// Packs the agents ids[0 .. count) of `from` into their slots of `to`.
void pack_agents(const Vec3Array& from, const int* ids, int count, Packed3& to);

/// The reactions of `count` pairs (pi[e], pj[e]), in order: their forces subtracted from
/// packed_sum[pj[e]], exactly as add_listed_pair_forces() subtracts them (the same bits).
void subtract_reactions(const int* pi, const int* pj, int count, const PairLaw& law,
                        const Packed3& packed_position, Packed3& packed_sum, Packed3& force);

}  // namespace floc
