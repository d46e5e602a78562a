#pragma once
// The structure of a flock (beyond the paper): how the headings are ordered (the velocity
// order tensor), the shape of the flock in its own frame (the gyration tensor), how the
// agents are spaced (g(r), nearest-neighbour distances) and whether their neighbourhoods
// form a crystal (Steinhardt's bond order q4, q6). Positions in the periodic cube of side
// `box`, every distance a minimum image.

#include <array>
#include <vector>

#include "sim/state.h"

namespace floc {

struct StructureSample {
  /// Eigenvalues of Q = <u u^T>, u = v / |v|, largest first (sum 1). Polar order: one near 1
  /// and polar = |<u>| near 1; lanes (u and -u): one near 1 but polar near 0; no order: 1/3
  /// each.
  std::array<double, 3> q_eigen{};
  double polar = 0;    ///< |<u>|
  double nematic = 0;  ///< S = (3 lambda_1 - 1) / 2: 0 for no order, 1 for all along one axis
  /// Square roots of the gyration tensor's eigenvalues (m), largest first: the flock's
  /// principal radii about its periodic centroid.
  std::array<double, 3> radii{};
  /// Angle between the longest principal axis and the mean heading (degrees, 0..90).
  double axis_angle = 0;
  double nn_mean = 0, nn_std = 0;  ///< nearest-neighbour distance over the agents (m)
  double q4 = 0, q6 = 0;           ///< Steinhardt bond order of the 12 nearest, averaged
};

/// Everything above for one state. `neighbours`: how many nearest neighbours define an
/// agent's bonds for q4 and q6 (12: fcc and hcp shells; 8 for bcc's first shell).
StructureSample structure_of(const Vec3Array& position, const Vec3Array& velocity, double box,
                             int neighbours = 12);

/// Steinhardt q_l averaged over the agents: q_l(i) = sqrt(4 pi / (2l + 1) sum_m |q_lm(i)|^2),
/// q_lm(i) the mean of Y_lm over the bonds to the `neighbours` nearest.
double bond_order(const Vec3Array& position, double box, int l, int neighbours);

/// g(r) in shells of width `dr` out to `r_max` (at most box / 2): pair counts over those of
/// an ideal gas of the same density. Centres of the shells in `r`.
struct RadialDistribution {
  std::vector<double> r, g;
};
RadialDistribution radial_distribution(const Vec3Array& position, double box, double dr,
                                       double r_max);

}  // namespace floc
