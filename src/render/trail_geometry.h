#pragma once
// Periodic-aware trail geometry, computed on the CPU without GL.

#include <array>
#include <vector>

#include "render/frame_data.h"

namespace floc {

/// A straight piece of one agent's trail that lies inside the cube [0, L]^3.
struct TrailSegment {
  std::array<float, 3> a, b;  ///< end points (m), both inside [0, L]^3
  float age_a, age_b;         ///< seconds before the frame time at a and b (age_a >= age_b)
  int agent;                  ///< agent index, for colouring
};

/// Builds every agent's trail over the last `max_age` seconds as segments inside the cube.
/// Each agent's samples are unwrapped with the minimum image (no segment jumps across the
/// box), the unwrapped polyline is cut where it crosses faces, edges or corners of the cube,
/// and each piece is shifted by a whole number of box lengths back into the cube, so a trail
/// that leaves through one face continues from the opposite face. Appends to `out`.
/// The trail starts at age exactly `max_age` (interpolated between the samples around it); a
/// segment that crosses no face is copied bit for bit; an agent that did not move between two
/// samples adds nothing for them. Ages are interpolated linearly along cut segments. Throws
/// std::invalid_argument if the array sizes do not match `agents` and `samples`, or box <= 0.
void build_trail_segments(const FrameData& frame, float max_age, std::vector<TrailSegment>& out);

}  // namespace floc
