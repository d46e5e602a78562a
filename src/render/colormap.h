#pragma once
// Colour maps for per-agent quantities (render.color = speed, z, ...): perceptually uniform
// sequential maps and one diverging map, as tables in the source.

#include "render/render_settings.h"

namespace floc {

/// The colour at `t` in [0, 1] of `map` (clamped), linear RGB like RenderSettings' colours.
/// A non-finite `t` (an agent without a value) is a mid grey.
Rgb colormap_color(Colormap map, float t);

}  // namespace floc
