#include "analysis/structure.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

namespace floc {

namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d image(const Vec3Array& p, std::size_t i, std::size_t j, double box) {
  auto d = [box](double v) { return v - box * std::round(v / box); };
  return {d(p.x[j] - p.x[i]), d(p.y[j] - p.y[i]), d(p.z[j] - p.z[i])};
}

// For each agent, its `k` nearest others (minimum image), nearest first. O(N^2 log k): the
// structure is sampled at log-spaced times, not every step.
std::vector<std::vector<std::size_t>> nearest(const Vec3Array& p, double box, int k) {
  const std::size_t n = p.x.size();
  std::vector<std::vector<std::size_t>> out(n);
  std::vector<std::pair<double, std::size_t>> d(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t m = 0;
    for (std::size_t j = 0; j < n; ++j)
      if (j != i) d[m++] = {image(p, i, j, box).squaredNorm(), j};
    const std::size_t take = std::min<std::size_t>(static_cast<std::size_t>(k), m);
    std::partial_sort(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(take),
                      d.begin() + static_cast<std::ptrdiff_t>(m));
    for (std::size_t q = 0; q < take; ++q) out[i].push_back(d[q].second);
  }
  return out;
}

// Y_lm(theta, phi) up to the phase of m (which |q_lm|^2 does not see), m >= 0.
std::complex<double> harmonic(int l, int m, const Eigen::Vector3d& r) {
  const double len = r.norm();
  const double c = std::clamp(r.z() / len, -1.0, 1.0);
  const double phi = std::atan2(r.y(), r.x());
  double ratio = 1;  // (l - m)! / (l + m)!
  for (int k = l - m + 1; k <= l + m; ++k) ratio /= k;
  const double norm = std::sqrt((2 * l + 1) / (4 * kPi) * ratio);
  return std::polar(
      norm * std::assoc_legendre(static_cast<unsigned>(l), static_cast<unsigned>(m), c), m * phi);
}

double bond_order_of(const Vec3Array& p, double box, int l,
                     const std::vector<std::vector<std::size_t>>& bonds) {
  double sum = 0;
  for (std::size_t i = 0; i < bonds.size(); ++i) {
    if (bonds[i].empty()) continue;
    double power = 0;
    for (int m = 0; m <= l; ++m) {
      std::complex<double> q = 0;
      for (std::size_t j : bonds[i]) q += harmonic(l, m, image(p, i, j, box));
      q /= static_cast<double>(bonds[i].size());
      power += (m == 0 ? 1.0 : 2.0) * std::norm(q);  // m and -m alike
    }
    sum += std::sqrt(4 * kPi / (2 * l + 1) * power);
  }
  return sum / static_cast<double>(bonds.size());
}

}  // namespace

double bond_order(const Vec3Array& position, double box, int l, int neighbours) {
  return bond_order_of(position, box, l, nearest(position, box, neighbours));
}

StructureSample structure_of(const Vec3Array& p, const Vec3Array& v, double box, int neighbours) {
  const std::size_t n = p.x.size();
  if (n < 2 || v.x.size() != n) throw std::invalid_argument("structure: needs 2 or more agents");
  StructureSample s;
  // The velocity order tensor.
  Eigen::Matrix3d q = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean_u = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3d u(v.x[i], v.y[i], v.z[i]);
    const double speed = u.norm();
    if (speed > 0) u /= speed;
    q += u * u.transpose();
    mean_u += u;
  }
  q /= static_cast<double>(n);
  mean_u /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> qe(q);
  for (int k = 0; k < 3; ++k) s.q_eigen[static_cast<std::size_t>(k)] = qe.eigenvalues()[2 - k];
  s.polar = mean_u.norm();
  s.nematic = (3 * s.q_eigen[0] - 1) / 2;

  // The gyration tensor about the periodic centroid (each axis's circular mean).
  Eigen::Vector3d centre;
  for (int a = 0; a < 3; ++a) {
    const AlignedDoubles& x = a == 0 ? p.x : a == 1 ? p.y : p.z;
    double c = 0, sn = 0;
    for (double xi : x) {
      c += std::cos(2 * kPi * xi / box);
      sn += std::sin(2 * kPi * xi / box);
    }
    double angle = std::atan2(sn, c);
    if (angle < 0) angle += 2 * kPi;
    centre[a] = angle / (2 * kPi) * box;
  }
  // (A cube filled evenly has no circular mean; any centre then serves, and the covariance
  // of the unwrapped positions about their own mean does not depend on which.)
  auto wrap_d = [box](double d) { return d - box * std::round(d / box); };
  std::vector<Eigen::Vector3d> d(n);
  Eigen::Vector3d mean_d = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    d[i] = {wrap_d(p.x[i] - centre[0]), wrap_d(p.y[i] - centre[1]), wrap_d(p.z[i] - centre[2])};
    mean_d += d[i];
  }
  mean_d /= static_cast<double>(n);
  Eigen::Matrix3d g = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& di : d) g += (di - mean_d) * (di - mean_d).transpose();
  g /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ge(g);
  for (int k = 0; k < 3; ++k)
    s.radii[static_cast<std::size_t>(k)] = std::sqrt(std::max(0.0, ge.eigenvalues()[2 - k]));
  if (s.polar > 0) {
    const double c = std::abs(ge.eigenvectors().col(2).dot(mean_u / s.polar));
    s.axis_angle = std::acos(std::min(1.0, c)) * 180 / kPi;
  }

  // Neighbours: spacing and bond order.
  const auto bonds = nearest(p, box, std::max(1, neighbours));
  double sum = 0, sum2 = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = image(p, i, bonds[i][0], box).norm();
    sum += r;
    sum2 += r * r;
  }
  s.nn_mean = sum / static_cast<double>(n);
  s.nn_std = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - s.nn_mean * s.nn_mean));
  s.q4 = bond_order_of(p, box, 4, bonds);
  s.q6 = bond_order_of(p, box, 6, bonds);
  return s;
}

RadialDistribution radial_distribution(const Vec3Array& p, double box, double dr, double r_max) {
  const std::size_t n = p.x.size();
  r_max = std::min(r_max, box / 2);
  if (!(dr > 0) || !(r_max > dr) || n < 2)
    throw std::invalid_argument("g(r): needs dr > 0, r_max > dr and 2 or more agents");
  const auto shells = static_cast<std::size_t>(r_max / dr);
  std::vector<double> count(shells, 0);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double r = image(p, i, j, box).norm();
      const auto k = static_cast<std::size_t>(r / dr);
      if (k < shells) count[k] += 2;  // each pair seen from both ends
    }
  RadialDistribution out;
  // The density each agent sees of the others: (N - 1) / V, so that g -> 1 far away.
  const double density = static_cast<double>(n - 1) / (box * box * box);
  for (std::size_t k = 0; k < shells; ++k) {
    const double r0 = static_cast<double>(k) * dr, r1 = r0 + dr;
    const double shell = 4.0 / 3.0 * kPi * (r1 * r1 * r1 - r0 * r0 * r0);
    out.r.push_back(r0 + dr / 2);
    out.g.push_back(count[k] / (static_cast<double>(n) * density * shell));
  }
  return out;
}

}  // namespace floc
