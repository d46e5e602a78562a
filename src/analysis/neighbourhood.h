#pragma once
// Per-agent quantities of the neighbourhood, for colouring agents (render.color): how many
// neighbours within a radius, how aligned they are, how far the nearest is. Positions are N
// interleaved (x, y, z) in the periodic cube of side `box`; every distance a minimum image.
// Each runs in O(N) at a flock's density (a grid of cells), the same numbers on any machine.

#include <vector>

namespace floc {

/// Agents other than i within `radius` of agent i (as floats, for a colour scale).
std::vector<float> neighbour_counts(const std::vector<float>& position, double box, double radius);

/// |mean unit heading| of the agents other than i within `radius` of i: 1 when they all move
/// alike, near 0 when their headings cancel; NaN for an agent without neighbours.
/// `velocity` is N interleaved (vx, vy, vz); a zero velocity counts as no heading (0).
std::vector<float> local_order(const std::vector<float>& position,
                               const std::vector<float>& velocity, double box, double radius);

/// Distance from each agent to its nearest other agent (NaN when N = 1).
std::vector<float> nearest_distances(const std::vector<float>& position, double box);

}  // namespace floc
