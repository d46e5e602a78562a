#pragma once
// RenderSettings: how a frame is drawn. Plain data with defaults; validated by the scene
// loader (src/scene). Everything here may change between frames (a later live view
// edits it), so the renderer must read it per frame, not cache it at start-up.

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace floc {

enum class Projection { kPerspective, kOrthographic };
/// What colours the agents: their heading, one colour, or a per-agent quantity on a colormap.
enum class ColorMode {
  kHeading,
  kPalette,
  kSpeed,
  kZ,
  kNeighbours,
  kLocalOrder,
  kNearest,
  kColumn,  ///< a per-agent column of the trajectory rendered (RenderSettings::color_column)
};
enum class Colormap { kViridis, kCividis, kMagma, kCoolwarm };
/// The values a colormap spans: the quantity's own range where it has one (z: 0..L, local
/// order: 0..1, neighbours: from 0), else each frame's; each frame's; the first frame's; or
/// fixed.
struct ColorRange {
  enum class Kind { kAuto, kFrame, kFirst, kFixed } kind = Kind::kAuto;
  double lo = 0, hi = 1;  ///< kFixed
  bool operator==(const ColorRange&) const = default;
};
/// True for the modes that colour by a quantity on a colormap.
inline bool colors_by_quantity(ColorMode m) {
  return m != ColorMode::kHeading && m != ColorMode::kPalette;
}
enum class HeadShape { kSphere, kDisc, kArrow, kNone };
enum class TimeAxis { kLog, kLinear };
enum class Corner { kTopLeft, kTopRight, kBottomLeft, kBottomRight };
/// The look of a frame: light on near-black (a screen), or dark ink on white (print).
enum class Theme { kDark, kPrint };

using Rgb = std::array<float, 3>;
/// A colour the scene may leave to the theme (std::nullopt: the theme's).
using ThemedRgb = std::optional<Rgb>;
/// An overlay panel's fill: the theme's, none, or a colour.
struct PanelFill {
  enum class Kind { kTheme, kNone, kColor } kind = Kind::kTheme;
  Rgb color{};
  bool operator==(const PanelFill&) const = default;
};

/// The frame positions are drawn in: the cube's (lab), or moving with the flock's mean
/// displacement since the first frame, so an ordered flock stands still.
enum class CameraFrame { kLab, kFlock };

/// A camera keyframe: the values it gives at its time. Each value is interpolated between
/// the keys that give it (a key may give only some); before the first and after the last it
/// holds.
struct CameraKey {
  double time = 0;  ///< s, of movie or of simulation (CameraSettings::key_clock)
  std::optional<double> azimuth, elevation, distance, fov;
  std::optional<double> ortho;                  ///< 0 perspective .. 1 orthographic
  std::optional<std::array<double, 3>> target;  ///< the point looked at (m)
  bool operator==(const CameraKey&) const = default;
};
enum class KeyClock { kMovie, kSimulated };

/// Camera looking at the centre of the cube (or, with keys, at their target).
/// How the cube is framed: by the camera alone, or moved (and shrunk where needed) into the
/// part of the frame the overlay's corner panels leave clear.
enum class CameraFit { kFrame, kClear };

struct CameraSettings {
  CameraFrame frame = CameraFrame::kLab;
  CameraFit fit = CameraFit::kClear;
  std::vector<CameraKey> keys;  ///< in time order; empty: the values below
  KeyClock key_clock = KeyClock::kMovie;
  Projection projection = Projection::kPerspective;
  double azimuth = 35;    ///< degrees, about the z axis, 0 looks along +y
  double elevation = 25;  ///< degrees above the xy plane
  double distance = 2.9;  ///< eye distance from the cube centre, in units of L
  double fov = 35;        ///< vertical field of view, degrees (perspective)
  double orbit_rate = 0;  ///< degrees of azimuth per second of movie time
};

/// Overlays drawn into the same frame.
/// A text shown from `from` to `to` (simulated s): in a corner (stacked with the other panels
/// there), or next to agent `agent`'s head when agent >= 0.
struct OverlayLabel {
  std::string text;
  double from = 0, to = 1e300;
  Corner corner = Corner::kBottomLeft;
  int agent = -1;
  bool operator==(const OverlayLabel&) const = default;
};

struct OverlaySettings {
  bool plot = true;  ///< the E(t) plot
  Corner plot_corner = Corner::kBottomRight;
  TimeAxis plot_time_axis = TimeAxis::kLog;
  double plot_width = 0.32;   ///< fraction of the frame width
  double plot_height = 0.24;  ///< fraction of the frame height
  bool text = true;           ///< the parameter text block
  Corner text_corner = Corner::kTopLeft;
  bool legend = true;  ///< colour legend (heading sphere or palette)
  Corner legend_corner = Corner::kTopRight;
  double font_size = 0;   ///< pixels; 0 = height / 45, at least 11
  ThemedRgb text_color;   ///< labels and values (the axes and ticks in a dimmer shade)
  ThemedRgb curve_color;  ///< the E(t) curve and its current value
  PanelFill panel;        ///< behind each overlay block
  /// Time range of the plot's x axis (s); plot_t_max <= 0 means "run duration".
  double plot_t_min = 1;
  double plot_t_max = 0;
  std::vector<OverlayLabel> labels;  ///< [[overlay.labels]]
};

/// Agents picked out (render.highlight): by index, or `random` of them chosen by the seed.
struct Highlight {
  std::vector<int> ids;
  int random = 0;
  bool empty() const { return ids.empty() && random == 0; }
  bool operator==(const Highlight&) const = default;
};

/// Everything about drawing a frame.
struct RenderSettings {
  int width = 1280;
  int height = 720;
  int samples = 4;           ///< MSAA samples (1 = off)
  double trail_width = 3.0;  ///< pixels at 1080p; scaled with height
  /// Level of detail: consecutive trail pieces are drawn as one where each dropped joint stays
  /// within half this many pixels, in x and y, of where the merged piece is at the joint's
  /// age (merge_subpixel_pieces); 0 draws every sample.
  double trail_tolerance = 0.25;
  double head_size = 0.007;  ///< head radius as a fraction of L
  HeadShape head_shape = HeadShape::kSphere;
  ColorMode color_mode = ColorMode::kHeading;
  std::string color_column;                ///< kColumn: the column's name, as the file has it
  Colormap colormap = Colormap::kViridis;  ///< for a quantity
  ColorRange color_range;
  Rgb palette_color{0.95f, 0.55f, 0.15f};  ///< kPalette: one colour (linear RGB)
  Theme theme = Theme::kDark;
  ThemedRgb background;     ///< linear RGB; the theme's unless given
  ThemedRgb cube_color;     ///< edges, floor grid and faces
  bool cube_faces = false;  ///< faint translucent faces
  bool floor_grid = true;   ///< a faint grid on the z = 0 face
  /// 1: also the periodic images of the cube's contents within 0.35 L of its faces, faded.
  int images = 0;
  Highlight highlight;
  double highlight_trail = 0;  ///< s of trail for highlighted agents; 0 = render.trail
  double others_alpha = 0.25;  ///< with highlights: the others' opacity
  CameraSettings camera;
  OverlaySettings overlay;
};

}  // namespace floc
