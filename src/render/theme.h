#pragma once
// The colours of a frame: the theme's (render.theme), with each colour the scene gives in
// its place. Everything the renderer and the overlay paint takes its colour from here.

#include <array>

#include "render/render_settings.h"

namespace floc {

using Rgba = std::array<float, 4>;

/// Linear RGB(A), as RenderSettings' colours.
struct FrameColors {
  Rgb background;
  Rgb cube;       ///< edges (drawn at 0.9 alpha), floor grid and faces (fainter)
  Rgba text;      ///< values and captions
  Rgba text_dim;  ///< labels and tick labels
  Rgba axis;      ///< plot axes and ticks, legend marks
  Rgba grid;      ///< plot grid lines
  Rgba curve;     ///< the E(t) curve
  Rgba panel;     ///< behind each overlay block; alpha 0 = no panel
};

FrameColors frame_colors(const RenderSettings& settings);

}  // namespace floc
