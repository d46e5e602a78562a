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

// The force of each listed pair on its first agent, into f (pairs x 3). A plain loop of
// independent IEEE operations that the compiler vectorises with gathers; each element gets
// the same bits whatever the vector width, so -march does not change results.
void pair_forces(const NeighborList& list, int p0, int p1, const double* __restrict px,
                 const double* __restrict py, const double* __restrict pz, double box,
                 double cutoff2, double strength, double* __restrict fx, double* __restrict fy,
                 double* __restrict fz) {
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

// No cutoff: every other agent, in index order, nearest image.
inline void repulsion_all_pairs(int i, int n, const double* px, const double* py,
                                const double* pz, double box, double strength, double& ax,
                                double& ay, double& az) {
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
                           const Vec3Array& position, const Vec3Array& velocity,
                           Vec3Array& heading, const NoiseDraw& noise, Vec3Array& out,
                           Vec3Array& pair_force) {
  const int n = position.size();
  const double box = model.box, cutoff2 = model.cutoff * model.cutoff;
  const double strength = model.repulsion / model.mass;
  const double inv_tau = 1.0 / model.relaxation_time, v0 = model.speed;
  const double noise_scale = noise.magnitude / model.mass;
  const double *px = position.x.data(), *py = position.y.data(), *pz = position.z.data();

  for_each_agent(n, [&](int i) {
    const auto idx = static_cast<std::size_t>(i);
    // Self-propulsion changes only the speed, along the current heading.
    const double vx = velocity.x[idx], vy = velocity.y[idx], vz = velocity.z[idx];
    const double speed = std::sqrt(vx * vx + vy * vy + vz * vz);
    double ux, uy, uz;
    if (speed > 0) {
      const double inv_speed = 1 / speed;
      ux = vx * inv_speed;
      uy = vy * inv_speed;
      uz = vz * inv_speed;
      heading.x[idx] = ux;
      heading.y[idx] = uy;
      heading.z[idx] = uz;
    } else {  // the heading of a stopped agent is undefined: keep the previous one
      ux = heading.x[idx];
      uy = heading.y[idx];
      uz = heading.z[idx];
    }
    const double relax = (v0 - speed) * inv_tau;
    double ax = ux * relax, ay = uy * relax, az = uz * relax;

    if (strength != 0 && list == nullptr)
      repulsion_all_pairs(i, n, px, py, pz, box, strength, ax, ay, az);
    if (noise_scale != 0) {
      const auto u = unit_vector(noise.seed, noise.step, static_cast<std::uint32_t>(i),
                                 noise.purpose);
      ax += noise_scale * u[0];
      ay += noise_scale * u[1];
      az += noise_scale * u[2];
    }
    out.x[idx] = ax;
    out.y[idx] = ay;
    out.z[idx] = az;
  });
  if (strength == 0 || list == nullptr) return;

  // Each pair once, then added to both agents in increasing pair order (see neighbor_list.h).
  const int pairs = list->pair_count();
  if (pair_force.size() < pairs) pair_force.resize_keep(pairs + pairs / 4);
  double* fx = pair_force.x.data();
  double* fy = pair_force.y.data();
  double* fz = pair_force.z.data();
  double* ox = out.x.data();
  double* oy = out.y.data();
  double* oz = out.z.data();
  if (n < kParallelAgents) {
    pair_forces(*list, 0, pairs, px, py, pz, box, cutoff2, strength, fx, fy, fz);
    // Scatter in pair order. Agent i's own pairs are contiguous and its partners j > i,
    // so its sum can stay in registers while the reactions go to later agents.
    const int* pj = list->pair_j();
    const int* first = list->first_pair();
    for (int i = 0; i < n; ++i) {
      double ax = ox[i], ay = oy[i], az = oz[i];
      for (int q = first[i]; q < first[i + 1]; ++q) {
        const int j = pj[q];
        ax += fx[q];
        ay += fy[q];
        az += fz[q];
        ox[j] -= fx[q];
        oy[j] -= fy[q];
        oz[j] -= fz[q];
      }
      ox[i] = ax;
      oy[i] = ay;
      oz[i] = az;
    }
    return;
  }
#pragma omp parallel
  {
    const int threads = omp_get_num_threads(), t = omp_get_thread_num();
    pair_forces(*list, static_cast<int>(static_cast<long>(pairs) * t / threads),
                static_cast<int>(static_cast<long>(pairs) * (t + 1) / threads), px, py, pz, box,
                cutoff2, strength, fx, fy, fz);
#pragma omp barrier
    const int* incident = list->incident();
    const int* first = list->first_incident();
#pragma omp for schedule(static)
    for (int k = 0; k < n; ++k) {
      double ax = ox[k], ay = oy[k], az = oz[k];
      for (int e = first[k]; e < first[k + 1]; ++e) {
        const int code = incident[e], q = code >> 1;
        if (code & 1) {  // k is the pair's second agent: the reaction
          ax -= fx[q];
          ay -= fy[q];
          az -= fz[q];
        } else {
          ax += fx[q];
          ay += fy[q];
          az += fz[q];
        }
      }
      ox[k] = ax;
      oy[k] = ay;
      oz[k] = az;
    }
  }
}

}  // namespace floc
