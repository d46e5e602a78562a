#include "sim/pair_kernel.h"

#include <algorithm>
#include <limits>

#include "sim/simd.h"

namespace floc {

void pack(const Vec3Array& from, int a0, int a1, Packed3& to) {
  simd_kernels().pack(from.x.data(), from.y.data(), from.z.data(), a0, a1, to.data());
}

void pack_agents(const Vec3Array& from, const int* ids, int count, Packed3& to) {
  double* out = to.data();
  for (int e = 0; e < count; ++e) {
    const auto i = static_cast<std::size_t>(ids[e]);
    double* o = out + 4 * i;
    o[0] = from.x[i];
    o[1] = from.y[i];
    o[2] = from.z[i];
    o[3] = 0;
  }
}

void unpack(const Packed3& from, int a0, int a1, Vec3Array& to) {
  simd_kernels().unpack(from.data(), a0, a1, to.x.data(), to.y.data(), to.z.data());
}

// Rows from which their lengths are as good as random to the branch predictor. Measured
// here (Zen 5): the masked loop is ~8% slower at N = 10^4 and ~8% faster at 10^5.
constexpr int kManyRows = 20000;

void add_listed_pair_forces(const ListedPairs& pairs, int a0, int a1, int limit, int sink,
                            int packed_to, const Vec3Array& position, Vec3Array& out,
                            Packed3& packed_position, Packed3& packed_sum, Packed3& force) {
  const int *first = pairs.first, *pj = pairs.pj;
  // Blocks of agents whose pairs' forces (about 4 pairs per agent at the paper's density,
  // 32 bytes each) stay in L1/L2 between being computed and added. Block by block is pair
  // order: a block's reactions land on later agents, before those add their own pairs.
  // Agents are packed just before a block first reaches them and unpacked as soon as their
  // block is done. (Meant to keep only a window of agents around the block packed; but with
  // agents sorted by cell, the pairs wrapping around the box in z reach the last agents from
  // the first blocks, so nearly everything is packed at once: at 10^5 agents this measured
  // the same as packing everything up front.)
  constexpr int kBlock = 256;
  int packed = std::max(a0, packed_to);  // agents [a0, packed) are packed
  const SimdKernels& kernels = simd_kernels();
  // One thread with every agent, few enough pairs for their forces to stay in L2: every
  // pair's force first, then every agent's sum gathered from them. Each sum is then written
  // once, where scattering the reactions makes an update wait for the one before whenever
  // two pairs share a partner. (Out of cache the gathers cost more than that: blocks below.)
  const int count = first[a1] - first[a0];
  if (pairs.incoming != nullptr && a0 == 0 && a1 == pairs.agents && limit >= pairs.agents &&
      count <= kGatheredPairs) {
    pack(position, packed, a1, packed_position);
    pack(out, packed, a1, packed_sum);
    force.reserve_slots(count);
    kernels.pair_forces(pairs.pi, pj, 0, count, pairs.law, packed_position.data(), force.data());
    kernels.gather_rows(first, pairs.first_incoming, pairs.incoming, a0, a1, force.data(),
                        packed_sum.data());
    unpack(packed_sum, a0, a1, out);
    return;
  }
  // The agents that pairs wrapping around the box reach from the first blocks: packed first,
  // so that the window does not have to stretch to them.
  const int tail = pairs.wrap_from < pairs.agents ? std::max(packed, pairs.wrap_from)
                                                  : std::numeric_limits<int>::max();
  if (tail < pairs.agents) {
    pack(position, tail, pairs.agents, packed_position);
    pack(out, tail, std::min(pairs.agents, limit), packed_sum);
  }
  const bool many_rows = a1 - a0 >= kManyRows;
  for (int b0 = a0; b0 < a1; b0 += kBlock) {
    const int b1 = std::min(a1, b0 + kBlock);
    int reach = b1;
    for (int q = first[b0]; q < first[b1]; ++q)
      reach = std::max(reach, pj[q] < tail ? pj[q] + 1 : 0);
    reach = std::min(reach, tail);
    if (reach > packed) {
      pack(position, packed, reach, packed_position);
      pack(out, packed, std::min(reach, limit), packed_sum);
      packed = reach;
    }
    force.reserve_slots(first[b1] - first[b0]);
    // First every pair's force, and its reaction on the partner (an earlier agent's pair:
    // already due); then each agent's own pairs, added in pair order.
    const int q0 = first[b0];
    kernels.forces_and_reactions(pairs.pi, pj, q0, first[b1], limit, sink, pairs.law,
                                 packed_position.data(), force.data(), packed_sum.data());
    kernels.add_rows(first, b0, b1, q0, force.data(), packed_sum.data(), many_rows);
    unpack(packed_sum, b0, b1, out);
  }
}

void subtract_reactions(const int* pi, const int* pj, int count, const PairLaw& law,
                        const Packed3& packed_position, Packed3& packed_sum, Packed3& force) {
  force.reserve_slots(count);
  simd_kernels().forces_and_reactions(pi, pj, 0, count, std::numeric_limits<int>::max(), 0, law,
                                      packed_position.data(), force.data(), packed_sum.data());
}

}  // namespace floc
