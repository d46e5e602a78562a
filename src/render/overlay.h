#pragma once
// 2D overlays (E(t) plot, parameter text, colour legend) as textured triangles in pixel
// coordinates, computed on the CPU without GL. The GL renderer draws them in one pass.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "render/frame_data.h"
#include "render/render_settings.h"

namespace floc {

/// One overlay vertex. Pixel coordinates with the origin at the top-left of the frame;
/// (u, v) into the font atlas; solid fills use Font::white_uv(). Colour is straight RGBA.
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
  float text_width(const std::string& text) const;
  /// Appends two triangles per glyph of `text`, baseline starting at (x, y).
  void append_text(const std::string& text, float x, float y, const std::array<float, 4>& rgba,
                   std::vector<OverlayVertex>& out) const;

 private:
  struct Glyph;  // defined in overlay.cpp
  int atlas_width_ = 0, atlas_height_ = 0;
  float pixel_height_ = 0, ascent_ = 0;
  std::vector<std::uint8_t> atlas_;
  std::vector<std::array<float, 8>> glyphs_;  // per ASCII 32..126: x0 y0 x1 y1 u0 v0 u1 v1 offsets
  std::vector<float> advance_;
};

/// Builds the overlays `settings.overlay` asks for, as triangles (3 vertices each).
std::vector<OverlayVertex> build_overlay(const FrameData& frame, const RenderSettings& settings,
                                         const Font& font);

}  // namespace floc
