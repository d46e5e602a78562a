#include "sim/forces.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <omp.h>

#include "sim/lanes.h"
#include "sim/pair_kernel.h"
#include "sim/parallel.h"
#include "sim/simd.h"

namespace floc {

double noise_magnitude(const ModelParams& model, double h) {
  if (model.noise == 0) return 0;
  return model.noise_convention == NoiseConvention::kPaper ? model.noise * std::sqrt(h)
                                                           : model.noise / std::sqrt(h);
}

namespace {

// No cutoff: every other agent, in index order, nearest image.
inline void repulsion_all_pairs(int i, int n, const double* px, const double* py, const double* pz,
                                double box, double strength, double& ax, double& ay, double& az) {
  const double half = box / 2;
  const auto idx = static_cast<std::size_t>(i);
  const double xi = px[idx], yi = py[idx], zi = pz[idx];
  double sx = 0, sy = 0, sz = 0;
  for (int j = 0; j < n; ++j) {
    const auto jdx = static_cast<std::size_t>(j);
    const double dx = minimum_image(xi - px[jdx], box, half);
    const double dy = minimum_image(yi - py[jdx], box, half);
    const double dz = minimum_image(zi - pz[jdx], box, half);
    const double s =
        repulsion_over_r3<ScalarLanes>(norm2<ScalarLanes>(dx, dy, dz), j != i, strength);
    sx += s * dx;
    sy += s * dy;
    sz += s * dz;
  }
  ax += sx;
  ay += sy;
  az += sz;
}

// The ranges and cross lists of the threaded scatter (see ForceScratch) for `threads`
// threads: ranges split the agents so that each holds about the same number of pairs.
void plan_threaded_scatter(const NeighborList& list, int n, int threads, ForceScratch& plan) {
  const int pairs = list.pair_count();
  const int* first = list.first_pair();
  const int* pi = list.pair_i();
  const int* pj = list.pair_j();
  std::vector<int> owner(static_cast<std::size_t>(n));
  // Splits the agents where the running pair count reaches each thread's share; counts the
  // pairs whose second member lies in a later range than the first (each costs its second
  // member's thread about what an own pair costs).
  auto split = [&](const std::vector<double>& share) {
    plan.range.assign(static_cast<std::size_t>(threads) + 1, n);
    plan.range[0] = 0;
    int agent = 0;
    double target = 0;
    for (int t = 1; t < threads; ++t) {
      target += share[static_cast<std::size_t>(t) - 1];
      while (agent < n && first[agent] < target) ++agent;
      plan.range[static_cast<std::size_t>(t)] = agent;
    }
    for (int t = 0; t < threads; ++t)
      for (int a = plan.range[static_cast<std::size_t>(t)];
           a < plan.range[static_cast<std::size_t>(t) + 1]; ++a)
        owner[static_cast<std::size_t>(a)] = t;
    plan.cross_first.assign(static_cast<std::size_t>(threads) + 1, 0);
    for (int q = 0; q < pairs; ++q) {
      const int tj = owner[static_cast<std::size_t>(pj[q])];
      if (owner[static_cast<std::size_t>(pi[q])] != tj)
        ++plan.cross_first[static_cast<std::size_t>(tj) + 1];
    }
  };
  // Equal pair counts first; then own pairs + crossing pairs made equal (the crossing
  // counts barely move with the boundaries, so one correction suffices).
  std::vector<double> share(static_cast<std::size_t>(threads),
                            static_cast<double>(pairs) / threads);
  split(share);
  double crossing = 0;
  for (int t = 0; t < threads; ++t) crossing += plan.cross_first[static_cast<std::size_t>(t) + 1];
  for (int t = 0; t < threads; ++t)
    share[static_cast<std::size_t>(t)] = std::max(
        0.0, (pairs + crossing) / threads - plan.cross_first[static_cast<std::size_t>(t) + 1]);
  split(share);
  for (int t = 0; t < threads; ++t)
    plan.cross_first[static_cast<std::size_t>(t) + 1] +=
        plan.cross_first[static_cast<std::size_t>(t)];
  plan.cross_i.resize(static_cast<std::size_t>(plan.cross_first.back()));
  plan.cross_j.resize(static_cast<std::size_t>(plan.cross_first.back()));
  std::vector<int> fill(plan.cross_first.begin(), plan.cross_first.end() - 1);
  for (int q = 0; q < pairs; ++q) {
    const int tj = owner[static_cast<std::size_t>(pj[q])];
    if (owner[static_cast<std::size_t>(pi[q])] != tj) {
      const auto e = static_cast<std::size_t>(fill[static_cast<std::size_t>(tj)]++);
      plan.cross_i[e] = pi[q];
      plan.cross_j[e] = pj[q];
    }
  }
  // The agents past its own range whose positions each thread's pairs need, each once
  // (pairs come in order of their first member, so the owners of first members ascend).
  plan.beyond.clear();
  plan.beyond_first.assign(static_cast<std::size_t>(threads) + 1, 0);
  std::vector<int> mark(static_cast<std::size_t>(n), -1);
  for (int q = 0; q < pairs; ++q) {
    const int ti = owner[static_cast<std::size_t>(pi[q])];
    const auto j = static_cast<std::size_t>(pj[q]);
    if (owner[j] != ti && mark[j] != ti) {
      mark[j] = ti;
      plan.beyond.push_back(pj[q]);
      ++plan.beyond_first[static_cast<std::size_t>(ti) + 1];
    }
  }
  for (int t = 0; t < threads; ++t)
    plan.beyond_first[static_cast<std::size_t>(t) + 1] +=
        plan.beyond_first[static_cast<std::size_t>(t)];
  plan.built_for = list.builds();
  plan.threads = threads;
}

// Self-propulsion and the noise kick of agents [a0, a1): the first terms of their sums.
// Self-propulsion changes only the speed, along the current heading (kernels.h).
void propel(const ModelParams& model, const Vec3Array& velocity, Vec3Array& heading,
            const NoiseDraw& noise, Vec3Array& out, int a0, int a1) {
  const double noise_scale = noise.magnitude / model.mass;
  simd_kernels().propel(a0, a1, model.speed, 1.0 / model.relaxation_time, cxyz(velocity),
                        xyz(heading), xyz(out));
  if (noise_scale == 0) return;
  const NoiseKey key{noise.seed, noise.step, static_cast<std::uint32_t>(noise.purpose)};
  simd_kernels().add_noise(a0, a1, key, noise.ids, noise_scale, xyz(out));
}

PairLaw pair_law(const ModelParams& model) {
  return {model.box, model.cutoff * model.cutoff, model.repulsion / model.mass};
}

}  // namespace

bool prepare_thread_accelerations(const ModelParams& model, const NeighborList* list, int n,
                                  int threads, ForceScratch& scratch) {
  if (list == nullptr || model.repulsion == 0 || !list->identity_order() || threads < 2)
    return false;
  simd_kernels();  // chosen here, not first inside the parallel region
  if (scratch.built_for != list->builds() || scratch.threads != threads)
    plan_threaded_scatter(*list, n, threads, scratch);
  // One packed sum array, shared (each thread writes its own agents' slots and its own
  // sinks); each thread its own packed positions (of every agent it reads: no thread waits
  // for another) and block of pair forces.
  if (scratch.pair_force.size() < static_cast<std::size_t>(threads)) {
    scratch.pair_force.resize(static_cast<std::size_t>(threads));
    scratch.packed_position.resize(static_cast<std::size_t>(threads));
  }
  for (Packed3& p : scratch.packed_position) p.reserve_slots(n);
  scratch.packed_sum.reserve_slots(n + 8 * threads);
  return true;
}

void thread_accelerations(const ModelParams& model, const NeighborList& list,
                          const Vec3Array& position, const Vec3Array& velocity, Vec3Array& heading,
                          const NoiseDraw& noise, Vec3Array& out, ForceScratch& scratch, int t) {
  // Thread t owns a range of agents holding about its share of the pairs. It starts their
  // sums, subtracts the reactions of the pairs of earlier ranges that reach into its own
  // (computing those few forces itself, with the same operations), then adds its own pairs
  // as the serial loop does, the reactions on later ranges left to their owners. No thread
  // writes another's agents or waits for another; every agent gets the serial loop's sum,
  // in its order.
  const int n = position.size();
  const auto k = static_cast<std::size_t>(t);
  const int a0 = scratch.range[k], a1 = scratch.range[k + 1];
  propel(model, velocity, heading, noise, out, a0, a1);
  const ListedPairs listed{list.first_pair(), list.pair_i(), list.pair_j(), pair_law(model)};
  Packed3& packed_position = scratch.packed_position[k];
  pack(position, a0, a1, packed_position);
  pack(out, a0, a1, scratch.packed_sum);
  const int c0 = scratch.cross_first[k], crossing = scratch.cross_first[k + 1] - c0;
  pack_agents(position, scratch.cross_i.data() + c0, crossing, packed_position);
  const int b0 = scratch.beyond_first[k];
  pack_agents(position, scratch.beyond.data() + b0, scratch.beyond_first[k + 1] - b0,
              packed_position);
  subtract_reactions(scratch.cross_i.data() + c0, scratch.cross_j.data() + c0, crossing, listed.law,
                     packed_position, scratch.packed_sum, scratch.pair_force[k]);
  add_listed_pair_forces(listed, a0, a1, a1, n + 8 * t, n, position, out, packed_position,
                         scratch.packed_sum, scratch.pair_force[k]);
}

void compute_accelerations(const ModelParams& model, const NeighborList* list,
                           const Vec3Array& position, const Vec3Array& velocity, Vec3Array& heading,
                           const NoiseDraw& noise, Vec3Array& out, ForceScratch& scratch) {
  const int n = position.size();
  const double box = model.box, strength = model.repulsion / model.mass;
  const double *px = position.x.data(), *py = position.y.data(), *pz = position.z.data();

  // On threads with the agents stored in slot order, each thread does everything for its own
  // range in one parallel region.
  const int threads = omp_get_max_threads();
  if (prepare_thread_accelerations(model, list, n, threads, scratch)) {
#pragma omp parallel num_threads(threads)
    thread_accelerations(model, *list, position, velocity, heading, noise, out, scratch,
                         omp_get_thread_num());
    return;
  }
  for_each_agent_range(
      n, [&](int a0, int a1) { propel(model, velocity, heading, noise, out, a0, a1); });
  double* ax = out.x.data();
  double* ay = out.y.data();
  double* az = out.z.data();
  if (strength != 0 && list == nullptr)
    for_each_agent(n, [&](int i) {
      repulsion_all_pairs(i, n, px, py, pz, box, strength, ax[i], ay[i], az[i]);
    });
  if (strength == 0 || list == nullptr) return;

  // Each pair once, then added to both agents in increasing pair order (see neighbor_list.h),
  // serially: a list built for the serial path (N < kParallelAgents), or a slot-space list
  // whose slots are the stored agents, on one thread.
  ListedPairs listed{list->first_pair(), list->pair_i(), list->pair_j(), pair_law(model)};
  listed.wrap_from = list->wrap_from();  // agents sorted by cell: the wrap-around partners
  listed.agents = n;
  listed.first_incoming = list->first_incoming();  // gathered sums for small lists
  listed.incoming = list->incoming();
  if (scratch.pair_force.empty()) scratch.pair_force.resize(1);
  if (scratch.packed_position.empty()) scratch.packed_position.resize(1);
  scratch.packed_position[0].reserve_slots(n + 8);
  scratch.packed_sum.reserve_slots(n + 8);
  auto add_pairs = [&](const Vec3Array& at, Vec3Array& sum) {
    add_listed_pair_forces(listed, 0, n, n, n, 0, at, sum, scratch.packed_position[0],
                           scratch.packed_sum, scratch.pair_force[0]);
  };
  if (!list->slots() || list->identity_order()) {
    add_pairs(position, out);
    return;
  }
  // A slot-space list whose slots are not the stored agents (relabel_agents_as_slots() was
  // not called): the same loop on copies in slot order, the sums then put back.
  const int* order = list->order();
  Vec3Array &sorted = scratch.sorted_position, &sorted_sum = scratch.sorted_sum;
  sorted.resize_keep(n);
  sorted_sum.resize_keep(n);
  for (int k = 0; k < n; ++k) {
    const auto a = static_cast<std::size_t>(order[k]), kk = static_cast<std::size_t>(k);
    sorted.x[kk] = px[a];
    sorted.y[kk] = py[a];
    sorted.z[kk] = pz[a];
    sorted_sum.x[kk] = ax[a];
    sorted_sum.y[kk] = ay[a];
    sorted_sum.z[kk] = az[a];
  }
  add_pairs(sorted, sorted_sum);
  for (int k = 0; k < n; ++k) {
    const auto a = static_cast<std::size_t>(order[k]), kk = static_cast<std::size_t>(k);
    ax[a] = sorted_sum.x[kk];
    ay[a] = sorted_sum.y[kk];
    az[a] = sorted_sum.z[kk];
  }
}

}  // namespace floc
