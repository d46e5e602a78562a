#pragma once
// Colour maps shared by the 3D scene and the legend.

#include <array>

namespace floc {

/// Colour of a heading: the direction of `v` (any length, not all zero) mapped smoothly
/// over the sphere (hue from the azimuth in the xy plane, brighter upwards, darker
/// downwards), so agents moving the same way share a colour. Returns linear RGB in [0, 1].
std::array<float, 3> heading_color(float vx, float vy, float vz);

}  // namespace floc
