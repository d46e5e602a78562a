#pragma once
// When frames are taken.

#include <vector>

namespace floc {

/// `count` frame times from `start` to `end` (both included; one frame: `end`), evenly
/// spaced (`geometric` false) or geometrically spaced (true, needs 0 < start).
std::vector<double> frame_times(double start, double end, int count, bool geometric);

/// The `samples` times of a trail of length `trail` ending at `t` (oldest first), clamped
/// at `t_min` (there is no path before the start).
std::vector<double> trail_times(double t, double trail, int samples, double t_min);

}  // namespace floc
