#include "sim/forces.h"

#include <array>
#include <cmath>

#include <omp.h>

#include "sim/parallel.h"

namespace floc {

double noise_magnitude(const ModelParams& model, double h) {
  if (model.noise == 0) return 0;
  return model.noise_convention == NoiseConvention::kPaper ? model.noise * std::sqrt(h)
                                                           : model.noise / std::sqrt(h);
}

namespace {

// The force of each listed pair on its first agent, into f (pairs x 3): independent IEEE
// operations, the same bits whatever -march says.
// Not vectorised: on the CPUs measured (AMD Zen 5) AVX-512 gathers made this loop 2x slower
// than scalar loads.
__attribute__((optimize("no-tree-vectorize"))) void pair_forces(
    const NeighborList& list, int p0, int p1, const double* __restrict px,
    const double* __restrict py, const double* __restrict pz, double box, double cutoff2,
    double strength, double* __restrict fx, double* __restrict fy, double* __restrict fz) {
  const double half = box / 2;
  const int* __restrict pi = list.pair_i();
  const int* __restrict pj = list.pair_j();
  for (int q = p0; q < p1; ++q) {
    const int i = pi[q], j = pj[q];
    const double dx = minimum_image(px[i] - px[j], box, half);
    const double dy = minimum_image(py[i] - py[j], box, half);
    const double dz = minimum_image(pz[i] - pz[j], box, half);
    const double r2 = dx * dx + dy * dy + dz * dz;
    // Beyond R (but inside the skin) the force is exactly zero; r2 -> 1 avoids 0/0 there.
    const bool inside = r2 < cutoff2;
    const double safe = inside ? r2 : 1.0;
    const double s = inside ? strength / (safe * std::sqrt(safe)) : 0.0;
    fx[q] = s * dx;
    fy[q] = s * dy;
    fz[q] = s * dz;
  }
}

// Serially: each pair's force computed once and added in pair order, agent i's sum in
// registers (its pairs are contiguous, its partners later agents), the reaction scattered.
// The same arithmetic, in the same order, as pair_forces + the gather of the threaded path.
// Not vectorised, for the same reason as pair_forces.
__attribute__((optimize("no-tree-vectorize"))) void add_repulsion_serial(
    const NeighborList& list, int n, const double* __restrict px, const double* __restrict py,
    const double* __restrict pz, double box, double cutoff2, double strength, double* ax,
    double* ay, double* az) {
  const double half = box / 2;
  const int* pj = list.pair_j();
  const int* first = list.first_pair();
  for (int i = 0; i < n; ++i) {
    double sx = ax[i], sy = ay[i], sz = az[i];
    const double xi = px[i], yi = py[i], zi = pz[i];
    for (int q = first[i]; q < first[i + 1]; ++q) {
      const int j = pj[q];
      const double dx = minimum_image(xi - px[j], box, half);
      const double dy = minimum_image(yi - py[j], box, half);
      const double dz = minimum_image(zi - pz[j], box, half);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const bool inside = r2 < cutoff2;
      const double safe = inside ? r2 : 1.0;
      const double f = inside ? strength / (safe * std::sqrt(safe)) : 0.0;
      const double fx = f * dx, fy = f * dy, fz = f * dz;
      sx += fx;
      sy += fy;
      sz += fz;
      ax[j] -= fx;
      ay[j] -= fy;
      az[j] -= fz;
    }
    ax[i] = sx;
    ay[i] = sy;
    az[i] = sz;
  }
}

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
    const double r2 = dx * dx + dy * dy + dz * dz;
    const double s = j != i ? strength / (r2 * std::sqrt(r2)) : 0.0;
    sx += s * dx;
    sy += s * dy;
    sz += s * dz;
  }
  ax += sx;
  ay += sy;
  az += sz;
}

}  // namespace

void compute_accelerations(const ModelParams& model, const NeighborList* list,
                           const Vec3Array& position, const Vec3Array& velocity, Vec3Array& heading,
                           const NoiseDraw& noise, Vec3Array& out, ForceScratch& scratch) {
  const int n = position.size();
  const double box = model.box, cutoff2 = model.cutoff * model.cutoff;
  const double strength = model.repulsion / model.mass;
  const double inv_tau = 1.0 / model.relaxation_time, v0 = model.speed;
  const double noise_scale = noise.magnitude / model.mass;
  const double *px = position.x.data(), *py = position.y.data(), *pz = position.z.data();

  // Self-propulsion changes only the speed, along the current heading. Written with
  // selects rather than branches so the loop vectorises.
  double* __restrict hx = heading.x.data();
  double* __restrict hy = heading.y.data();
  double* __restrict hz = heading.z.data();
  const double* __restrict vxs = velocity.x.data();
  const double* __restrict vys = velocity.y.data();
  const double* __restrict vzs = velocity.z.data();
  double* __restrict ax = out.x.data();
  double* __restrict ay = out.y.data();
  double* __restrict az = out.z.data();
  for_each_agent_range(n, [&](int a0, int a1) {
    for (int i = a0; i < a1; ++i) {
      const double vx = vxs[i], vy = vys[i], vz = vzs[i];
      const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
      const bool moving = speed > 0;  // a stopped agent keeps its previous heading
      const double inv_speed = 1 / (moving ? speed : 1.0);
      const double ux = moving ? vx * inv_speed : hx[i];
      const double uy = moving ? vy * inv_speed : hy[i];
      const double uz = moving ? vz * inv_speed : hz[i];
      hx[i] = ux;
      hy[i] = uy;
      hz[i] = uz;
      const double relax = (v0 - speed) * inv_tau;
      ax[i] = ux * relax;
      ay[i] = uy * relax;
      az[i] = uz * relax;
    }
  });
  if (noise_scale != 0)
    for_each_agent(n, [&](int i) {
      const auto u =
          unit_vector(noise.seed, noise.step, static_cast<std::uint32_t>(i), noise.purpose);
      ax[i] += noise_scale * u[0];
      ay[i] += noise_scale * u[1];
      az[i] += noise_scale * u[2];
    });
  if (strength != 0 && list == nullptr)
    for_each_agent(n, [&](int i) {
      repulsion_all_pairs(i, n, px, py, pz, box, strength, ax[i], ay[i], az[i]);
    });
  if (strength == 0 || list == nullptr) return;

  // Each pair once, then added to both agents in increasing pair order (see neighbor_list.h).
  const int pairs = list->pair_count();
  Vec3Array& pair_force = scratch.pair_force;
  if (pair_force.size() < pairs) pair_force.resize_keep(pairs + pairs / 4);
  if (!list->slots()) {  // built for the serial path (N < kParallelAgents)
    add_repulsion_serial(*list, n, px, py, pz, box, cutoff2, strength, ax, ay, az);
    return;
  }
  // On threads, in the list's slot space (agents in cell order, so partners are close in
  // memory): all pair forces first, then each slot gathers its incident pairs.
  double* fx = pair_force.x.data();
  double* fy = pair_force.y.data();
  double* fz = pair_force.z.data();
  const int* order = list->order();
  Vec3Array& sorted = scratch.sorted_position;
  if (sorted.size() != n) sorted.resize(n);
  double* sx = sorted.x.data();
  double* sy = sorted.y.data();
  double* sz = sorted.z.data();
#pragma omp parallel
  {
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      sx[k] = px[order[k]];
      sy[k] = py[order[k]];
      sz[k] = pz[order[k]];
    }
    const int threads = omp_get_num_threads(), t = omp_get_thread_num();
    pair_forces(*list, static_cast<int>(static_cast<long>(pairs) * t / threads),
                static_cast<int>(static_cast<long>(pairs) * (t + 1) / threads), sx, sy, sz, box,
                cutoff2, strength, fx, fy, fz);
#pragma omp barrier
    const int* incident = list->incident();
    const int* first = list->first_incident();
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      const int a = order[k];
      double gx = ax[a], gy = ay[a], gz = az[a];
      for (int e = first[k]; e < first[k + 1]; ++e) {
        const int code = incident[e], q = code >> 1;
        if (code & 1) {  // k is the pair's second member: the reaction
          gx -= fx[q];
          gy -= fy[q];
          gz -= fz[q];
        } else {
          gx += fx[q];
          gy += fy[q];
          gz += fz[q];
        }
      }
      ax[a] = gx;
      ay[a] = gy;
      az[a] = gz;
    }
  }
}

}  // namespace floc
