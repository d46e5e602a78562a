#pragma once
// Colour maps for per-agent quantities (render.color = speed, z, ...): perceptually uniform
// sequential maps and one diverging map, as tables in the source.

#include "render/render_settings.h"

namespace floc {

/// The colour at `t` in [0, 1] of `map` (clamped) as drawn on `theme`'s background, linear
/// RGB like RenderSettings' colours. A sequential map's end that would vanish into the
/// background is left out: t spans its lightest 85% on the dark theme (magma starts at
/// black) and its darkest 85% on print (viridis ends in pale yellow, magma near white). The
/// diverging map is drawn whole. A non-finite `t` (an agent without a value) is a mid grey.
Rgb colormap_color(Colormap map, float t, Theme theme);

}  // namespace floc
