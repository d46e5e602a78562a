#include "render/overlay.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "plot/ticks.h"
#include "render/color.h"
#include "render/colormap.h"
#include "render/data_dir.h"
#include "render/gl_instances.h"
#include "render/theme.h"

// stb_truetype is compiled here, static to this file (so it cannot clash with the copy in
// Debian's libstb), with its own warnings silenced: it is not written for -Wconversion.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wsign-conversion"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#pragma GCC diagnostic ignored "-Wcast-qual"
#define STBTT_STATIC
#define STB_TRUETYPE_IMPLEMENTATION
#include <stb_truetype.h>
#pragma GCC diagnostic pop

namespace floc {

// ---------------------------------------------------------------------------------------------
// Font

namespace {

constexpr int kFirstChar = 32;  // ' '
constexpr int kCharCount = 95;  // ' ' .. '~'
constexpr int kWhiteRows = 4;   // fully covered rows below the glyphs, for solid fills

std::vector<unsigned char> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("cannot read font file '" + path + "': " + std::strerror(errno));
  std::vector<unsigned char> bytes((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
  if (in.bad()) throw std::runtime_error("cannot read font file '" + path + "': read error");
  return bytes;
}

}  // namespace

Font::Font(const std::string& ttf_path, float pixel_height) {
  if (!(pixel_height >= 1 && pixel_height <= 512))
    throw std::invalid_argument("font pixel height for '" + ttf_path +
                                "' must be in [1, 512], got " + std::to_string(pixel_height));
  const std::vector<unsigned char> ttf = read_file(ttf_path);
  stbtt_fontinfo info;
  // stb_truetype trusts its input: refuse files too short to hold a font header before it reads.
  const int offset = ttf.size() >= 12 ? stbtt_GetFontOffsetForIndex(ttf.data(), 0) : -1;
  if (offset < 0 || !stbtt_InitFont(&info, ttf.data(), offset))
    throw std::runtime_error("cannot parse font file '" + ttf_path + "': not a TrueType font (" +
                             std::to_string(ttf.size()) + " bytes)");

  const float scale = stbtt_ScaleForPixelHeight(&info, pixel_height);
  int ascent = 0, descent = 0, line_gap = 0;
  stbtt_GetFontVMetrics(&info, &ascent, &descent, &line_gap);
  pixel_height_ = pixel_height;
  ascent_ = static_cast<float>(ascent) * scale;
  descent_ = -static_cast<float>(descent) * scale;
  line_height_ = static_cast<float>(ascent - descent + line_gap) * scale;

  // Small text is rasterised at twice the horizontal resolution (stb prefilters it), so glyphs
  // can sit at fractional x positions and still look even; large text does not need it.
  const unsigned oversample = pixel_height < 40 ? 2 : 1;
  const int padding = 1;
  // Guess an atlas from the glyph cell size, then grow it until everything fits.
  const double cell_w = pixel_height * 0.7 * oversample + padding + oversample;
  const double cell_h = pixel_height + padding + 2;
  const double area = kCharCount * cell_w * cell_h * 1.3;
  int width = 64;
  while (static_cast<double>(width) * width < area) width *= 2;
  int height = std::max(16, static_cast<int>(std::ceil(area / width)));
  std::vector<stbtt_packedchar> packed(kCharCount);
  for (;;) {
    atlas_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height + kWhiteRows),
                  0);
    stbtt_pack_context pack;
    if (!stbtt_PackBegin(&pack, atlas_.data(), width, height, width, padding, nullptr))
      throw std::runtime_error("cannot rasterise font file '" + ttf_path + "': out of memory");
    stbtt_PackSetOversampling(&pack, oversample, 1);
    const int ok = stbtt_PackFontRange(&pack, ttf.data(), 0, pixel_height, kFirstChar, kCharCount,
                                       packed.data());
    stbtt_PackEnd(&pack);
    if (ok) break;
    if (height > 8192)
      throw std::runtime_error("cannot rasterise font file '" + ttf_path + "' at " +
                               std::to_string(pixel_height) + " px: glyphs do not fit an atlas");
    height = height * 3 / 2;
  }
  atlas_width_ = width;
  atlas_height_ = height + kWhiteRows;
  std::fill(atlas_.begin() + static_cast<std::ptrdiff_t>(width) * height, atlas_.end(),
            std::uint8_t{255});
  // The middle of the white rows: with linear filtering every texel it touches is covered.
  white_uv_ = {2.0f / static_cast<float>(width), (static_cast<float>(height) + 0.5f * kWhiteRows) /
                                                     static_cast<float>(atlas_height_)};

  glyphs_.resize(kCharCount);
  advance_.resize(kCharCount);
  for (int c = 0; c < kCharCount; ++c) {
    float pen_x = 0, pen_y = 0;
    stbtt_aligned_quad q;
    stbtt_GetPackedQuad(packed.data(), atlas_width_, atlas_height_, c, &pen_x, &pen_y, &q, 0);
    glyphs_[static_cast<std::size_t>(c)] = {q.x0, q.y0, q.x1, q.y1, q.s0, q.t0, q.s1, q.t1};
    advance_[static_cast<std::size_t>(c)] = pen_x;
  }
}

std::array<float, 2> Font::white_uv() const {
  return white_uv_;
}

namespace {
std::size_t glyph_index(char ch) {
  const int c = static_cast<unsigned char>(ch);
  return static_cast<std::size_t>(
      c >= kFirstChar && c < kFirstChar + kCharCount ? c - kFirstChar : '?' - kFirstChar);
}
}  // namespace

float Font::text_width(const std::string& text, float scale) const {
  float width = 0;
  for (const char ch : text) width += advance_[glyph_index(ch)];
  return width * scale;
}

void Font::append_text(const std::string& text, float x, float y, float scale,
                       const std::array<float, 4>& rgba, std::vector<OverlayVertex>& out) const {
  // A whole-pixel baseline keeps the (vertically not oversampled) glyphs on the texel grid.
  const float baseline = std::round(y);
  float pen = x;
  for (const char ch : text) {
    const std::size_t i = glyph_index(ch);
    const auto& g = glyphs_[i];
    if (g[2] > g[0] && g[3] > g[1]) {
      const float x0 = pen + g[0] * scale, y0 = baseline + g[1] * scale;
      const float x1 = pen + g[2] * scale, y1 = baseline + g[3] * scale;
      const OverlayVertex tl{x0, y0, g[4], g[5], rgba[0], rgba[1], rgba[2], rgba[3]};
      const OverlayVertex tr{x1, y0, g[6], g[5], rgba[0], rgba[1], rgba[2], rgba[3]};
      const OverlayVertex br{x1, y1, g[6], g[7], rgba[0], rgba[1], rgba[2], rgba[3]};
      const OverlayVertex bl{x0, y1, g[4], g[7], rgba[0], rgba[1], rgba[2], rgba[3]};
      out.insert(out.end(), {tl, tr, br, tl, br, bl});
    }
    pen += advance_[i] * scale;
  }
}

float overlay_font_size(const RenderSettings& settings) {
  const double size =
      settings.overlay.font_size > 0 && std::isfinite(settings.overlay.font_size)
          ? settings.overlay.font_size
          // A 45th of the height, but at least 11 px from 352 lines up
          // (legible at 640x360); smaller frames a 32nd.
          : std::max(settings.height / 45.0, std::min(11.0, settings.height / 32.0));
  return static_cast<float>(std::clamp(size, 1.0, 512.0));
}

// ---------------------------------------------------------------------------------------------
// Overlay

namespace {

struct Point {
  float x, y;
};
struct Box {
  float x0, y0, x1, y1;
  float width() const { return x1 - x0; }
  float height() const { return y1 - y0; }
};

constexpr float kPi = 3.14159265358979f;

Rgba with_alpha(Rgba c, float a) {
  c[3] = a;
  return c;
}

/// Emits solid and text triangles in pixel coordinates.
class Painter {
 public:
  Painter(const Font& font, float font_px, const FrameColors& colors,
          std::vector<OverlayVertex>& out)
      : font_(font), scale_(font_px / font.pixel_height()), colors_(colors), out_(out) {
    const auto uv = font.white_uv();
    u_ = uv[0];
    v_ = uv[1];
  }

  /// The frame's colours (the theme's, or the scene's own).
  const FrameColors& colors() const { return colors_; }
  float em() const { return font_.pixel_height() * scale_; }
  float ascent() const { return font_.ascent() * scale_; }
  float descent() const { return font_.descent() * scale_; }
  float line_height() const { return font_.line_height() * scale_; }
  float text_width(const std::string& s) const { return font_.text_width(s, scale_); }
  void text(const std::string& s, float x, float baseline, const Rgba& c) {
    font_.append_text(s, x, baseline, scale_, c, out_);
  }

  void vertex(Point p, const Rgba& c) {
    out_.push_back({p.x, p.y, u_, v_, c[0], c[1], c[2], c[3]});
  }
  void triangle(Point a, Point b, Point c, const Rgba& ca, const Rgba& cb, const Rgba& cc) {
    vertex(a, ca);
    vertex(b, cb);
    vertex(c, cc);
  }
  /// Quad a-b-c-d (in order around it) with a colour per corner.
  void quad(Point a, Point b, Point c, Point d, const Rgba& ca, const Rgba& cb, const Rgba& cc,
            const Rgba& cd) {
    triangle(a, b, c, ca, cb, cc);
    triangle(a, c, d, ca, cc, cd);
  }
  void rect(const Box& r, const Rgba& c) {
    quad({r.x0, r.y0}, {r.x1, r.y0}, {r.x1, r.y1}, {r.x0, r.y1}, c, c, c, c);
  }
  /// A horizontal or vertical line snapped to whole pixels, so axes and ticks stay crisp.
  /// Lines thinner than a pixel are a pixel wide and fainter, so small frames look alike.
  void hline(float x0, float x1, float y, float w, const Rgba& c) {
    const float px = std::max(1.0f, std::round(w)), y0 = std::round(y - 0.5f * px);
    rect({std::round(x0), y0, std::round(x1), y0 + px}, with_alpha(c, c[3] * std::min(w, 1.0f)));
  }
  void vline(float x, float y0, float y1, float w, const Rgba& c) {
    const float px = std::max(1.0f, std::round(w)), x0 = std::round(x - 0.5f * px);
    rect({x0, std::round(y0), x0 + px, std::round(y1)}, with_alpha(c, c[3] * std::min(w, 1.0f)));
  }

  /// A rectangle with corners rounded by `radius`.
  void rounded_rect(const Box& r, float radius, const Rgba& c) {
    if (!(r.width() > 0 && r.height() > 0)) return;
    radius = std::clamp(radius, 0.0f, 0.5f * std::min(r.width(), r.height()));
    rect({r.x0 + radius, r.y0, r.x1 - radius, r.y1}, c);
    rect({r.x0, r.y0 + radius, r.x0 + radius, r.y1 - radius}, c);
    rect({r.x1 - radius, r.y0 + radius, r.x1, r.y1 - radius}, c);
    constexpr int kSteps = 6;
    const Point centres[4] = {{r.x1 - radius, r.y0 + radius},
                              {r.x0 + radius, r.y0 + radius},
                              {r.x0 + radius, r.y1 - radius},
                              {r.x1 - radius, r.y1 - radius}};
    for (int corner = 0; corner < 4; ++corner) {
      const Point o = centres[corner];
      for (int i = 0; i < kSteps; ++i) {
        const float a0 = 0.5f * kPi * (static_cast<float>(corner) + static_cast<float>(i) / kSteps);
        const float a1 =
            0.5f * kPi * (static_cast<float>(corner) + static_cast<float>(i + 1) / kSteps);
        triangle(o, {o.x + radius * std::cos(a0), o.y - radius * std::sin(a0)},
                 {o.x + radius * std::cos(a1), o.y - radius * std::sin(a1)}, c, c, c);
      }
    }
  }

  /// A filled disc whose edge fades out over one pixel.
  void disc(Point centre, float radius, const Rgba& c) {
    constexpr int kSteps = 24;
    const float inner = std::max(radius - 0.5f, 0.0f), outer = radius + 0.5f;
    const Rgba clear = with_alpha(c, 0);
    for (int i = 0; i < kSteps; ++i) {
      const float a0 = 2 * kPi * static_cast<float>(i) / kSteps;
      const float a1 = 2 * kPi * static_cast<float>(i + 1) / kSteps;
      const Point d0{std::cos(a0), std::sin(a0)}, d1{std::cos(a1), std::sin(a1)};
      const Point i0{centre.x + inner * d0.x, centre.y + inner * d0.y};
      const Point i1{centre.x + inner * d1.x, centre.y + inner * d1.y};
      triangle(centre, i0, i1, c, c, c);
      quad(i0, {centre.x + outer * d0.x, centre.y + outer * d0.y},
           {centre.x + outer * d1.x, centre.y + outer * d1.y}, i1, c, clear, clear, c);
    }
  }

  /// A polyline `width` pixels wide with mitred joins and edges that fade out over one pixel,
  /// which looks anti-aliased without multisampling.
  void polyline(const std::vector<Point>& pts, float width, const Rgba& c) {
    const std::size_t n = pts.size();
    if (n < 2) return;
    // The cross-section is a plateau with one-pixel ramps, covering `width` pixels in all.
    // Lines thinner than a pixel have no plateau and a lower peak instead, so they get fainter
    // rather than wider than they should be.
    const float core = std::max(0.5f * width - 0.5f, 0.0f);
    const float outer = width >= 1 ? core + 1.0f : 0.5f + 0.5f * width;
    const float alpha = width >= 1 ? 1.0f : width / outer;
    const Rgba solid = with_alpha(c, c[3] * alpha), clear = with_alpha(c, 0);
    auto normal_of = [&](std::size_t i) {  // unit normal of segment i -> i+1
      const float dx = pts[i + 1].x - pts[i].x, dy = pts[i + 1].y - pts[i].y;
      const float len = std::sqrt(dx * dx + dy * dy);
      return Point{-dy / len, dx / len};
    };
    auto offset_at = [&](std::size_t i) {  // mitre direction scaled to keep the width
      if (i == 0) return normal_of(0);
      if (i == n - 1) return normal_of(n - 2);
      const Point a = normal_of(i - 1), b = normal_of(i);
      Point m{a.x + b.x, a.y + b.y};
      const float len = std::sqrt(m.x * m.x + m.y * m.y);
      if (len < 1e-3f) return b;  // a full reversal has no mitre
      m = {m.x / len, m.y / len};
      // Limit the mitre so spikes of a noisy E(t) do not grow long points.
      const float stretch = std::min(1.0f / std::max(m.x * b.x + m.y * b.y, 1e-3f), 2.0f);
      return Point{m.x * stretch, m.y * stretch};
    };
    Point prev = offset_at(0);
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Point next = offset_at(i + 1);
      const Point a = pts[i], b = pts[i + 1];
      auto at = [](Point p, Point o, float s) { return Point{p.x + o.x * s, p.y + o.y * s}; };
      if (core > 0)
        quad(at(a, prev, -core), at(b, next, -core), at(b, next, core), at(a, prev, core), solid,
             solid, solid, solid);
      quad(at(a, prev, core), at(b, next, core), at(b, next, outer), at(a, prev, outer), solid,
           solid, clear, clear);
      quad(at(a, prev, -outer), at(b, next, -outer), at(b, next, -core), at(a, prev, -core), clear,
           clear, solid, solid);
      prev = next;
    }
  }

  /// A circle outline: a polyline round it, back to its first point.
  void circle(Point centre, float radius, float width, const Rgba& c) {
    constexpr int kSteps = 48;
    std::vector<Point> pts;
    for (int i = 0; i <= kSteps; ++i) {
      const float a = 2 * kPi * static_cast<float>(i) / kSteps;
      pts.push_back({centre.x + radius * std::cos(a), centre.y + radius * std::sin(a)});
    }
    polyline(pts, width, c);
  }

 private:
  const Font& font_;
  float scale_;
  const FrameColors& colors_;
  std::vector<OverlayVertex>& out_;
  float u_ = 0, v_ = 0;
};

/// Places panels in the frame's corners; panels sharing a corner stack away from it.
class CornerLayout {
 public:
  CornerLayout(float width, float height, float margin)
      : width_(width), height_(height), margin_(margin) {}

  Box place(Corner corner, float w, float h) {
    w = std::min(w, width_ - 2 * margin_);
    h = std::min(h, height_ - 2 * margin_);
    const auto i = static_cast<std::size_t>(corner);
    const bool left = corner == Corner::kTopLeft || corner == Corner::kBottomLeft;
    const bool top = corner == Corner::kTopLeft || corner == Corner::kTopRight;
    const float x0 = left ? margin_ : width_ - margin_ - w;
    const float y0 = top ? margin_ + used_[i] : height_ - margin_ - used_[i] - h;
    used_[i] += h + 0.5f * margin_;
    placed_.push_back({x0, y0, x0 + w, y0 + h});
    return {x0, y0, x0 + w, y0 + h};
  }
  const std::vector<std::array<float, 4>>& placed() const { return placed_; }

 private:
  float width_, height_, margin_;
  std::array<float, 4> used_{};
  std::vector<std::array<float, 4>> placed_;
};

// ----- the three overlays

AxisScale time_axis(const FrameData& frame, const OverlaySettings& s) {
  AxisScale axis{s.plot_time_axis == TimeAxis::kLog, s.plot_t_min, s.plot_t_max};
  const double last = frame.history_t.empty() ? frame.time : frame.history_t.back();
  if (!std::isfinite(axis.lo) || (axis.log && axis.lo <= 0)) axis.lo = axis.log ? 1 : 0;
  // Without an end time the axis runs to "now", but spans at least a decade from its start.
  const double shortest = axis.lo > 0 ? axis.lo * 10 : axis.lo + 1;
  if (!(axis.hi > 0) || !std::isfinite(axis.hi))
    axis.hi = std::max(std::isfinite(last) ? last : 0.0, shortest);
  if (!(axis.hi > axis.lo)) axis.hi = shortest;
  return axis;
}

void draw_panel(Painter& p, const Box& b) {
  if (p.colors().panel[3] > 0) p.rounded_rect(b, 0.35f * p.em(), p.colors().panel);
}

/// Level of detail for a polyline in pixels: drops the points the line would pass within
/// `tolerance` of anyway (each dropped point is within it of the straight piece that replaces
/// it; at most 64 points go into one piece). A log-spaced E(t) history has thousands of
/// points, each drawn as six triangles, where a few hundred pieces show the same curve.
void simplify_polyline(std::vector<Point>& pts, float tolerance) {
  const std::size_t n = pts.size();
  if (n < 3) return;
  const float tolerance2 = tolerance * tolerance;
  auto off_line = [&](Point q, Point a, Point b) {  // squared distance of q from segment a-b
    const float dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
    float t = len2 > 0 ? ((q.x - a.x) * dx + (q.y - a.y) * dy) / len2 : 0.0f;
    t = std::clamp(t, 0.0f, 1.0f);
    const float ex = q.x - (a.x + t * dx), ey = q.y - (a.y + t * dy);
    return ex * ex + ey * ey;
  };
  std::vector<Point> kept;
  kept.reserve(n);
  kept.push_back(pts[0]);
  std::size_t anchor = 0;
  for (std::size_t k = 1; k + 1 < n; ++k) {
    // Can pts[k] go? Every point since the last kept one must lie near anchor -> k + 1.
    bool fits = k - anchor < 64;
    for (std::size_t m = anchor + 1; m <= k && fits; ++m)
      fits = off_line(pts[m], pts[anchor], pts[k + 1]) <= tolerance2;
    if (!fits) {
      kept.push_back(pts[k]);
      anchor = k;
    }
  }
  kept.push_back(pts[n - 1]);
  pts.swap(kept);
}

// The plot's frame: where its axes go and how values map to pixels.
struct PlotFrame {
  Box panel, area;
  AxisScale axis;
  float em = 0, pad = 0, tick = 0, gap = 0, line_w = 0, dot_radius = 0;
  float x_at(double t) const {
    return area.x0 + static_cast<float>(std::clamp(axis.fraction(t), 0.0, 1.0)) * area.width();
  }
  float y_at(double e) const {
    return area.y1 - static_cast<float>(std::clamp(e, 0.0, 1.0)) * area.height();
  }
};

// Grid, ticks, tick labels and axis labels, drawn before the curve so it lies over them.
void draw_plot_axes(Painter& p, const PlotFrame& f) {
  const Box& area = f.area;
  const Box& panel = f.panel;
  const AxisScale& axis = f.axis;
  const float em = f.em, pad = f.pad, tick = f.tick, gap = f.gap, line_w = f.line_w;
  const std::string x_label = "t (s)", y_label = "E";
  auto x_at = [&](double t) { return f.x_at(t); };
  auto y_at = [&](double e) { return f.y_at(e); };
  // As many x ticks as fit with at least 1.5 em between neighbouring labels.
  const std::vector<Tick> x_ticks = fitted_ticks(
      axis, area.width(), em, [&](const std::string& label) { return p.text_width(label); });
  const float label_baseline = area.y1 + tick + gap + p.ascent();
  for (const Tick& t : x_ticks) {
    const float x = x_at(t.value);
    const bool major = !t.label.empty();
    if (major) p.vline(x, area.y0, area.y1, line_w, p.colors().grid);
    p.vline(x, area.y1, area.y1 + (major ? tick : 0.6f * tick), line_w, p.colors().axis);
    if (major)
      p.text(t.label, x - 0.5f * p.text_width(t.label), label_baseline, p.colors().text_dim);
  }
  for (const double e : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    const float y = y_at(e);
    const bool major = e == 0.0 || e == 0.5 || e == 1.0;
    if (major && e > 0) p.hline(area.x0, area.x1, y, line_w, p.colors().grid);
    p.hline(area.x0 - (major ? tick : 0.6f * tick), area.x0, y, line_w, p.colors().axis);
    if (major) {
      const std::string label = e == 0.0 ? "0" : e == 1.0 ? "1" : "0.5";
      p.text(label, area.x0 - tick - gap - p.text_width(label),
             y + 0.5f * (p.ascent() - p.descent()), p.colors().text_dim);
    }
  }
  p.vline(area.x0, area.y0, area.y1 + 0.5f * line_w, line_w, p.colors().axis);
  p.hline(area.x0 - 0.5f * line_w, area.x1, area.y1, line_w, p.colors().axis);
  p.text(x_label, 0.5f * (area.x0 + area.x1 - p.text_width(x_label)),
         label_baseline + p.descent() + gap + p.ascent(), p.colors().text);
  p.text(y_label, panel.x0 + pad, 0.5f * (area.y0 + area.y1) + 0.5f * (p.ascent() - p.descent()),
         p.colors().text);
}

// The history curve, clipped to the axis.
void draw_history_curve(Painter& p, const PlotFrame& plot, const FrameData& frame, float unit) {
  const Box& area = plot.area;
  const AxisScale& axis = plot.axis;
  auto y_at = [&](double e) { return plot.y_at(e); };
  // it starts on the left edge (where t <= 0 on a log
  // axis is put, too) and ends where it leaves on the right. Points closer than half a pixel
  // to the last one add nothing but triangles.
  std::vector<Point> pts;
  const std::size_t n = std::min(frame.history_t.size(), frame.history_e.size());
  pts.reserve(std::min<std::size_t>(n, 4096));
  auto emit = [&](double f, double e, bool keep) {
    const Point q{area.x0 + static_cast<float>(f) * area.width(), y_at(e)};
    if (keep || pts.empty() || std::abs(q.x - pts.back().x) + std::abs(q.y - pts.back().y) >= 0.5f)
      pts.push_back(q);
  };
  double prev_f = 0, prev_e = 0;
  bool have_prev = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = frame.history_t[i], e = frame.history_e[i];
    if (!std::isfinite(e) || std::isnan(t)) continue;
    const double f = (axis.log && t <= 0) ? -INFINITY : axis.fraction(t);
    if (f < 0) {  // before the axis: remembered only to enter at the left edge
      prev_f = f;
      prev_e = e;
      have_prev = true;
      continue;
    }
    if (pts.empty() && have_prev) {
      emit(0, std::isfinite(prev_f) ? prev_e + (e - prev_e) * (0 - prev_f) / (f - prev_f) : prev_e,
           true);
    }
    if (f > 1) {
      if (have_prev && prev_f <= 1)
        emit(1, prev_e + (e - prev_e) * (1 - std::max(prev_f, 0.0)) / (f - std::max(prev_f, 0.0)),
             true);
      break;
    }
    emit(f, e, i + 1 == n);
    prev_f = f;
    prev_e = e;
    have_prev = true;
  }
  // Drop exact repeats (kept ends can coincide): a zero-length piece has no direction.
  pts.erase(std::unique(pts.begin(), pts.end(),
                        [](Point a, Point b) { return a.x == b.x && a.y == b.y; }),
            pts.end());
  simplify_polyline(pts, 0.25f);
  p.polyline(pts, 2.0f * unit, p.colors().curve);
}

// The current value: a dot on the curve and its number beside it.
void draw_current_value(Painter& p, const PlotFrame& f, const FrameData& frame) {
  const Box& panel = f.panel;
  const float pad = f.pad, gap = f.gap, dot_radius = f.dot_radius;
  const double now_f = f.axis.fraction(frame.time);
  if (std::isfinite(frame.efficiency) && !std::isnan(now_f) && now_f <= 1 + 1e-9) {
    const Point dot{f.x_at(frame.time), f.y_at(frame.efficiency)};
    p.disc(dot, dot_radius, p.colors().curve);
    char buf[16];
    std::snprintf(buf, sizeof buf, "%.3f", std::clamp(frame.efficiency, 0.0, 1.0));
    // Centred on the dot, but above the time axis (which would run through it) and inside
    // the panel.
    const float baseline =
        std::max(std::min({dot.y + 0.5f * (p.ascent() - p.descent()),
                           f.area.y1 - 0.5f * f.line_w - p.descent() - 1, panel.y1 - pad}),
                 panel.y0 + pad + p.ascent());
    p.text(buf, dot.x + dot_radius + gap, baseline, p.colors().text);
  }
}

void draw_plot(Painter& p, CornerLayout& layout, const FrameData& frame,
               const RenderSettings& settings, float unit) {
  const OverlaySettings& s = settings.overlay;
  const float em = p.em();
  const Box panel = layout.place(s.plot_corner, static_cast<float>(s.plot_width * settings.width),
                                 static_cast<float>(s.plot_height * settings.height));
  if (panel.width() <= 0 || panel.height() <= 0) return;
  draw_panel(p, panel);

  PlotFrame f;
  f.panel = panel;
  f.axis = time_axis(frame, s);
  f.em = em;
  f.pad = 0.6f * em;
  f.tick = 0.3f * em;
  f.gap = 0.25f * em;
  f.line_w = unit;
  f.dot_radius = std::max(2.0f, 0.2f * em);
  const float pad = f.pad, tick = f.tick, gap = f.gap, dot_radius = f.dot_radius;
  const std::string y_label = "E";
  const std::string y_tick_label = "0.5";  // widest y tick label
  // Plot area: room on the left for "E" and the y tick labels, below for the x tick labels
  // and "t (s)", on the right for the current value, which sits right of the curve's end
  // where it can never cover the curve (and which covers half of the last x tick label).
  f.area = Box{
      panel.x0 + pad + p.text_width(y_label) + 3 * gap + p.text_width(y_tick_label) + gap + tick,
      panel.y0 + pad + 0.5f * p.ascent(),
      panel.x1 - pad - p.text_width("0.000") - dot_radius - 2 * gap,
      panel.y1 - pad - tick - gap - 2 * (p.ascent() + p.descent()) - gap};
  if (f.area.width() < 2 * em || f.area.height() < em) return;
  draw_plot_axes(p, f);
  draw_history_curve(p, f, frame, unit);
  draw_current_value(p, f, frame);
}

void draw_text_block(Painter& p, CornerLayout& layout, const FrameData& frame,
                     const RenderSettings& settings) {
  std::vector<std::pair<std::string, std::string>> lines;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f s", frame.time);
  lines.emplace_back("t", buf);
  std::snprintf(buf, sizeof buf, "%.3f", frame.efficiency);
  lines.emplace_back("E", buf);
  lines.insert(lines.end(), frame.parameters.begin(), frame.parameters.end());

  // The font is monospaced: padding the labels to one length lines up the '=' signs.
  std::size_t label_len = 0;
  for (const auto& l : lines) label_len = std::max(label_len, l.first.size());
  float width = 0;
  for (auto& l : lines) {
    l.first.resize(label_len, ' ');
    l.first += " = ";
    width = std::max(width, p.text_width(l.first) + p.text_width(l.second));
  }
  const float pad = 0.6f * p.em();
  const float height =
      2 * pad + p.ascent() + p.descent() + static_cast<float>(lines.size() - 1) * p.line_height();
  const Box panel = layout.place(settings.overlay.text_corner, width + 2 * pad, height);
  draw_panel(p, panel);
  float baseline = panel.y0 + pad + p.ascent();
  for (const auto& l : lines) {
    p.text(l.first, panel.x0 + pad, baseline, p.colors().text_dim);
    p.text(l.second, panel.x0 + pad + p.text_width(l.first), baseline, p.colors().text);
    baseline += p.line_height();
  }
}

/// One label: a panel with its text in a corner, or next to its agent's head (up and to the
/// right of it, by the head's radius and a little more), when the agent is in front of the
/// eye and on the frame.
void draw_label(Painter& p, CornerLayout& layout, const FrameData& frame,
                const RenderSettings& settings, const OverlayLabel& label, const Camera* camera) {
  const float pad = 0.4f * p.em();
  const float w = p.text_width(label.text) + 2 * pad;
  const float h = p.ascent() + p.descent() + 2 * pad;
  Box box;
  if (label.agent < 0) {
    box = layout.place(label.corner, w, h);
  } else {
    const auto i = static_cast<std::size_t>(label.agent);
    const auto n = static_cast<std::size_t>(std::max(frame.agents, 0));
    const auto samples = static_cast<std::size_t>(std::max(frame.samples, 0));
    if (!camera || i >= n || samples == 0 || frame.trail.size() < n * samples * 3) return;
    const float* q = frame.trail.data() + (i * samples + samples - 1) * 3;
    const glm::vec3 at(q[0], q[1], q[2]);
    const glm::vec3 px = camera->to_pixels(at);
    if (!(px.z > 0)) return;  // behind the eye
    const float head =
        static_cast<float>(settings.head_size * frame.box) * camera->pixels_per_metre(at);
    const float gap = 0.7071f * head + 0.3f * p.em();
    box = {px.x + gap, px.y - gap - h, px.x + gap + w, px.y - gap};
    const auto width = static_cast<float>(settings.width),
               height = static_cast<float>(settings.height);
    if (box.x1 < 0 || box.y1 < 0 || box.x0 > width || box.y0 > height) return;
  }
  draw_panel(p, box);
  p.text(label.text, box.x0 + pad, box.y0 + pad + p.ascent(), p.colors().text);
}

/// The heading colour map as seen from above: the centre is straight up, the middle ring
/// horizontal (azimuth around it, +x to the right, +y up) and the rim straight down: an
/// azimuthal equidistant view of the whole sphere, so every colour a trail can have appears.
void draw_heading_disc(Painter& p, Point centre, float radius, Theme theme) {
  constexpr int kRings = 8, kSectors = 40;
  auto point = [&](int ring, int sector) {
    const float rho = static_cast<float>(ring) / kRings;
    const float phi = 2 * kPi * static_cast<float>(sector) / kSectors;
    return Point{centre.x + radius * rho * std::cos(phi), centre.y - radius * rho * std::sin(phi)};
  };
  auto color = [&](int ring, int sector) {
    const float polar = kPi * static_cast<float>(ring) / kRings;
    const float phi = 2 * kPi * static_cast<float>(sector) / kSectors;
    const auto c = heading_color(std::sin(polar) * std::cos(phi), std::sin(polar) * std::sin(phi),
                                 std::cos(polar), theme);
    return Rgba{c[0], c[1], c[2], 1.0f};
  };
  std::array<Rgba, kSectors + 1> inner, outer;
  for (int j = 0; j <= kSectors; ++j) inner[static_cast<std::size_t>(j)] = color(0, j);
  for (int ring = 0; ring < kRings; ++ring) {
    for (int j = 0; j <= kSectors; ++j) outer[static_cast<std::size_t>(j)] = color(ring + 1, j);
    for (int j = 0; j < kSectors; ++j) {
      const auto a = static_cast<std::size_t>(j), b = static_cast<std::size_t>(j + 1);
      if (ring == 0)
        p.triangle(centre, point(1, j), point(1, j + 1), inner[a], outer[a], outer[b]);
      else
        p.quad(point(ring, j), point(ring + 1, j), point(ring + 1, j + 1), point(ring, j + 1),
               inner[a], outer[a], outer[b], inner[b]);
    }
    inner = outer;
  }
  // Fade the rim over a pixel.
  for (int j = 0; j < kSectors; ++j) {
    const float phi0 = 2 * kPi * static_cast<float>(j) / kSectors;
    const float phi1 = 2 * kPi * static_cast<float>(j + 1) / kSectors;
    const float r = radius + 1;
    const auto a = static_cast<std::size_t>(j), b = static_cast<std::size_t>(j + 1);
    p.quad(point(kRings, j), {centre.x + r * std::cos(phi0), centre.y - r * std::sin(phi0)},
           {centre.x + r * std::cos(phi1), centre.y - r * std::sin(phi1)}, point(kRings, j + 1),
           outer[a], with_alpha(outer[a], 0), with_alpha(outer[b], 0), outer[b]);
  }
}

std::string scale_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

/// The colour bar of a per-agent quantity: its name and unit above, the colormap as a bar with
/// its ends' values (and the middle's) below, how the range was chosen under them.
void draw_color_bar(Painter& p, CornerLayout& layout, const FrameData& frame,
                    const RenderSettings& settings) {
  const ColorScale& scale = frame.color_scale;
  const float em = p.em(), pad = 0.6f * em, gap = 0.3f * em, line = p.ascent() + p.descent();
  const std::string lo = scale_number(scale.lo), hi = scale_number(scale.hi),
                    mid = scale_number(0.5 * (scale.lo + scale.hi));
  const float bar_w = std::max({8.0f * em, p.text_width(scale.label),
                                p.text_width(lo) + p.text_width(mid) + p.text_width(hi) + 2 * em});
  const float bar_h = 0.9f * em, tick = 0.25f * em;
  const bool note = !scale.note.empty();
  const float width = std::max(bar_w, note ? p.text_width(scale.note) : 0.0f) + 2 * pad;
  const float height =
      2 * pad + line + gap + bar_h + tick + gap + line + (note ? gap + line : 0.0f);
  const Box panel = layout.place(settings.overlay.legend_corner, width, height);
  draw_panel(p, panel);
  const float x0 = panel.x0 + pad, x1 = x0 + bar_w;
  float y = panel.y0 + pad + p.ascent();
  p.text(scale.label, x0, y, p.colors().text);
  const float top = y + p.descent() + gap, bottom = top + bar_h;
  constexpr int kSteps = 48;
  for (int k = 0; k < kSteps; ++k) {
    const float t0 = static_cast<float>(k) / kSteps, t1 = static_cast<float>(k + 1) / kSteps;
    const Rgb a = colormap_color(settings.colormap, t0, settings.theme),
              b = colormap_color(settings.colormap, t1, settings.theme);
    const Rgba ca{a[0], a[1], a[2], 1}, cb{b[0], b[1], b[2], 1};
    const float xa = x0 + t0 * bar_w, xb = x0 + t1 * bar_w;
    p.quad({xa, top}, {xb, top}, {xb, bottom}, {xa, bottom}, ca, cb, cb, ca);
  }
  const float w = std::max(1.0f, 0.06f * em);
  const float label_y = bottom + tick + gap + p.ascent();
  const std::array<std::pair<float, const std::string*>, 3> ticks{
      {{x0, &lo}, {0.5f * (x0 + x1), &mid}, {x1, &hi}}};
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    const float x = ticks[k].first;
    const std::string& text = *ticks[k].second;
    p.vline(x, bottom, bottom + tick, w, p.colors().axis);
    // The end labels stay inside the bar's width; the middle one is centred.
    const float tw = p.text_width(text);
    const float left = k == 0 ? x : k == 2 ? x - tw : x - 0.5f * tw;
    p.text(text, left, label_y, p.colors().text_dim);
  }
  if (note) p.text(scale.note, x0, label_y + p.descent() + gap + p.ascent(), p.colors().text_dim);
}

void draw_legend(Painter& p, CornerLayout& layout, const FrameData& frame,
                 const RenderSettings& settings) {
  const float em = p.em(), pad = 0.6f * em;
  if (settings.color_mode == ColorMode::kHeading) {
    // The disc with the directions marked: the level ring, +x and +y at the rim, and under
    // it what the centre and the rim are, so a heading can be read off a still.
    const std::string caption = "heading", note = "centre +z, rim -z";
    const float radius = 2.2f * em, gap = 0.35f * em, tick = 0.2f * em;
    const float mark = std::max(p.text_width("x"), p.text_width("y")) + gap;
    const float width =
        std::max({2 * (radius + 1 + mark), p.text_width(caption), p.text_width(note)}) + 2 * pad;
    const float line = p.ascent() + p.descent();
    const float height = 2 * pad + line + gap + 2 * radius + 2 + 0.5f * em + 2 * line + gap;
    const Box panel = layout.place(settings.overlay.legend_corner, width, height);
    draw_panel(p, panel);
    const Point centre{0.5f * (panel.x0 + panel.x1), panel.y0 + pad + line + gap + 1 + radius};
    draw_heading_disc(p, centre, radius, settings.theme);
    const float w = std::max(1.0f, 0.06f * em);
    Rgba ring = p.colors().text;
    ring[3] = 0.55f;
    p.circle(centre, 0.5f * radius, w, ring);
    p.hline(centre.x + radius - tick, centre.x + radius + tick, centre.y, w, p.colors().text);
    p.vline(centre.x, centre.y - radius - tick, centre.y - radius + tick, w, p.colors().text);
    p.text("x", centre.x + radius + 1 + gap, centre.y + 0.5f * (p.ascent() - p.descent()),
           p.colors().text);
    p.text("y", centre.x - 0.5f * p.text_width("y"), centre.y - radius - 1 - gap - p.descent(),
           p.colors().text);
    float baseline = centre.y + radius + 1 + 0.5f * em + p.ascent();
    p.text(caption, centre.x - 0.5f * p.text_width(caption), baseline, p.colors().text);
    baseline += line + gap;
    p.text(note, centre.x - 0.5f * p.text_width(note), baseline, p.colors().text_dim);
  } else if (colors_by_quantity(settings.color_mode)) {
    draw_color_bar(p, layout, frame, settings);
  } else {
    // One colour for every agent: a swatch of it and what it stands for.
    const std::string caption = "agents";
    const float swatch = 0.8f * em;
    const float width = 2 * pad + swatch + 0.5f * em + p.text_width(caption);
    const float height = 2 * pad + p.ascent() + p.descent();
    const Box panel = layout.place(settings.overlay.legend_corner, width, height);
    draw_panel(p, panel);
    const float mid = panel.y0 + pad + 0.5f * (p.ascent() + p.descent());
    const auto& c = settings.palette_color;
    p.rounded_rect(
        {panel.x0 + pad, mid - 0.5f * swatch, panel.x0 + pad + swatch, mid + 0.5f * swatch},
        0.2f * swatch, {c[0], c[1], c[2], 1.0f});
    p.text(caption, panel.x0 + pad + swatch + 0.5f * em, panel.y0 + pad + p.ascent(),
           p.colors().text);
  }
}

}  // namespace

std::string overlay_font_path() {
  return data_directory("assets", "FLOC_ASSET_DIR", FLOC_ASSET_DIR) + "/DejaVuSansMono.ttf";
}

void draw_text_rgba(std::vector<std::uint8_t>& rgba, int width, int height, const Font& font,
                    const std::string& text, float x, float y, const std::array<float, 3>& rgb) {
  if (width <= 0 || height <= 0 ||
      rgba.size() < static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4)
    return;
  std::vector<OverlayVertex> quads;
  font.append_text(text, x, y, {rgb[0], rgb[1], rgb[2], 1}, quads);
  const int aw = font.atlas_width(), ah = font.atlas_height();
  const std::vector<std::uint8_t>& atlas = font.atlas();
  auto texel = [&](int u, int v) {
    u = std::clamp(u, 0, aw - 1);
    v = std::clamp(v, 0, ah - 1);
    return static_cast<float>(atlas[static_cast<std::size_t>(v) * static_cast<std::size_t>(aw) +
                                    static_cast<std::size_t>(u)]) /
           255.0f;
  };
  std::array<float, 3> ink{};
  for (std::size_t c = 0; c < 3; ++c) ink[c] = 255.0f * srgb_encode(rgb[c]);
  // Two triangles a glyph: its top-left corner first, its bottom-right third.
  for (std::size_t g = 0; g + 5 < quads.size(); g += 6) {
    const OverlayVertex& a = quads[g];
    const OverlayVertex& b = quads[g + 2];
    if (!(b.x > a.x) || !(b.y > a.y)) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(a.x)));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(b.x)));
    const int y0 = std::max(0, static_cast<int>(std::floor(a.y)));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(b.y)));
    for (int py = y0; py <= y1; ++py)
      for (int px = x0; px <= x1; ++px) {
        const float fx = (static_cast<float>(px) + 0.5f - a.x) / (b.x - a.x);
        const float fy = (static_cast<float>(py) + 0.5f - a.y) / (b.y - a.y);
        if (fx < 0 || fx > 1 || fy < 0 || fy > 1) continue;
        // Bilinear, as GL_LINEAR samples the atlas on the GPU path.
        const float tu = (a.u + fx * (b.u - a.u)) * static_cast<float>(aw) - 0.5f;
        const float tv = (a.v + fy * (b.v - a.v)) * static_cast<float>(ah) - 0.5f;
        const int u = static_cast<int>(std::floor(tu)), v = static_cast<int>(std::floor(tv));
        const float du = tu - static_cast<float>(u), dv = tv - static_cast<float>(v);
        const float cover = (1 - du) * (1 - dv) * texel(u, v) + du * (1 - dv) * texel(u + 1, v) +
                            (1 - du) * dv * texel(u, v + 1) + du * dv * texel(u + 1, v + 1);
        if (cover <= 0) continue;
        std::uint8_t* p = &rgba[(static_cast<std::size_t>(py) * static_cast<std::size_t>(width) +
                                 static_cast<std::size_t>(px)) *
                                4];
        for (std::size_t c = 0; c < 3; ++c)
          p[c] = static_cast<std::uint8_t>(
              std::lround(static_cast<float>(p[c]) + cover * (ink[c] - static_cast<float>(p[c]))));
      }
  }
}

bool overlay_shown(const OverlaySettings& s, double frame_time) {
  return s.plot || s.text || s.legend ||
         std::any_of(s.labels.begin(), s.labels.end(), [&](const OverlayLabel& l) {
           return l.from <= frame_time && frame_time < l.to;
         });
}

namespace {

// build_overlay's work; `panels` gets the corner boxes it placed.
std::vector<OverlayVertex> lay_out(const FrameData& frame, const RenderSettings& settings,
                                   const Font& font, const Camera* camera,
                                   std::vector<std::array<float, 4>>* panels) {
  std::vector<OverlayVertex> out;
  const OverlaySettings& s = settings.overlay;
  if (settings.width <= 0 || settings.height <= 0 || !overlay_shown(s, frame.time)) return out;
  out.reserve(16384);
  const auto width = static_cast<float>(settings.width);
  const auto height = static_cast<float>(settings.height);
  // Sizes follow the frame height (a 1080-line frame is the reference), so small and large
  // frames look alike; lines keep at least a pixel.
  const float unit = height / 1080.0f;
  const FrameColors colors = frame_colors(settings);
  Painter painter(font, overlay_font_size(settings), colors, out);
  CornerLayout layout(width, height, 0.022f * height);
  if (s.plot) draw_plot(painter, layout, frame, settings, unit);
  if (s.text) draw_text_block(painter, layout, frame, settings);
  if (s.legend) draw_legend(painter, layout, frame, settings);
  for (const OverlayLabel& label : s.labels)
    if (label.from <= frame.time && frame.time < label.to)
      draw_label(painter, layout, frame, settings, label, camera);
  if (panels) *panels = layout.placed();
  // Panels too large for a tiny frame are squeezed rather than drawn off it.
  for (auto& v : out) {
    v.x = std::clamp(v.x, 0.0f, width);
    v.y = std::clamp(v.y, 0.0f, height);
  }
  return out;
}

}  // namespace

std::vector<OverlayVertex> build_overlay(const FrameData& frame, const RenderSettings& settings,
                                         const Font& font, const Camera* camera) {
  return lay_out(frame, settings, font, camera, nullptr);
}

std::vector<std::array<float, 4>> overlay_panels(const FrameData& frame,
                                                 const RenderSettings& settings, const Font& font) {
  std::vector<std::array<float, 4>> panels;
  lay_out(frame, settings, font, nullptr, &panels);
  return panels;
}

Camera fit_clear_of(const Camera& camera, double box,
                    const std::vector<std::array<float, 4>>& panels) {
  const auto w = static_cast<float>(camera.width), h = static_cast<float>(camera.height);
  // The cube's outline on the frame (pixels, top-left origin); corners behind the eye make
  // no outline to fit.
  float x0 = w, y0 = h, x1 = 0, y1 = 0;
  for (int c = 0; c < 8; ++c) {
    const auto L = static_cast<float>(box);
    const glm::vec3 p =
        camera.to_pixels(glm::vec3((c & 1) ? L : 0.0f, (c & 2) ? L : 0.0f, (c & 4) ? L : 0.0f));
    if (!(p.z > 0) || !std::isfinite(p.x) || !std::isfinite(p.y)) return camera;
    x0 = std::min(x0, p.x), x1 = std::max(x1, p.x), y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
  }
  const float margin = 0.02f * h;
  auto meets = [&](const std::array<float, 4>& b, float ax0, float ay0, float ax1, float ay1) {
    return b[0] - margin < ax1 && ax0 < b[2] + margin && b[1] - margin < ay1 && ay0 < b[3] + margin;
  };
  if (std::none_of(panels.begin(), panels.end(),
                   [&](const auto& b) { return meets(b, x0, y0, x1, y1); }))
    return camera;
  // The clear areas: between the panels on the left and those on the right (full height),
  // and between those at the top and those at the bottom (full width).
  float left = 0, right = w, top = 0, bottom = h;
  for (const auto& b : panels) {
    if (0.5f * (b[0] + b[2]) < 0.5f * w)
      left = std::max(left, b[2]);
    else
      right = std::min(right, b[0]);
    if (0.5f * (b[1] + b[3]) < 0.5f * h)
      top = std::max(top, b[3]);
    else
      bottom = std::min(bottom, b[1]);
  }
  const std::array<std::array<float, 4>, 2> areas{
      {{left + margin, margin, right - margin, h - margin},
       {margin, top + margin, w - margin, bottom - margin}}};
  const float bw = std::max(x1 - x0, 1.0f), bh = std::max(y1 - y0, 1.0f);
  float best = 0;
  std::array<float, 4> area{};
  for (const auto& a : areas) {
    const float s = std::min({1.0f, (a[2] - a[0]) / bw, (a[3] - a[1]) / bh});
    if (s > best) best = s, area = a;
  }
  if (!(best > 0.05f)) return camera;  // no room: leave the view as it is
  // Scale about the outline's centre, then move it as little as the area allows.
  const float cx = 0.5f * (x0 + x1), cy = 0.5f * (y0 + y1);
  const float hw = 0.5f * best * bw, hh = 0.5f * best * bh;
  const float nx = std::clamp(cx, area[0] + hw, area[2] - hw);
  const float ny = std::clamp(cy, area[1] + hh, area[3] - hh);
  // In clip space: x_pixel' = nx + s (x_pixel - cx), the same for y (pixel y runs down,
  // normalised device y up).
  glm::mat4 move(1.0f);
  move[0][0] = best;
  move[1][1] = best;
  move[3][0] = best - 1 + 2 * (nx - best * cx) / w;
  move[3][1] = 1 - best - 2 * (ny - best * cy) / h;
  Camera fitted = camera;
  fitted.projection = move * camera.projection;
  return fitted;
}

}  // namespace floc
