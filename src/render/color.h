#pragma once
// Colour maps shared by the 3D scene and the legend.

#include <array>

#include "render/render_settings.h"

namespace floc {

/// Colour of a heading: the direction of `v` (any length, not all zero) mapped smoothly
/// over the sphere (hue from the azimuth in the xy plane, brighter upwards, darker
/// downwards), so agents moving the same way share a colour. Returns linear RGB in [0, 1].
/// The print theme's map is darker and a little less saturated (OKLab lightness 0.38-0.62
/// instead of 0.55-0.85), so every heading stands out on white.
std::array<float, 3> heading_color(float vx, float vy, float vz, Theme theme = Theme::kDark);

}  // namespace floc
