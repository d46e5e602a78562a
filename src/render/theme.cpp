#include "render/theme.h"

namespace floc {
namespace {

Rgba opaque(const Rgb& c) {
  return {c[0], c[1], c[2], 1.0f};
}

// A colour between `a` and `b` (linear RGB), at `t` from a.
Rgba mix(const Rgb& a, const Rgb& b, float t) {
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]), 1.0f};
}

}  // namespace

FrameColors frame_colors(const RenderSettings& settings) {
  const bool print = settings.theme == Theme::kPrint;
  const OverlaySettings& o = settings.overlay;
  FrameColors c;
  // Dark: light grey type on near-black, panels a darker shade of the background. Print:
  // white paper, near-black ink (grey for what is secondary), no panels.
  if (print) {
    c = {{1.0f, 1.0f, 1.0f},          {0.10f, 0.11f, 0.13f},       {0.01f, 0.01f, 0.012f, 1.0f},
         {0.16f, 0.17f, 0.19f, 1.0f}, {0.22f, 0.23f, 0.25f, 1.0f}, {0.22f, 0.23f, 0.25f, 0.22f},
         {0.80f, 0.25f, 0.02f, 1.0f}, {1.0f, 1.0f, 1.0f, 0.0f}};
  } else {
    c = {{0.012f, 0.014f, 0.02f},     {0.55f, 0.6f, 0.7f},
         {0.80f, 0.82f, 0.86f, 1.0f}, {0.56f, 0.59f, 0.65f, 1.0f},
         {0.52f, 0.55f, 0.61f, 1.0f}, {0.52f, 0.55f, 0.61f, 0.16f},
         {0.98f, 0.62f, 0.20f, 1.0f}, {0, 0, 0, 0.78f}};
  }
  if (settings.background) c.background = *settings.background;
  if (settings.cube_color) c.cube = *settings.cube_color;
  if (o.text_color) {
    // Secondary ink: the given colour a third of the way to the background.
    c.text = opaque(*o.text_color);
    c.text_dim = mix(*o.text_color, c.background, 0.3f);
    c.axis = mix(*o.text_color, c.background, 0.35f);
    c.grid = {c.axis[0], c.axis[1], c.axis[2], c.grid[3]};
  }
  if (o.curve_color) c.curve = opaque(*o.curve_color);
  switch (o.panel.kind) {
    case PanelFill::Kind::kTheme:
      // Dark: a darker shade of the background, so the panel belongs to the scene rather
      // than sitting on it; translucent so trails behind it stay faintly visible.
      if (!print)
        c.panel = {0.5f * c.background[0], 0.5f * c.background[1], 0.5f * c.background[2], 0.78f};
      break;
    case PanelFill::Kind::kNone:
      c.panel = {0, 0, 0, 0};
      break;
    case PanelFill::Kind::kColor:
      c.panel = {o.panel.color[0], o.panel.color[1], o.panel.color[2], 0.78f};
      break;
  }
  return c;
}

}  // namespace floc
