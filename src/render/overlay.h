#pragma once
// 2D overlays (E(t) plot, parameter text, colour legend) as textured triangles in pixel
// coordinates, computed on the CPU without GL. The GL renderer draws them in one pass.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/frame_data.h"
#include "render/render_settings.h"

namespace floc {

/// One overlay vertex. Pixel coordinates with the origin at the top-left of the frame (x right,
/// y down, the frame spans [0, width] x [0, height]); (u, v) into the font atlas (v = 0 at its
/// row 0); solid fills use Font::white_uv(). Colour is straight (not premultiplied) RGBA, RGB in
/// the same linear space as heading_color() and RenderSettings' colours. A fragment's alpha is
/// `a` times the atlas coverage at (u, v); edges fade out through vertex alpha, not MSAA.
struct OverlayVertex {
  float x, y;
  float u, v;
  float r, g, b, a;
};

/// A TrueType font rasterised once into a single-channel atlas (stb_truetype).
class Font {
 public:
  /// Loads `ttf_path` and rasterises printable ASCII at `pixel_height`.
  /// Throws std::runtime_error naming the file if it cannot be read or parsed.
  Font(const std::string& ttf_path, float pixel_height);

  int atlas_width() const { return atlas_width_; }
  int atlas_height() const { return atlas_height_; }
  /// Atlas coverage, one byte per texel (atlas_height x atlas_width), row 0 at the top.
  const std::vector<std::uint8_t>& atlas() const { return atlas_; }
  float pixel_height() const { return pixel_height_; }
  /// Texture coordinate of a fully covered texel, for solid fills.
  std::array<float, 2> white_uv() const;
  /// Width in pixels of `text` set in this font.
  float text_width(const std::string& text) const { return text_width(text, 1.0f); }
  /// Width in pixels of `text` set in this font, scaled by `scale`.
  float text_width(const std::string& text, float scale) const;
  /// Appends two triangles per glyph of `text`, baseline starting at (x, y).
  void append_text(const std::string& text, float x, float y, const std::array<float, 4>& rgba,
                   std::vector<OverlayVertex>& out) const {
    append_text(text, x, y, 1.0f, rgba, out);
  }
  /// Appends `text` scaled by `scale` (1 = pixel_height()), baseline starting at (x, y).
  /// Bytes outside printable ASCII are drawn as '?'.
  void append_text(const std::string& text, float x, float y, float scale,
                   const std::array<float, 4>& rgba, std::vector<OverlayVertex>& out) const;
  /// Distance from the baseline up to the top of the tallest glyphs (pixels, > 0).
  float ascent() const { return ascent_; }
  /// Distance from the baseline down to the bottom of the lowest glyphs (pixels, > 0).
  float descent() const { return descent_; }
  /// Baseline-to-baseline distance of consecutive lines (pixels).
  float line_height() const { return line_height_; }

 private:
  int atlas_width_ = 0, atlas_height_ = 0;
  float pixel_height_ = 0, ascent_ = 0, descent_ = 0, line_height_ = 0;
  std::array<float, 2> white_uv_{};
  std::vector<std::uint8_t> atlas_;
  // Per ASCII 32..126: quad corners relative to the pen on the baseline (x0 y0 x1 y1, pixels,
  // y down) and their atlas coordinates (u0 v0 u1 v1).
  std::vector<std::array<float, 8>> glyphs_;
  std::vector<float> advance_;  // pen advance per glyph (pixels)
};

/// Pixel height the overlay sets its text at for `settings` (overlay.font_size, or when that
/// is 0 the frame height / 45, at least 11 px or height / 32 if that is less). Rasterise the Font
/// at this size for the crispest text; any other size is scaled to it.
float overlay_font_size(const RenderSettings& settings);

/// The overlay's font file (assets/DejaVuSansMono.ttf where floc finds its data).
std::string overlay_font_path();

/// Draws `text` on the CPU onto an RGBA image (rows top-down, sRGB-encoded as the renderer
/// reads frames back), its baseline starting at (x, y), in linear colour `rgb`: each glyph's
/// atlas coverage sampled bilinearly at the pixel centres, blended over what is there.
void draw_text_rgba(std::vector<std::uint8_t>& rgba, int width, int height, const Font& font,
                    const std::string& text, float x, float y, const std::array<float, 3>& rgb);

/// The boxes of the overlay's corner panels (plot, text block, legend, corner labels) at
/// `frame` in pixels, top-left origin: {x0, y0, x1, y1} each.
std::vector<std::array<float, 4>> overlay_panels(const FrameData& frame,
                                                 const RenderSettings& settings, const Font& font);

/// `camera` with its projection moved and scaled in the image plane (never enlarged) so
/// that the cube's outline clears `panels` with a margin, keeping it as near its place as the
/// clear area allows; unchanged when no panel meets the outline.
Camera fit_clear_of(const Camera& camera, double box,
                    const std::vector<std::array<float, 4>>& panels);

/// True when `settings.overlay` draws anything at `frame_time` (s): a panel, or a label then.
bool overlay_shown(const OverlaySettings& settings, double frame_time);

/// Builds the overlays `settings.overlay` asks for, as triangles (3 vertices each). Labels
/// pinned to an agent need the frame's `camera` (none: they are left out).
std::vector<OverlayVertex> build_overlay(const FrameData& frame, const RenderSettings& settings,
                                         const Font& font, const Camera* camera = nullptr);

}  // namespace floc
