#include "render/overlay.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>
#include <fstream>
#include <stdexcept>

namespace floc {
namespace {

const std::string kFontPath = std::string(FLOC_ASSET_DIR) + "/DejaVuSansMono.ttf";

/// A frame in the middle of a run: E rising from disorder towards order over 400 samples.
FrameData make_frame() {
  FrameData f;
  f.time = 1234.5;
  f.box = 50;
  for (int i = 0; i < 400; ++i) {
    const double t = 0.1 * std::pow(10.0, 4.1 * i / 399.0);
    f.history_t.push_back(t);
    f.history_e.push_back(0.1 + 0.8 * (1 - std::exp(-t / 300)) + 0.02 * std::sin(i));
  }
  f.time = f.history_t.back();
  f.efficiency = f.history_e.back();
  f.parameters = {{"N", "200"}, {"v0", "5 m/s"}, {"tau", "0.5 s"}, {"noise", "0.1"}};
  return f;
}

RenderSettings make_settings(int width, int height) {
  RenderSettings s;
  s.width = width;
  s.height = height;
  return s;
}

/// Builds the overlay with a font rasterised at the size the settings ask for.
std::vector<OverlayVertex> overlay(const FrameData& f, const RenderSettings& s) {
  const Font font(kFontPath, overlay_font_size(s));
  return build_overlay(f, s, font);
}

void expect_valid(const std::vector<OverlayVertex>& v, const RenderSettings& s) {
  ASSERT_EQ(v.size() % 3, 0u);
  for (const auto& p : v) {
    for (float x : {p.x, p.y, p.u, p.v, p.r, p.g, p.b, p.a}) ASSERT_TRUE(std::isfinite(x));
    ASSERT_GE(p.x, 0.0f);
    ASSERT_LE(p.x, static_cast<float>(s.width));
    ASSERT_GE(p.y, 0.0f);
    ASSERT_LE(p.y, static_cast<float>(s.height));
    for (float c : {p.u, p.v, p.r, p.g, p.b, p.a}) {
      ASSERT_GE(c, 0.0f);
      ASSERT_LE(c, 1.0f);
    }
  }
}

TEST(Font, LoadsDejaVuAndMeasuresMonospacedText) {
  const Font font(kFontPath, 24);
  EXPECT_EQ(font.pixel_height(), 24.0f);
  EXPECT_GT(font.atlas_width(), 0);
  EXPECT_GT(font.atlas_height(), 0);
  EXPECT_EQ(font.atlas().size(),
            static_cast<std::size_t>(font.atlas_width() * font.atlas_height()));
  const float advance = font.text_width("m");
  // DejaVu Sans Mono advances 1233 units of a 2384-unit line: about 0.52 of the pixel height.
  EXPECT_NEAR(advance, 24 * 1233.0f / 2384.0f, 0.3f);
  EXPECT_NEAR(font.text_width("abc"), 3 * advance, 1e-3f);
  EXPECT_NEAR(font.text_width("abc", 2.0f), 6 * advance, 1e-3f);
  EXPECT_EQ(font.text_width(""), 0.0f);
  EXPECT_GT(font.ascent(), 0.6f * 24);
  EXPECT_GT(font.descent(), 0.1f * 24);
  EXPECT_GE(font.line_height(), font.ascent() + font.descent());
}

TEST(Font, WhiteTexelIsFullyCoveredWithItsNeighbours) {
  const Font font(kFontPath, 16);
  const auto uv = font.white_uv();
  // Linear filtering reads the four texels around (u, v): all must be fully covered.
  const float fx = uv[0] * static_cast<float>(font.atlas_width()) - 0.5f;
  const float fy = uv[1] * static_cast<float>(font.atlas_height()) - 0.5f;
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = 0; dx <= 1; ++dx) {
      const int x = static_cast<int>(std::floor(fx)) + dx;
      const int y = static_cast<int>(std::floor(fy)) + dy;
      ASSERT_GE(x, 0);
      ASSERT_GE(y, 0);
      ASSERT_LT(x, font.atlas_width());
      ASSERT_LT(y, font.atlas_height());
      EXPECT_EQ(font.atlas()[static_cast<std::size_t>(y * font.atlas_width() + x)], 255);
    }
}

TEST(Font, TextQuadsSampleTheAtlasWhereTheGlyphIs) {
  const Font font(kFontPath, 20);
  std::vector<OverlayVertex> v;
  font.append_text("A b", 10, 30, {1, 1, 1, 1}, v);
  ASSERT_EQ(v.size(), 12u) << "two glyphs, the space has no quad";
  // The glyph sits above the baseline and its texels hold coverage.
  EXPECT_LT(v[0].y, 30.0f);
  int covered = 0;
  const auto x0 = static_cast<int>(v[0].u * static_cast<float>(font.atlas_width()));
  const auto x1 = static_cast<int>(v[1].u * static_cast<float>(font.atlas_width()));
  const auto y0 = static_cast<int>(v[0].v * static_cast<float>(font.atlas_height()));
  const auto y1 = static_cast<int>(v[2].v * static_cast<float>(font.atlas_height()));
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      covered += font.atlas()[static_cast<std::size_t>(y * font.atlas_width() + x)] > 128;
  EXPECT_GT(covered, 10);
  // Unprintable bytes are drawn as '?', not skipped.
  std::vector<OverlayVertex> q, odd;
  font.append_text("?", 0, 20, {1, 1, 1, 1}, q);
  font.append_text("\x01", 0, 20, {1, 1, 1, 1}, odd);
  ASSERT_EQ(odd.size(), q.size());
  EXPECT_EQ(odd[0].u, q[0].u);
}

TEST(Font, MissingFileThrowsNamingIt) {
  const std::string path = "/nonexistent/dir/NoSuchFont.ttf";
  try {
    Font font(path, 16);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Font, FileThatIsNotAFontThrowsNamingIt) {
  const std::string path = std::string(FLOC_BINARY_DIR) + "/overlay_test_not_a_font.ttf";
  std::ofstream(path) << "this is not a TrueType font, just some text";
  try {
    Font font(path, 16);
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("parse"), std::string::npos) << e.what();
  }
}

TEST(Overlay, EverythingOnGivesValidTrianglesInsideTheFrame) {
  for (const auto& [w, h] : {std::pair{1920, 1080}, std::pair{1280, 720}, std::pair{320, 240}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const auto s = make_settings(w, h);
    const auto v = overlay(make_frame(), s);
    EXPECT_GT(v.size(), 300u);
    expect_valid(v, s);
  }
}

TEST(Overlay, TurningPartsOffRemovesTheirTriangles) {
  const FrameData f = make_frame();
  const auto all = make_settings(1280, 720);
  const std::size_t everything = overlay(f, all).size();
  for (int part = 0; part < 3; ++part) {
    auto s = all;
    (part == 0 ? s.overlay.plot : part == 1 ? s.overlay.text : s.overlay.legend) = false;
    EXPECT_LT(overlay(f, s).size(), everything) << "part " << part;
  }
  auto none = all;
  none.overlay.plot = none.overlay.text = none.overlay.legend = false;
  EXPECT_TRUE(overlay(f, none).empty());
}

TEST(Overlay, CurveDrawsOnlyThePointsThatShow) {
  // The E(t) curve drops the points it passes within a quarter pixel of: 400 samples of a
  // constant E draw about as many triangles as its two ends, a zig-zag keeps its corners.
  auto with_history = [](int samples, bool zigzag) {
    FrameData f = make_frame();
    f.history_t.clear();
    f.history_e.clear();
    for (int i = 0; i < samples; ++i) {
      f.history_t.push_back(0.1 * std::pow(10.0, 4.1 * i / (samples - 1)));
      f.history_e.push_back(zigzag ? (i % 2 ? 0.8 : 0.2) : 0.5);
    }
    f.time = f.history_t.back();
    f.efficiency = f.history_e.back();
    return f;
  };
  auto s = make_settings(1920, 1080);
  s.overlay.text = s.overlay.legend = false;
  const std::size_t flat400 = overlay(with_history(400, false), s).size();
  const std::size_t flat2 = overlay(with_history(2, false), s).size();
  const std::size_t zigzag = overlay(with_history(200, true), s).size();
  // 6 triangles (18 vertices) a piece. The ~300 samples on the axis (t >= 1 s) of the flat
  // history become a few pieces (at most 64 samples each); the zig-zag's 150 on the axis
  // all stay.
  EXPECT_LE(flat400, flat2 + 18 * 6);
  EXPECT_GE(zigzag, flat2 + 18 * 148);
}

TEST(Overlay, PlotLiesInItsCorner) {
  const FrameData f = make_frame();
  for (const Corner c :
       {Corner::kTopLeft, Corner::kTopRight, Corner::kBottomLeft, Corner::kBottomRight}) {
    auto s = make_settings(1280, 720);
    s.overlay.text = s.overlay.legend = false;
    s.overlay.plot_corner = c;
    const auto v = overlay(f, s);
    ASSERT_FALSE(v.empty());
    const bool left = c == Corner::kTopLeft || c == Corner::kBottomLeft;
    const bool top = c == Corner::kTopLeft || c == Corner::kTopRight;
    for (const auto& p : v) {
      EXPECT_EQ(p.x < 640, left) << p.x;
      EXPECT_EQ(p.y < 360, top) << p.y;
    }
  }
}

TEST(Overlay, SameCornerPanelsDoNotOverlap) {
  auto s = make_settings(1280, 720);
  s.overlay.plot = false;
  s.overlay.text_corner = s.overlay.legend_corner = Corner::kTopLeft;
  const FrameData f = make_frame();
  auto text_only = s;
  text_only.overlay.legend = false;
  const auto text = overlay(f, text_only);
  float text_bottom = 0;
  for (const auto& p : text) text_bottom = std::max(text_bottom, p.y);
  const auto both = overlay(f, s);
  ASSERT_GT(both.size(), text.size());
  // The legend's vertices come after the text block's, below it.
  for (std::size_t i = text.size(); i < both.size(); ++i) EXPECT_GT(both[i].y, text_bottom);
}

TEST(Overlay, LooksAlikeAtDifferentResolutions) {
  // Scaled to a common size, the overlay covers the same part of the frame.
  const FrameData f = make_frame();
  auto extent = [&](int w, int h) {
    const auto s = make_settings(w, h);
    const auto v = overlay(f, s);
    std::array<float, 4> e{1e9f, 1e9f, -1e9f, -1e9f};
    for (const auto& p : v) {
      e[0] = std::min(e[0], p.x / static_cast<float>(h));
      e[1] = std::min(e[1], p.y / static_cast<float>(h));
      e[2] = std::max(e[2], p.x / static_cast<float>(h));
      e[3] = std::max(e[3], p.y / static_cast<float>(h));
    }
    return e;
  };
  const auto small = extent(640, 360), large = extent(1920, 1080);
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(small[k], large[k], 0.01f) << k;
}

TEST(Overlay, LegendFollowsTheColourMode) {
  auto s = make_settings(1280, 720);
  s.overlay.plot = s.overlay.text = false;
  const FrameData f = make_frame();
  const auto heading = overlay(f, s);
  s.color_mode = ColorMode::kPalette;
  const auto palette = overlay(f, s);
  expect_valid(palette, s);
  // The heading disc is many coloured triangles; the palette swatch is a few of one colour.
  EXPECT_GT(heading.size(), palette.size());
  bool has_palette_colour = false;
  for (const auto& v : palette)
    has_palette_colour |= v.r == s.palette_color[0] && v.g == s.palette_color[1] &&
                          v.b == s.palette_color[2] && v.a == 1.0f;
  EXPECT_TRUE(has_palette_colour);
}

TEST(Overlay, TinyFramesStayValid) {
  for (const auto& [w, h] : {std::pair{16, 12}, std::pair{64, 48}, std::pair{2000, 100}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    const auto s = make_settings(w, h);
    expect_valid(overlay(make_frame(), s), s);
  }
}

TEST(Overlay, TimeAxesHandleAwkwardHistories) {
  // Empty history, t = 0 samples on a log axis, NaN values, a range past the history,
  // a linear axis and an explicit font size: always valid triangles.
  const Font font(kFontPath, 16);
  for (int variant = 0; variant < 6; ++variant) {
    SCOPED_TRACE(variant);
    FrameData f = make_frame();
    auto s = make_settings(800, 600);
    if (variant == 0) f.history_t.clear(), f.history_e.clear();
    if (variant == 1) f.history_t.front() = 0, f.history_t[1] = -1;
    if (variant == 2) f.history_e[10] = NAN, f.efficiency = NAN, f.time = NAN;
    if (variant == 3) s.overlay.plot_t_max = 100;  // the history runs past the axis
    if (variant == 4) s.overlay.plot_time_axis = TimeAxis::kLinear, s.overlay.plot_t_min = 0;
    if (variant == 5) s.overlay.font_size = 30, s.overlay.plot_t_min = -5;
    const auto v = build_overlay(f, s, font);
    EXPECT_GT(v.size(), 100u);
    expect_valid(v, s);
  }
}

// camera.fit = "clear": the cube's outline moved (and shrunk where needed) off the corner
// panels, with a margin, and left alone when no panel meets it.
TEST(FitClearOf, TheCubeClearsEveryPanelAndStaysOnTheFrame) {
  for (double distance : {2.9, 2.2, 1.6}) {
    SCOPED_TRACE("distance " + std::to_string(distance));
    CameraSettings c;
    c.distance = distance;
    const Camera camera = make_camera(c, 50, 1280, 720, 0);
    // The default overlay's boxes at 1280x720: text top left, legend top right, plot bottom
    // right (as build_overlay lays them out).
    const std::vector<std::array<float, 4>> panels = {
        {16, 16, 143, 195}, {1104, 16, 1264, 175}, {855, 531, 1264, 704}};
    const Camera fitted = fit_clear_of(camera, 50, panels);
    const float margin = 0.02f * 720;
    float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f, before = 0, after = 0;
    for (int k = 0; k < 8; ++k) {
      const glm::vec3 corner((k & 1) ? 50.0f : 0.0f, (k & 2) ? 50.0f : 0.0f,
                             (k & 4) ? 50.0f : 0.0f);
      const glm::vec3 p = fitted.to_pixels(corner), q = camera.to_pixels(corner);
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
      EXPECT_GE(p.x, 0);
      EXPECT_LE(p.x, 1280);
      EXPECT_GE(p.y, 0);
      EXPECT_LE(p.y, 720);
      before = std::max(before, std::abs(q.x - camera.to_pixels(glm::vec3(25)).x));
      after = std::max(after, std::abs(p.x - fitted.to_pixels(glm::vec3(25)).x));
    }
    for (const auto& b : panels) {
      const bool apart = x1 <= b[0] - margin + 0.5f || x0 >= b[2] + margin - 0.5f ||
                         y1 <= b[1] - margin + 0.5f || y0 >= b[3] + margin - 0.5f;
      EXPECT_TRUE(apart) << "outline " << x0 << ".." << x1 << " x " << y0 << ".." << y1
                         << " meets the panel at " << b[0] << ", " << b[1];
    }
    EXPECT_LE(after, before * 1.0001f) << "never enlarged";
  }
  // No panel in the way: the same camera.
  CameraSettings far;
  far.distance = 6;
  const Camera small = make_camera(far, 50, 1280, 720, 0);
  const Camera same = fit_clear_of(small, 50, {{16, 16, 143, 195}});
  EXPECT_EQ(same.projection, small.projection);
}

}  // namespace
}  // namespace floc
