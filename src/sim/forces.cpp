#include "sim/forces.h"

#include <array>
#include <cmath>

#include "sim/parallel.h"

namespace floc {

double noise_magnitude(const ModelParams& model, double h) {
  if (model.noise == 0) return 0;
  return model.noise_convention == NoiseConvention::kPaper ? model.noise * std::sqrt(h)
                                                           : model.noise / std::sqrt(h);
}

namespace {

// The pair loop works on GCC vectors: the compiler maps them onto whatever SIMD the target
// has, and because every lane does the same IEEE operations in the same order, the bits do
// not depend on -march.
static_assert(NeighborList::kLanes == 4);

// Four partners of one agent in one GCC vector.
using V4 = double __attribute__((vector_size(4 * sizeof(double))));
using M4 = long long __attribute__((vector_size(4 * sizeof(long long))));

inline V4 lane_minimum_image(V4 d, double box, double half) {
  const V4 zero = {0, 0, 0, 0};
  const V4 plus = {box, box, box, box};
  return d - (d > half ? plus : zero) + (d < -half ? plus : zero);
}

// The repulsion of one block: agent i and four partners j[0..3]. Lanes of padding (j == i)
// and of partners at or beyond R give exactly zero. Returns the block's sum, its lanes
// added in a fixed order, so the bits do not depend on who runs it or on -march.
inline std::array<double, 3> repulsion_block(int i, const int* j, const double* px,
                                             const double* py, const double* pz, double box,
                                             double cutoff2, double strength) {
  const double half = box / 2;
  const V4 zero = {0, 0, 0, 0};
  const V4 one = {1, 1, 1, 1};
  const V4 xi = {px[i], px[i], px[i], px[i]};
  const V4 yi = {py[i], py[i], py[i], py[i]};
  const V4 zi = {pz[i], pz[i], pz[i], pz[i]};
  const V4 xj = {px[j[0]], px[j[1]], px[j[2]], px[j[3]]};
  const V4 yj = {py[j[0]], py[j[1]], py[j[2]], py[j[3]]};
  const V4 zj = {pz[j[0]], pz[j[1]], pz[j[2]], pz[j[3]]};
  const M4 self = {i, i, i, i};
  const M4 jv = {j[0], j[1], j[2], j[3]};
  const V4 dx = lane_minimum_image(xi - xj, box, half);
  const V4 dy = lane_minimum_image(yi - yj, box, half);
  const V4 dz = lane_minimum_image(zi - zj, box, half);
  const V4 r2 = dx * dx + dy * dy + dz * dz;
  const M4 inside = (r2 < cutoff2) & (jv != self);
  const V4 safe_r2 = inside ? r2 : one;  // no lane divides by zero
  V4 root;
  for (int l = 0; l < 4; ++l) root[l] = __builtin_sqrt(safe_r2[l]);
  const V4 s = inside ? strength / (safe_r2 * root) : zero;
  const V4 fx = s * dx, fy = s * dy, fz = s * dz;
  return {(fx[0] + fx[1]) + (fx[2] + fx[3]), (fy[0] + fy[1]) + (fy[2] + fy[3]),
          (fz[0] + fz[1]) + (fz[2] + fz[3])};
}

// Repulsion from the neighbour list for agents [a0, a1): one flat loop over their blocks
// (no per-agent loop, whose unpredictable exits cost more than the arithmetic for rows of
// a few blocks), four blocks per iteration so their sqrt/div latencies overlap.
void add_repulsion_blocks(const NeighborList& list, int a0, int a1, const double* px,
                          const double* py, const double* pz, double box, double cutoff2,
                          double strength, Vec3Array& out) {
  const int* blocks = list.blocks();
  const int* owner = list.block_agent();
  const int b0 = list.first_block()[a0], b1 = list.first_block()[a1];
  double* ox = out.x.data();
  double* oy = out.y.data();
  double* oz = out.z.data();
  auto block = [&](int b) {
    return repulsion_block(owner[b], blocks + 4 * static_cast<std::size_t>(b), px, py, pz, box,
                           cutoff2, strength);
  };
  auto add = [&](int b, const std::array<double, 3>& f) {
    const int i = owner[b];
    ox[i] += f[0];
    oy[i] += f[1];
    oz[i] += f[2];
  };
  int b = b0;
  for (; b + 4 <= b1; b += 4) {
    const auto f0 = block(b), f1 = block(b + 1), f2 = block(b + 2), f3 = block(b + 3);
    add(b, f0);  // in block order: an agent's sum is the same however blocks are grouped
    add(b + 1, f1);
    add(b + 2, f2);
    add(b + 3, f3);
  }
  for (; b < b1; ++b) add(b, block(b));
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
  if (strength != 0 && list != nullptr)
    for_each_agent_range(n, [&](int a0, int a1) {
      add_repulsion_blocks(*list, a0, a1, px, py, pz, box, cutoff2, strength, out);
    });
}

}  // namespace floc
