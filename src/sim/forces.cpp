#include "sim/forces.h"

#include <cmath>

#include "sim/parallel.h"

namespace floc {

double noise_magnitude(const ModelParams& model, double h) {
  if (model.noise == 0) return 0;
  return model.noise_convention == NoiseConvention::kPaper ? model.noise * std::sqrt(h)
                                                           : model.noise / std::sqrt(h);
}

namespace {

// Four lanes of doubles as a GCC vector: the compiler maps them onto whatever SIMD the
// target has (two SSE2 registers, one AVX register, ...), and because every lane does the
// same IEEE operations in the same order, the bits do not depend on -march.
using Lanes = double __attribute__((vector_size(4 * sizeof(double))));
using LaneMask = long long __attribute__((vector_size(4 * sizeof(long long))));
static_assert(NeighborList::kLanes == 4);

inline Lanes lane_minimum_image(Lanes d, double box, double half) {
  const Lanes zero = {0, 0, 0, 0};
  const Lanes plus = {box, box, box, box};
  return d - (d > half ? plus : zero) + (d < -half ? plus : zero);
}

inline Lanes lane_sqrt(Lanes v) {
  Lanes r;
  for (int l = 0; l < 4; ++l) r[l] = __builtin_sqrt(v[l]);
  return r;
}

// Repulsion on agent i from the agents of its neighbour row, four partners at a time,
// the lanes summed in a fixed order at the end.
inline void repulsion_from_row(int i, const int* row, int length, const double* px,
                               const double* py, const double* pz, double box, double cutoff2,
                               double strength, double& ax, double& ay, double& az) {
  const double half = box / 2;
  const auto idx = static_cast<std::size_t>(i);
  const Lanes xi = {px[idx], px[idx], px[idx], px[idx]};
  const Lanes yi = {py[idx], py[idx], py[idx], py[idx]};
  const Lanes zi = {pz[idx], pz[idx], pz[idx], pz[idx]};
  const Lanes zero = {0, 0, 0, 0};
  const Lanes one = {1, 1, 1, 1};
  const LaneMask self = {i, i, i, i};
  Lanes sx = zero, sy = zero, sz = zero;
  for (int k = 0; k < length; k += 4) {
    const int* j = row + k;
    const Lanes xj = {px[j[0]], px[j[1]], px[j[2]], px[j[3]]};
    const Lanes yj = {py[j[0]], py[j[1]], py[j[2]], py[j[3]]};
    const Lanes zj = {pz[j[0]], pz[j[1]], pz[j[2]], pz[j[3]]};
    const LaneMask jv = {j[0], j[1], j[2], j[3]};
    const Lanes dx = lane_minimum_image(xi - xj, box, half);
    const Lanes dy = lane_minimum_image(yi - yj, box, half);
    const Lanes dz = lane_minimum_image(zi - zj, box, half);
    const Lanes r2 = dx * dx + dy * dy + dz * dz;
    // Padding entries (j == i) and partners at or beyond R contribute exactly zero; r2 is
    // replaced by 1 there so no lane divides by zero.
    const LaneMask inside = (r2 < cutoff2) & (jv != self);
    const Lanes safe_r2 = inside ? r2 : one;
    const Lanes s = inside ? strength / (safe_r2 * lane_sqrt(safe_r2)) : zero;
    sx += s * dx;
    sy += s * dy;
    sz += s * dz;
  }
  ax += (sx[0] + sx[1]) + (sx[2] + sx[3]);
  ay += (sy[0] + sy[1]) + (sy[2] + sy[3]);
  az += (sz[0] + sz[1]) + (sz[2] + sz[3]);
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
                           Vec3Array& heading, const NoiseDraw& noise, Vec3Array& out) {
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

    if (strength != 0) {
      if (list != nullptr)
        repulsion_from_row(i, list->row(i), list->row_length(i), px, py, pz, box, cutoff2,
                           strength, ax, ay, az);
      else
        repulsion_all_pairs(i, n, px, py, pz, box, strength, ax, ay, az);
    }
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
}

}  // namespace floc
