#pragma once
// The order heads are drawn in, and which of them can be left out, on the CPU (no GL).
//
// Spheres and discs are drawn without a depth buffer, far to near, each one's opaque
// interior replacing what is behind it (alpha 1). A head every pixel of whose quad lies
// under the opaque interiors of heads drawn after it therefore changes no pixel of the
// frame, and leaving it out gives the same image bit for bit. In a dense scene (10^5 agents
// in a cube seen whole) most heads are such: only the front layers show.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "render/camera.h"
#include "render/gl_instances.h"

namespace floc {

/// What the head impostors need of the frame's view (head.vert's uniforms).
struct HeadView {
  glm::mat4 view{1.0f};        ///< world -> eye
  glm::mat4 projection{1.0f};  ///< eye -> clip, as drawn (with the renderer's y flip)
  glm::vec3 eye{0.0f}, forward{0.0f};
  bool orthographic = false;
  int width = 1, height = 1;  ///< pixels
  /// Pixels per metre at eye depth 1 (perspective) or everywhere (orthographic).
  float pixels_per_metre_at_unit_depth = 1;
  float max_point_size = 1;  ///< the GL's largest point (pixels); 1 or less: no points
};

/// What order_heads() found.
struct HeadOrder {
  std::size_t dropped = 0;  ///< heads left out
  /// Every head kept can be drawn as a point: its square lies wholly inside the frame (a
  /// point whose centre leaves the frame is clipped away whole) and is no larger than the
  /// GL's largest point.
  bool points = false;
};

/// Where a head lands on the frame, in pixels (GL window coordinates: pixel (i, j) has its
/// centre at (i + 0.5, j + 0.5)).
struct HeadFootprint {
  float x = 0, y = 0;
  float visible = 0;  ///< pixels farther than this from (x, y) are never drawn
  float opaque = 0;   ///< pixels whose centres are this close to (x, y) are drawn opaque
  float point = 0;    ///< the side of head.vert's point or quad
};

/// Scratch memory of order_heads(), kept between frames.
struct HeadOrderScratch {
  std::vector<float> key;
  std::vector<std::uint32_t> index, swap_index, radix, swap_radix;
  std::vector<std::uint8_t> keep, projects;
  std::vector<HeadFootprint> footprint, ordered;  ///< in agent order; in drawing order
  std::vector<std::uint8_t> ordered_projects;
  std::vector<std::uint64_t> covered;  ///< one bit per pixel, rows of whole words
  std::vector<HeadInstance> sorted;
};

/// Sorts `heads` far to near (by depth along the view direction) and, with `cull`, drops the
/// heads no pixel of the frame shows: those entirely off the frame, and those whose quad lies
/// wholly under the opaque interiors of nearer heads. Heads too close to the eye to project
/// are always kept and hide nothing.
HeadOrder order_heads(std::vector<HeadInstance>& heads, const HeadView& view, bool cull,
                      HeadOrderScratch& scratch);

}  // namespace floc
