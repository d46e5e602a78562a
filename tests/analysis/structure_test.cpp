// The structure observables on hand-built states whose values are known: fcc, bcc and simple
// cubic lattices (Steinhardt's q4, q6 of their first shells), an ideal gas (g(r) = 1), and
// headings that are polar, in lanes, or isotropic.

#include "analysis/structure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

namespace floc {
namespace {

// `cells`^3 unit cells of side a with the given basis (in units of a), shifted off the
// cube's faces.
Vec3Array lattice(int cells, double a, const std::vector<std::array<double, 3>>& basis) {
  Vec3Array p;
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k)
        for (const auto& b : basis) {
          p.x.push_back((i + b[0] + 0.25) * a);
          p.y.push_back((j + b[1] + 0.25) * a);
          p.z.push_back((k + b[2] + 0.25) * a);
        }
  return p;
}

Vec3Array headings(std::size_t n, const std::function<std::array<double, 3>(std::size_t)>& f) {
  Vec3Array v;
  for (std::size_t i = 0; i < n; ++i) {
    const auto u = f(i);
    v.x.push_back(u[0]);
    v.y.push_back(u[1]);
    v.z.push_back(u[2]);
  }
  return v;
}

const std::vector<std::array<double, 3>> kFcc{
    {0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
const std::vector<std::array<double, 3>> kBcc{{0, 0, 0}, {0.5, 0.5, 0.5}};
const std::vector<std::array<double, 3>> kSc{{0, 0, 0}};

TEST(Structure, LatticesHaveTheirKnownBondOrder) {
  // Steinhardt, Nelson and Ronchetti (1983); Lechner and Dellago (2008), Table I.
  const Vec3Array fcc = lattice(4, 2.0, kFcc);
  EXPECT_NEAR(bond_order(fcc, 8.0, 4, 12), 0.19094, 1e-5);
  EXPECT_NEAR(bond_order(fcc, 8.0, 6, 12), 0.57452, 1e-5);
  const Vec3Array bcc = lattice(4, 2.0, kBcc);
  EXPECT_NEAR(bond_order(bcc, 8.0, 4, 8), 0.50918, 1e-5);
  EXPECT_NEAR(bond_order(bcc, 8.0, 6, 8), 0.62854, 1e-5);
  const Vec3Array sc = lattice(5, 1.0, kSc);
  EXPECT_NEAR(bond_order(sc, 5.0, 4, 6), 0.76376, 1e-5);
  EXPECT_NEAR(bond_order(sc, 5.0, 6, 6), 0.35355, 1e-5);

  const StructureSample s = structure_of(fcc,
                                         headings(fcc.x.size(),
                                                  [](std::size_t) {
                                                    return std::array<double, 3>{0, 0, 5};
                                                  }),
                                         8.0);
  EXPECT_NEAR(s.nn_mean, 2.0 / std::sqrt(2.0), 1e-12);  // a / sqrt(2)
  EXPECT_NEAR(s.nn_std, 0, 1e-6);
  EXPECT_NEAR(s.q6, 0.57452, 1e-5);
  // A lattice filling the cube: the same radius along every axis (a^2 (n^2 - 1) / 12 for n
  // layers spaced a/2 along each axis, n = 8).
  EXPECT_NEAR(s.radii[0], std::sqrt(1.0 * (64 - 1) / 12), 1e-9);
  EXPECT_NEAR(s.radii[2], s.radii[0], 1e-9);
}

TEST(Structure, AGasHasNoOrderAndFlatPairDistribution) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 20);
  std::normal_distribution<double> g(0, 1);
  Vec3Array p, v;
  for (int i = 0; i < 4000; ++i) {
    p.x.push_back(u(rng));
    p.y.push_back(u(rng));
    p.z.push_back(u(rng));
    v.x.push_back(g(rng));
    v.y.push_back(g(rng));
    v.z.push_back(g(rng));
  }
  const RadialDistribution rd = radial_distribution(p, 20, 0.5, 10);
  double mean = 0;
  for (std::size_t k = 4; k < rd.g.size(); ++k) mean += rd.g[k];
  mean /= static_cast<double>(rd.g.size() - 4);
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(rd.r[0], 0.25, 1e-15);
  const StructureSample s = structure_of(p, v, 20);
  EXPECT_NEAR(s.q_eigen[0], 1.0 / 3, 0.02);  // isotropic headings
  EXPECT_NEAR(s.q_eigen[2], 1.0 / 3, 0.02);
  EXPECT_LT(s.polar, 0.05);
  EXPECT_LT(s.q6, 0.45);  // well below any crystal's
  EXPECT_LT(s.q4, 0.3);
  // Nearest-neighbour distance of an ideal gas: Gamma(4/3) (4 pi rho / 3)^(-1/3).
  const double rho = 4000 / 8000.0;
  EXPECT_NEAR(s.nn_mean, std::tgamma(4.0 / 3) * std::cbrt(3 / (4 * M_PI * rho)), 0.02);
}

TEST(Structure, PolarOrderAndLanesAreTold) {
  const Vec3Array p = lattice(3, 2.0, kSc);
  const std::size_t n = p.x.size();
  const StructureSample polar = structure_of(p,
                                             headings(n,
                                                      [](std::size_t) {
                                                        return std::array<double, 3>{3, 4, 0};
                                                      }),
                                             6);
  EXPECT_NEAR(polar.q_eigen[0], 1, 1e-12);
  EXPECT_NEAR(polar.q_eigen[1], 0, 1e-12);
  EXPECT_NEAR(polar.polar, 1, 1e-12);
  EXPECT_NEAR(polar.nematic, 1, 1e-12);
  const StructureSample lanes =
      structure_of(p,
                   headings(n,
                            [](std::size_t i) {
                              return std::array<double, 3>{i % 2 ? 1.0 : -1.0, 0, 0};
                            }),
                   6);
  EXPECT_NEAR(lanes.q_eigen[0], 1, 1e-12);
  EXPECT_LT(lanes.polar, 0.04);  // 27 agents: one left over
  EXPECT_THROW(radial_distribution(p, 6, 0, 3), std::invalid_argument);
}

}  // namespace
}  // namespace floc
