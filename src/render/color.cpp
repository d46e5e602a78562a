#include "render/color.h"

#include <algorithm>
#include <cmath>

namespace floc {
namespace {

// The map is affine in OKLab: the unit heading (x, y, z) goes to L = lightness +
// lightness_range * z, a = chroma * x, b = chroma * y. An affine map of the direction is smooth
// everywhere on the sphere, including the poles where the azimuth is undefined (the chroma fades to
// zero there because the horizontal component does), and OKLab makes equal steps in azimuth look
// like equal steps in hue. With these constants the whole sphere lies inside the sRGB gamut
// (checked numerically over a 2 degree grid; the worst hue allows a chroma of 0.116), so no channel
// is clipped and the map has no creases: saturated but not garish, L in [0.55, 0.85] so never black
// or white.
struct HeadingMap {
  double lightness, lightness_range, chroma;
};
constexpr HeadingMap kDarkMap{0.70, 0.15, 0.115};
// For white paper: L in [0.38, 0.62] (a contrast of at least 3.6 : 1 against white); at that
// lightness the gamut allows a chroma of 0.0825 for every hue (same check).
constexpr HeadingMap kPrintMap{0.50, 0.12, 0.082};

std::array<float, 3> oklab_to_linear_srgb(double lightness, double a, double b) {
  // Björn Ottosson's OKLab -> linear sRGB matrices.
  const double l_ = lightness + 0.3963377774 * a + 0.2158037573 * b;
  const double m_ = lightness - 0.1055613458 * a - 0.0638541728 * b;
  const double s_ = lightness - 0.0894841775 * a - 1.2914855480 * b;
  const double l = l_ * l_ * l_, m = m_ * m_ * m_, s = s_ * s_ * s_;
  const double r = 4.0767416621 * l - 3.3077115913 * m + 0.2309699292 * s;
  const double g = -1.2684380046 * l + 2.6097574011 * m - 0.3413193965 * s;
  const double bl = -0.0041960863 * l - 0.7034186147 * m + 1.7076147010 * s;
  // The clamp only removes rounding; the constants above keep the map inside the gamut.
  auto unit = [](double c) { return static_cast<float>(std::clamp(c, 0.0, 1.0)); };
  return {unit(r), unit(g), unit(bl)};
}

}  // namespace

std::array<float, 3> heading_color(float vx, float vy, float vz, Theme theme) {
  const HeadingMap& m = theme == Theme::kPrint ? kPrintMap : kDarkMap;
  const double x = vx, y = vy, z = vz;
  const double norm = std::sqrt(x * x + y * y + z * z);
  // A zero or non-finite velocity has no heading: a neutral grey of the equator's lightness.
  if (!(norm > 0) || !std::isfinite(norm)) return oklab_to_linear_srgb(m.lightness, 0, 0);
  return oklab_to_linear_srgb(m.lightness + m.lightness_range * (z / norm), m.chroma * (x / norm),
                              m.chroma * (y / norm));
}

}  // namespace floc
