#include "analysis/neighbourhood.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace floc {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// Agents binned into m^3 cubic cells of the periodic box, each cell's agents contiguous.
struct CellGrid {
  int m = 1;
  double cell = 0;
  std::vector<int> start;  // m^3 + 1 offsets into `agent`
  std::vector<int> agent;

  CellGrid(const std::vector<float>& p, double box, int cells_per_side) : m(cells_per_side) {
    const std::size_t n = p.size() / 3;
    cell = box / m;
    const std::size_t total = static_cast<std::size_t>(m) * m * m;
    std::vector<int> of(n);
    start.assign(total + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
      of[i] = index(coord(p[3 * i]), coord(p[3 * i + 1]), coord(p[3 * i + 2]));
      ++start[static_cast<std::size_t>(of[i]) + 1];
    }
    for (std::size_t c = 0; c < total; ++c) start[c + 1] += start[c];
    std::vector<int> fill(start.begin(), start.end() - 1);
    agent.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      agent[static_cast<std::size_t>(fill[static_cast<std::size_t>(of[i])]++)] =
          static_cast<int>(i);
  }
  int coord(float x) const {
    const int c = static_cast<int>(std::floor(x / cell));
    return ((c % m) + m) % m;
  }
  int index(int x, int y, int z) const {
    auto wrap = [&](int c) { return ((c % m) + m) % m; };
    return (wrap(x) * m + wrap(y)) * m + wrap(z);
  }
  /// Calls f(j) for each agent of the cell at (x, y, z), wrapped.
  template <class F>
  void each_in(int x, int y, int z, F&& f) const {
    const auto c = static_cast<std::size_t>(index(x, y, z));
    for (int k = start[c]; k < start[c + 1]; ++k) f(agent[static_cast<std::size_t>(k)]);
  }
};

double image(double d, double box) {
  return d - box * std::round(d / box);
}

double distance2(const std::vector<float>& p, std::size_t i, std::size_t j, double box) {
  const double dx = image(static_cast<double>(p[3 * j]) - p[3 * i], box);
  const double dy = image(static_cast<double>(p[3 * j + 1]) - p[3 * i + 1], box);
  const double dz = image(static_cast<double>(p[3 * j + 2]) - p[3 * i + 2], box);
  return dx * dx + dy * dy + dz * dz;
}

/// Calls f(i, j) for every ordered pair i != j closer than `radius`, in a fixed order.
template <class F>
void each_pair_within(const std::vector<float>& p, double box, double radius, F&& f) {
  const std::size_t n = p.size() / 3;
  const double r2 = radius * radius;
  const int m = std::min(128, static_cast<int>(std::floor(box / radius)));
  if (m < 3) {  // the 27 cells around one would repeat: every pair instead
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j)
        if (j != i && distance2(p, i, j, box) < r2) f(i, j);
    return;
  }
  const CellGrid grid(p, box, m);
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = grid.coord(p[3 * i]), cy = grid.coord(p[3 * i + 1]),
              cz = grid.coord(p[3 * i + 2]);
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz)
          grid.each_in(cx + dx, cy + dy, cz + dz, [&](int j) {
            const auto u = static_cast<std::size_t>(j);
            if (u != i && distance2(p, i, u, box) < r2) f(i, u);
          });
  }
}

}  // namespace

std::vector<float> neighbour_counts(const std::vector<float>& position, double box, double radius) {
  std::vector<float> count(position.size() / 3, 0.0f);
  if (!(radius > 0)) return count;
  each_pair_within(position, box, radius, [&](std::size_t i, std::size_t) { count[i] += 1; });
  return count;
}

std::vector<float> local_order(const std::vector<float>& position,
                               const std::vector<float>& velocity, double box, double radius) {
  const std::size_t n = position.size() / 3;
  std::vector<double> sum(3 * n, 0.0);
  std::vector<int> count(n, 0);
  if (radius > 0 && velocity.size() >= 3 * n) {
    each_pair_within(position, box, radius, [&](std::size_t i, std::size_t j) {
      const double vx = velocity[3 * j], vy = velocity[3 * j + 1], vz = velocity[3 * j + 2];
      const double norm = std::sqrt(vx * vx + vy * vy + vz * vz);
      ++count[i];
      if (!(norm > 0)) return;
      sum[3 * i] += vx / norm;
      sum[3 * i + 1] += vy / norm;
      sum[3 * i + 2] += vz / norm;
    });
  }
  std::vector<float> order(n, kNaN);
  for (std::size_t i = 0; i < n; ++i) {
    if (count[i] == 0) continue;
    const double x = sum[3 * i], y = sum[3 * i + 1], z = sum[3 * i + 2];
    order[i] = static_cast<float>(std::sqrt(x * x + y * y + z * z) / count[i]);
  }
  return order;
}

std::vector<float> nearest_distances(const std::vector<float>& position, double box) {
  const std::size_t n = position.size() / 3;
  std::vector<float> nearest(n, kNaN);
  if (n < 2) return nearest;
  // About one agent per cell; rings of cells searched outwards until no closer agent can be
  // in the next ring (every agent in ring k + 1 is at least k cells away).
  const int m = std::clamp(static_cast<int>(std::cbrt(static_cast<double>(n))), 1, 128);
  const CellGrid grid(position, box, m);
  const int max_ring = m / 2;
  for (std::size_t i = 0; i < n; ++i) {
    const int cx = grid.coord(position[3 * i]), cy = grid.coord(position[3 * i + 1]),
              cz = grid.coord(position[3 * i + 2]);
    double best = std::numeric_limits<double>::infinity();
    auto visit = [&](int j) {
      const auto u = static_cast<std::size_t>(j);
      if (u != i) best = std::min(best, distance2(position, i, u, box));
    };
    for (int ring = 0; ring <= max_ring; ++ring) {
      for (int dx = -ring; dx <= ring; ++dx)
        for (int dy = -ring; dy <= ring; ++dy)
          for (int dz = -ring; dz <= ring; ++dz)
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) == ring)
              grid.each_in(cx + dx, cy + dy, cz + dz, visit);
      const double reach = ring * grid.cell;
      if (best <= reach * reach) break;
    }
    // Past half the box the rings wrap onto cells already seen: what is left, if anything,
    // is found by looking at everyone.
    if (!std::isfinite(best) || best > std::pow(max_ring * grid.cell, 2))
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) best = std::min(best, distance2(position, i, j, box));
    nearest[i] = static_cast<float>(std::sqrt(best));
  }
  return nearest;
}

}  // namespace floc
