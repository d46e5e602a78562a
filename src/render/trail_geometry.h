#pragma once
// Periodic-aware trail geometry, computed on the CPU without GL.

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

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
/// With `pick`, only the agents whose entry in it equals `want` (render.highlight).
void build_trail_segments(const FrameData& frame, float max_age, std::vector<TrailSegment>& out,
                          const std::vector<std::uint8_t>* pick = nullptr, std::uint8_t want = 1);

/// True when `q` continues the polyline of `p`: the same agent, and q starts where p ends (to
/// rounding: cuts at faces compute the shared point from the same arithmetic).
bool pieces_meet(const TrailSegment& p, const TrailSegment& q);

/// Level of detail for a frame: merges consecutive pieces of one polyline into one straight
/// piece where no one could see the difference, so a trail of 48 samples a few pixels long
/// is drawn as one quad. A run of pieces is merged while every dropped joint lies inside the
/// square of side `tolerance_px` on screen centred where the merged piece is at that joint's
/// age (so within 0.71 tolerance_px of it; ages are interpolated linearly along a piece and
/// set the fade and the taper, so this keeps both the path and its fade); at most
/// `max_merge` pieces become one.
/// Each joint narrows a box of the merged piece's possible screen velocities, so a run of k
/// pieces costs O(k). Pieces with a point behind the eye are kept as they are.
/// `view_projection` maps world points to clip space; the frame is `width` x `height`.
/// Rewrites `segments` in place; pieces keep their order, and merged ones keep the first
/// piece's start and the last piece's end bit for bit.
void merge_subpixel_pieces(std::vector<TrailSegment>& segments, const glm::mat4& view_projection,
                           int width, int height, float tolerance_px, int max_merge = 64);

}  // namespace floc
