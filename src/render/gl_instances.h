#pragma once
// Per-instance vertex data of the GL renderer, built on the CPU from FrameData (no GL here,
// so it is testable without a context). The structs are the vertex layouts of the shaders in
// shaders/: tightly packed floats, one instance per trail piece, line or head.

#include <array>
#include <vector>

#include "render/frame_data.h"
#include "render/render_settings.h"
#include "render/trail_geometry.h"

namespace floc {

using Rgb = std::array<float, 3>;
using Vec3f = std::array<float, 3>;

/// One trail piece for trail.vert: its end points, the neighbouring points of the same
/// polyline (equal to the end points where the trail breaks), colour, and alpha and width
/// in pixels at both ends.
struct TrailInstance {
  Vec3f prev, start, end, next;  ///< m
  Rgb color;                     ///< linear RGB
  std::array<float, 4> fade;     ///< alpha at start, alpha at end, width at start, at end (px)
};

/// One line for line.vert (cube edge or floor grid line).
struct LineInstance {
  Vec3f start, end;            ///< m
  std::array<float, 4> color;  ///< straight RGBA, linear
  float width;                 ///< pixels
};

/// One head for head.vert / arrow.vert.
struct HeadInstance {
  Vec3f centre;     ///< current position (m)
  Vec3f direction;  ///< velocity (m/s; arrows point along it)
  Rgb color;        ///< linear RGB
  float radius;     ///< m
};

static_assert(sizeof(TrailInstance) == 19 * sizeof(float), "trail.vert reads packed floats");
static_assert(sizeof(LineInstance) == 11 * sizeof(float), "line.vert reads packed floats");
static_assert(sizeof(HeadInstance) == 10 * sizeof(float), "head.vert reads packed floats");

/// Throws std::invalid_argument, naming the field, what it holds and what was expected, if
/// `frame`'s arrays disagree with its sizes (N agents, S samples) or its box is not positive.
void check_frame_data(const FrameData& frame);

/// sRGB encoding of a linear channel in [0, 1] (the renderer's output space; see common.glsl).
float srgb_encode(float linear);

/// Appends the periodic images of the heads (the cube's contents shifted by whole box lengths)
/// that lie within 0.35 box lengths of the cube, their colours taken `fade` of the way to
/// `background` (heads are opaque).
void add_periodic_images(std::vector<HeadInstance>& heads, float box, const Rgb& background,
                         float fade);
/// Likewise for trail pieces (those with an end that near), their opacity scaled by 1 - `fade`.
void add_periodic_images(std::vector<TrailInstance>& trails, float box, float fade);

/// Colour of each agent (N): heading_color(velocity), the palette colour, or the frame's
/// color_value on settings.colormap over its color_scale (grey where there is no value).
std::vector<Rgb> agent_colors(const FrameData& frame, const RenderSettings& settings);

/// Opacity of a trail point `age` seconds old on a trail `max_age` long: 1 now, 0 at the end.
float trail_alpha(float age, float max_age);
/// Width factor of a trail point: the trail tapers from full width now to a fraction of it.
float trail_taper(float age, float max_age);

/// Trail instances for `segments` (as build_trail_segments makes them, oldest first per
/// agent): consecutive pieces of one agent that meet are joined (their shared point made
/// bit-identical so the shader's joints match); `width_px` is the full width now.
void build_trail_instances(const std::vector<TrailSegment>& segments,
                           const std::vector<Rgb>& colors, float max_age, float width_px,
                           std::vector<TrailInstance>& out);

/// The 12 cube edges and, if `settings.floor_grid`, the grid on z = 0; `pixel_scale` is
/// height / 1080. Replaces `out`'s contents.
void build_cube_lines(double box, const RenderSettings& settings, float pixel_scale,
                      std::vector<LineInstance>& out);

/// One head per agent at its newest trail sample (none if there are no samples).
void build_head_instances(const FrameData& frame, const RenderSettings& settings,
                          const std::vector<Rgb>& colors, std::vector<HeadInstance>& out);

/// Triangle list (position, normal; 6 floats per vertex) of the arrow cone: unit base radius,
/// axis +z, tip ahead of the origin (the head's position) and base behind it.
std::vector<float> arrow_cone_mesh(int sides);

/// Triangle list (3 floats per vertex) of the unit cube's 6 faces.
std::vector<float> unit_cube_faces();

}  // namespace floc
