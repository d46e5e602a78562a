#include "plot/figure.h"

#include <cairo-ft.h>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>

#include "plot/ticks.h"

namespace floc {

namespace {

constexpr double kTickFont = 8.5, kLabelFont = 10, kTitleFont = 10.5;  // pt
constexpr Rgb kInk{0.12f, 0.12f, 0.12f}, kGrid{0.88f, 0.88f, 0.88f}, kDim{0.35f, 0.35f, 0.35f};

// The font, loaded once per path through FreeType and kept (Cairo caches faces).
cairo_font_face_t* font_face(const std::string& path) {
  static std::mutex mutex;
  static FT_Library library = nullptr;
  static std::string loaded;
  static cairo_font_face_t* face = nullptr;
  const std::lock_guard<std::mutex> lock(mutex);
  if (face && loaded == path) return face;
  if (!library && FT_Init_FreeType(&library) != 0)
    throw FigureError("cannot start FreeType for the figure's font");
  FT_Face ft = nullptr;
  if (FT_New_Face(library, path.c_str(), 0, &ft) != 0)
    throw FigureError("cannot read the figure's font '" + path + "' (a TrueType file)");
  cairo_font_face_t* created = cairo_ft_font_face_create_for_ft_face(ft, 0);
  static const cairo_user_data_key_t key{};
  cairo_font_face_set_user_data(created, &key, ft,
                                [](void* f) { FT_Done_Face(static_cast<FT_Face>(f)); });
  if (face) cairo_font_face_destroy(face);
  face = created;
  loaded = path;
  return face;
}

Rgb mix(const Rgb& a, const Rgb& b, double f) {
  return {static_cast<float>(a[0] + (b[0] - a[0]) * f),
          static_cast<float>(a[1] + (b[1] - a[1]) * f),
          static_cast<float>(a[2] + (b[2] - a[2]) * f)};
}

// f in [0, 1] along control points spaced evenly.
Rgb ramp(const std::vector<Rgb>& stops, double f) {
  f = std::clamp(std::isfinite(f) ? f : 0.0, 0.0, 1.0) * static_cast<double>(stops.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(f), stops.size() - 2);
  return mix(stops[i], stops[i + 1], f - static_cast<double>(i));
}

const std::vector<Rgb> kViridis{
    {0.267f, 0.005f, 0.329f}, {0.283f, 0.141f, 0.458f}, {0.254f, 0.265f, 0.530f},
    {0.207f, 0.372f, 0.553f}, {0.164f, 0.471f, 0.558f}, {0.128f, 0.567f, 0.551f},
    {0.135f, 0.659f, 0.518f}, {0.267f, 0.749f, 0.441f}, {0.478f, 0.821f, 0.318f},
    {0.741f, 0.873f, 0.150f}, {0.993f, 0.906f, 0.144f}};
const std::vector<Rgb> kRedBlue{{0.020f, 0.188f, 0.380f},
                                {0.263f, 0.576f, 0.765f},
                                {0.969f, 0.969f, 0.969f},
                                {0.839f, 0.376f, 0.302f},
                                {0.404f, 0.000f, 0.122f}};

class Painter {
 public:
  /// With `svg_text`, text is written there as SVG <text> elements (kept as text, not
  /// drawn as glyph outlines) instead of being drawn.
  Painter(cairo_t* cr, const std::string& font, std::string* svg_text = nullptr)
      : cr_(cr), svg_text_(svg_text) {
    cairo_set_font_face(cr_, font_face(font));
  }
  void color(const Rgb& c, double alpha = 1) {
    cairo_set_source_rgba(cr_, c[0], c[1], c[2], alpha);
  }
  // Text may carry subscripts as "t_{d}": set smaller and lower, as a symbol is printed.
  struct Run {
    std::string text;
    bool sub;
  };
  static std::vector<Run> runs(const std::string& s) {
    std::vector<Run> out;
    std::size_t at = 0;
    while (at < s.size()) {
      const std::size_t open = s.find("_{", at);
      const std::size_t close = open == std::string::npos ? open : s.find('}', open + 2);
      if (close == std::string::npos) {
        out.push_back({s.substr(at), false});
        break;
      }
      if (open > at) out.push_back({s.substr(at, open - at), false});
      out.push_back({s.substr(open + 2, close - open - 2), true});
      at = close + 1;
    }
    return out;
  }
  static constexpr double kSubScale = 0.72, kSubDrop = 0.22;
  double width(const std::string& s, double size) {
    double w = 0;
    for (const Run& r : runs(s)) {
      cairo_set_font_size(cr_, r.sub ? kSubScale * size : size);
      cairo_text_extents_t e;
      cairo_text_extents(cr_, r.text.c_str(), &e);
      w += e.x_advance;
    }
    return w;
  }
  double ascent(double size) {
    cairo_set_font_size(cr_, size);
    cairo_font_extents_t e;
    cairo_font_extents(cr_, &e);
    return e.ascent * 0.78;  // cap height, near enough, for centring digits
  }
  // Text with its anchor at (x, y): ax 0 left, 0.5 centre, 1 right; ay 0 baseline,
  // 0.5 centred on the digits' height.
  void text(const std::string& s, double x, double y, double size, double ax, double ay,
            const Rgb& c = kInk, double angle = 0) {
    if (svg_text_) {
      svg(s, x, y, size, ax, ay, c, angle);
      return;
    }
    cairo_save(cr_);
    cairo_set_font_size(cr_, size);
    const double w = width(s, size), h = ascent(size);
    cairo_translate(cr_, x, y);
    cairo_rotate(cr_, angle);
    color(c);
    double at = -ax * w;
    for (const Run& r : runs(s)) {
      cairo_set_font_size(cr_, r.sub ? kSubScale * size : size);
      cairo_move_to(cr_, at, ay * h + (r.sub ? kSubDrop * size : 0));
      cairo_show_text(cr_, r.text.c_str());
      at += width(r.text, r.sub ? kSubScale * size : size);
    }
    cairo_restore(cr_);
  }
  void line(double x0, double y0, double x1, double y1, double w, const Rgb& c) {
    cairo_move_to(cr_, x0, y0);
    cairo_line_to(cr_, x1, y1);
    cairo_set_line_width(cr_, w);
    color(c);
    cairo_stroke(cr_);
  }
  cairo_t* cr() { return cr_; }

 private:
  // One <text>: anchored by the viewer (text-anchor, so another sans font still lines up),
  // subscripts as smaller, lowered <tspan>s.
  void svg(const std::string& s, double x, double y, double size, double ax, double ay,
           const Rgb& c, double angle) {
    auto escaped = [](const std::string& t) {
      std::string out;
      for (const char ch : t) {
        if (ch == '&')
          out += "&amp;";
        else if (ch == '<')
          out += "&lt;";
        else if (ch == '>')
          out += "&gt;";
        else if (ch == '"')
          out += "&quot;";
        else
          out += ch;
      }
      return out;
    };
    char head[512];
    std::snprintf(head, sizeof head,
                  "<text transform=\"translate(%.3f %.3f) rotate(%.3f)\" x=\"0\" y=\"%.3f\" "
                  "font-family=\"DejaVu Sans, sans-serif\" font-size=\"%.3f\" "
                  "fill=\"rgb(%d,%d,%d)\" text-anchor=\"%s\">",
                  x, y, angle * 180 / M_PI, ay * ascent(size), size,
                  static_cast<int>(std::lround(255 * c[0])),
                  static_cast<int>(std::lround(255 * c[1])),
                  static_cast<int>(std::lround(255 * c[2])),
                  ax < 0.25   ? "start"
                  : ax > 0.75 ? "end"
                              : "middle");
    *svg_text_ += head;
    for (const Run& r : runs(s)) {
      if (!r.sub) {
        *svg_text_ += "<tspan>" + escaped(r.text) + "</tspan>";
        continue;
      }
      char sub[160];
      const double drop = kSubDrop * size;
      std::snprintf(sub, sizeof sub, "<tspan font-size=\"%.3f\" dy=\"%.3f\">", kSubScale * size,
                    drop);
      *svg_text_ += sub + escaped(r.text) + "</tspan>";
      std::snprintf(sub, sizeof sub, "<tspan dy=\"%.3f\"></tspan>", -drop);
      *svg_text_ += sub;
    }
    *svg_text_ += "</text>\n";
  }

  cairo_t* cr_;
  std::string* svg_text_;
};

struct Area {
  double x0, y0, x1, y1;
  double w() const { return x1 - x0; }
  double h() const { return y1 - y0; }
};

// The data range of one axis: the spec's where given, else the data's (padded on a value
// axis), made valid for its scale.
AxisScale resolve_axis(const PlotAxisSpec& spec, const PlotPanel& panel, bool is_x) {
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  auto take = [&](double v) {
    if (!std::isfinite(v) || (spec.log && v <= 0)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  };
  for (const PlotSeries& s : panel.series)
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (is_x) {
        take(s.x[i]);
      } else {
        const double e = i < s.spread.size() ? s.spread[i] : 0;
        take(s.y[i] - e);
        take(s.y[i] + e);
      }
    }
  if (panel.heat) {
    const auto& edges = is_x ? panel.heat->x_edges : panel.heat->y_edges;
    for (double v : edges) take(v);
  }
  if (!(lo <= hi)) lo = spec.log ? 1 : 0, hi = spec.log ? 10 : 1;
  if (!is_x && !panel.heat) {
    // A value axis keeps its extreme points off the frame: 4% of its length either side.
    if (!spec.log) {
      const double pad = 0.04 * (hi - lo);
      lo -= pad;
      hi += pad;
    } else if (hi > lo) {
      const double pad = std::pow(hi / lo, 0.04);
      lo /= pad;
      hi *= pad;
    }
  }
  if (std::isfinite(spec.lo)) lo = spec.lo;
  if (std::isfinite(spec.hi)) hi = spec.hi;
  if (!(hi > lo)) hi = spec.log ? lo * 10 : lo + 1;
  return AxisScale{spec.log, lo, hi};
}

void heat_range(const PlotHeatMap& h, double& lo, double& hi) {
  lo = HUGE_VAL;
  hi = -HUGE_VAL;
  for (double v : h.values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(lo <= hi)) lo = 0, hi = 1;
  if (h.diverging) {  // zero inside the range, each side to its own extreme
    lo = std::min(lo, 0.0);
    hi = std::max(hi, 0.0);
  }
  if (std::isfinite(h.lo)) lo = h.lo;
  if (std::isfinite(h.hi)) hi = h.hi;
  if (!(hi > lo)) hi = lo + 1;
}

// Where a value sits on the colour scale (0..1). A diverging scale spanning zero puts 0 at
// the middle and scales each side to its own extreme, so Delta I ~ -1e-4 shows as blue
// beside +0.17 red instead of vanishing into the white of a symmetric +-0.17 scale.
double heat_fraction(const PlotHeatMap& h, double v, double lo, double hi) {
  if (!h.diverging) return (v - lo) / (hi - lo);
  if (v < 0) return lo < 0 ? 0.5 * (1 - v / lo) : 0.5;
  return hi > 0 ? 0.5 + 0.5 * v / hi : 0.5;
}

// The value at a fraction of the colour scale (heat_fraction's inverse).
double heat_value(const PlotHeatMap& h, double f, double lo, double hi) {
  if (h.diverging)
    return f < 0.5 ? std::min(lo, 0.0) * (1 - 2 * f) : std::max(hi, 0.0) * (2 * f - 1);
  return lo + f * (hi - lo);
}

// The colour bar's ticks: for a diverging scale each side's own, 0 between.
std::vector<Tick> heat_ticks(const PlotHeatMap& h, double lo, double hi) {
  if (!h.diverging) return linear_ticks(lo, hi, 5);
  std::vector<Tick> ticks = lo < 0 ? linear_ticks(lo, 0, 2) : std::vector<Tick>{{0.0, "0"}};
  if (hi > 0)
    for (const Tick& t : linear_ticks(0, hi, 2))
      if (t.value > 0) ticks.push_back(t);
  return ticks;
}

Rgb heat_color(const PlotHeatMap& h, double v, double lo, double hi) {
  return ramp(h.diverging ? kRedBlue : kViridis, std::clamp(heat_fraction(h, v, lo, hi), 0.0, 1.0));
}

// Contour segments at `level` through the cell centres (marching squares, linear between
// centres).
void draw_contours(Painter& p, const PlotHeatMap& h, const std::function<double(double)>& X,
                   const std::function<double(double)>& Y, double w) {
  const std::size_t nx = h.x_edges.size() - 1, ny = h.y_edges.size() - 1;
  auto cx = [&](std::size_t i) { return 0.5 * (h.x_edges[i] + h.x_edges[i + 1]); };
  auto cy = [&](std::size_t j) { return 0.5 * (h.y_edges[j] + h.y_edges[j + 1]); };
  cairo_t* cr = p.cr();
  for (std::size_t c = 0; c < h.contours.size(); ++c) {
    const double level = h.contours[c];
    for (std::size_t j = 0; j + 1 < ny; ++j)
      for (std::size_t i = 0; i + 1 < nx; ++i) {
        const double v[4] = {h.values[j * nx + i], h.values[j * nx + i + 1],
                             h.values[(j + 1) * nx + i + 1], h.values[(j + 1) * nx + i]};
        const double px[4] = {cx(i), cx(i + 1), cx(i + 1), cx(i)};
        const double py[4] = {cy(j), cy(j), cy(j + 1), cy(j + 1)};
        if (!std::isfinite(v[0] + v[1] + v[2] + v[3])) continue;
        std::vector<std::pair<double, double>> hits;
        for (int e = 0; e < 4; ++e) {
          const int f = (e + 1) % 4;
          if ((v[e] < level) != (v[f] < level)) {
            const double t = (level - v[e]) / (v[f] - v[e]);
            hits.emplace_back(X(px[e] + t * (px[f] - px[e])), Y(py[e] + t * (py[f] - py[e])));
          }
        }
        for (std::size_t k = 0; k + 1 < hits.size(); k += 2) {
          cairo_move_to(cr, hits[k].first, hits[k].second);
          cairo_line_to(cr, hits[k + 1].first, hits[k + 1].second);
        }
      }
    cairo_set_line_width(cr, w);
    p.color(kInk);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
    const double dash[2] = {2.5 * w, 2.5 * w};  // the first level solid, the others dashed
    cairo_set_dash(cr, dash, c > 0 ? 2 : 0, 0);
    cairo_stroke(cr);
    cairo_set_dash(cr, dash, 0, 0);
  }
}

// A tick label "1e-3" or "2e5" as it is printed: "10⁻³", "2×10⁵" (superscript digits, which
// the figure font has); other labels as they are.
std::string printed_label(const std::string& label) {
  const std::size_t e = label.find('e');
  if (e == std::string::npos || e == 0 || e + 1 >= label.size()) return label;
  static const char* const kDigits[] = {"\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
                                        "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string power;
  for (std::size_t i = e + 1; i < label.size(); ++i) {
    const char c = label[i];
    if (c == '-' && i == e + 1) {
      power += "\u207b";
    } else if (c >= '0' && c <= '9') {
      power += kDigits[c - '0'];
    } else {
      return label;
    }
  }
  const std::string mantissa = label.substr(0, e);
  return (mantissa == "1" ? "" : mantissa == "-1" ? "-" : mantissa + "\u00d7") + "10" + power;
}

std::vector<Tick> printed(std::vector<Tick> ticks) {
  for (Tick& t : ticks) t.label = printed_label(t.label);
  return ticks;
}

// Draws a panel in `box` (its whole room: labels inside it); returns its plot area.
Area draw_panel(Painter& p, const PlotPanel& panel, Area box, double scale, FigureLayout* out) {
  cairo_t* cr = p.cr();
  const double tick_font = kTickFont * scale, label_font = kLabelFont * scale;
  const double em = tick_font, tick = 0.35 * em, gap = 0.35 * em;
  const AxisScale xs = resolve_axis(panel.x, panel, true), ys = resolve_axis(panel.y, panel, false);
  // Room for the y tick labels: measured on the widest label of a first layout.
  const auto y_ticks_guess = ys.log ? log_ticks(ys.lo, ys.hi, 6) : linear_ticks(ys.lo, ys.hi, 5);
  double y_label_w = 0;
  for (const Tick& t : y_ticks_guess)
    y_label_w = std::max(y_label_w, p.width(printed_label(t.label), tick_font));
  const bool colorbar = panel.heat.has_value();
  double bar_room = 0;
  double heat_lo = 0, heat_hi = 1;
  std::vector<Tick> bar_ticks;
  if (colorbar) {
    heat_range(*panel.heat, heat_lo, heat_hi);
    bar_ticks = printed(heat_ticks(*panel.heat, heat_lo, heat_hi));
    double w = 0;
    for (const Tick& t : bar_ticks) w = std::max(w, p.width(t.label, tick_font));
    bar_room = gap * 3 + 0.9 * em + tick + gap + w + (panel.heat->label.empty() ? 0 : 2.2 * em);
  }
  const double title_room = panel.title.empty() ? 0.6 * em : 2.3 * em;
  Area a{
      box.x0 + 0.4 * em + (panel.y.label.empty() ? 0 : 1.7 * label_font) + y_label_w + gap + tick,
      box.y0 + title_room,
      box.x1 - (colorbar ? 0.9 * em : 0.5 * p.width("1e-3", tick_font) + 0.6 * em) - bar_room,
      box.y1 - 0.4 * em - tick - gap - 1.2 * tick_font -
          (panel.x.label.empty() ? 0 : 1.6 * label_font)};
  if (a.w() < 4 * em || a.h() < 3 * em) throw FigureError("the figure is too small for its labels");
  auto X = [&](double v) { return a.x0 + xs.fraction(v) * a.w(); };
  auto Y = [&](double v) { return a.y1 - ys.fraction(v) * a.h(); };

  cairo_save(cr);
  cairo_rectangle(cr, box.x0, box.y0, box.w(), box.h());
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_fill(cr);
  cairo_restore(cr);

  const std::vector<Tick> x_ticks = printed(fitted_ticks(
      xs, a.w(), em, [&](const std::string& s) { return p.width(printed_label(s), tick_font); }));
  const std::vector<Tick> y_ticks = printed(fitted_ticks(
      ys, a.h(), em, [&](const std::string&) { return 1.2 * tick_font; }, 8));

  // Heat map cells, then grid lines over them only where there is no heat map.
  cairo_save(cr);
  cairo_rectangle(cr, a.x0, a.y0, a.w(), a.h());
  cairo_clip(cr);
  if (panel.heat) {
    const PlotHeatMap& h = *panel.heat;
    const std::size_t nx = h.x_edges.size() - 1, ny = h.y_edges.size() - 1;
    // Without antialiasing, and each cell reaching one device pixel into its right and upper
    // neighbours (drawn after it, over it): an edge on a pixel's centre would otherwise be
    // left to neither cell, a white seam.
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
    double px = 1, py = 1;
    cairo_device_to_user_distance(cr, &px, &py);
    px = std::abs(px);
    py = std::abs(py);
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const double v = h.values[j * nx + i];
        if (!std::isfinite(v)) continue;
        // Only into a neighbour that is drawn (an empty cell stays empty).
        const bool right = i + 1 < nx && std::isfinite(h.values[j * nx + i + 1]);
        const bool up = j + 1 < ny && std::isfinite(h.values[(j + 1) * nx + i]);
        const double x0 = X(h.x_edges[i]), x1 = X(h.x_edges[i + 1]) + (right ? px : 0);
        const double y0 = Y(h.y_edges[j + 1]) - (up ? py : 0), y1 = Y(h.y_edges[j]);
        cairo_rectangle(cr, x0, y0, x1 - x0, y1 - y0);
        p.color(heat_color(h, v, heat_lo, heat_hi));
        cairo_fill(cr);
      }
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
    draw_contours(p, h, X, Y, 1.4 * scale);
  } else {
    for (const Tick& t : x_ticks)
      if (!t.label.empty()) p.line(X(t.value), a.y0, X(t.value), a.y1, 0.5 * scale, kGrid);
    for (const Tick& t : y_ticks)
      if (!t.label.empty()) p.line(a.x0, Y(t.value), a.x1, Y(t.value), 0.5 * scale, kGrid);
  }

  // Series: bands first, then lines, then markers.
  for (const PlotSeries& s : panel.series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    auto ok = [&](std::size_t i) {
      return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!xs.log || s.x[i] > 0) &&
             (!ys.log || s.y[i] > 0);
    };
    if (s.line && !s.markers && s.spread.size() >= n && n > 1) {
      bool open = false;
      for (std::size_t i = 0; i < n; ++i)
        if (ok(i)) {
          open ? cairo_line_to(cr, X(s.x[i]), Y(s.y[i] + s.spread[i]))
               : cairo_move_to(cr, X(s.x[i]), Y(s.y[i] + s.spread[i]));
          open = true;
        }
      for (std::size_t i = n; i-- > 0;)
        if (ok(i)) cairo_line_to(cr, X(s.x[i]), Y(s.y[i] - s.spread[i]));
      cairo_close_path(cr);
      p.color(s.color, 0.18 * s.alpha);
      cairo_fill(cr);
    }
    if (s.line) {
      bool open = false;
      for (std::size_t i = 0; i < n; ++i) {
        if (!ok(i)) {
          open = false;
          continue;
        }
        open ? cairo_line_to(cr, X(s.x[i]), Y(s.y[i])) : cairo_move_to(cr, X(s.x[i]), Y(s.y[i]));
        open = true;
      }
      cairo_set_line_width(cr, s.width * scale);
      cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
      cairo_set_line_cap(cr, s.dashed ? CAIRO_LINE_CAP_BUTT : CAIRO_LINE_CAP_ROUND);
      const double dash[2] = {4.0 * scale, 2.5 * scale};
      cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
      p.color(s.color, s.alpha);
      cairo_stroke(cr);
      cairo_set_dash(cr, dash, 0, 0);
    }
    if (s.markers)
      for (std::size_t i = 0; i < n; ++i) {
        if (!ok(i)) continue;
        const double x = X(s.x[i]), y = Y(s.y[i]);
        if (i < s.spread.size() && s.spread[i] > 0) {
          const double top = Y(s.y[i] + s.spread[i]), bottom = Y(s.y[i] - s.spread[i]);
          p.line(x, top, x, bottom, 0.8 * scale, s.color);
          p.line(x - 2 * scale, top, x + 2 * scale, top, 0.8 * scale, s.color);
          p.line(x - 2 * scale, bottom, x + 2 * scale, bottom, 0.8 * scale, s.color);
        }
        cairo_new_sub_path(cr);
        cairo_arc(cr, x, y, 2.6 * scale, 0, 2 * M_PI);
        p.color(s.color, s.alpha);
        cairo_fill_preserve(cr);
        cairo_set_source_rgb(cr, 1, 1, 1);
        cairo_set_line_width(cr, 0.6 * scale);
        cairo_stroke(cr);
      }
  }
  cairo_restore(cr);

  // Frame, ticks and labels.
  cairo_rectangle(cr, a.x0, a.y0, a.w(), a.h());
  cairo_set_line_width(cr, 0.8 * scale);
  p.color(kInk);
  cairo_stroke(cr);
  for (const Tick& t : x_ticks) {
    const double x = X(t.value);
    if (x < a.x0 - 0.01 || x > a.x1 + 0.01) continue;
    const bool major = !t.label.empty();
    p.line(x, a.y1, x, a.y1 + (major ? tick : 0.6 * tick), 0.7 * scale, kInk);
    if (major) p.text(t.label, x, a.y1 + tick + gap + p.ascent(tick_font), tick_font, 0.5, 0, kDim);
  }
  for (const Tick& t : y_ticks) {
    const double y = Y(t.value);
    if (y < a.y0 - 0.01 || y > a.y1 + 0.01) continue;
    const bool major = !t.label.empty();
    p.line(a.x0 - (major ? tick : 0.6 * tick), y, a.x0, y, 0.7 * scale, kInk);
    if (major) p.text(t.label, a.x0 - tick - gap, y, tick_font, 1, 0.5, kDim);
  }
  if (!panel.x.label.empty())
    p.text(panel.x.label, 0.5 * (a.x0 + a.x1),
           a.y1 + tick + gap + 1.2 * tick_font + 1.25 * label_font, label_font, 0.5, 0);
  if (!panel.y.label.empty())
    p.text(panel.y.label, a.x0 - tick - gap - y_label_w - 0.9 * label_font, 0.5 * (a.y0 + a.y1),
           label_font, 0.5, 0, kInk, -M_PI / 2);
  if (!panel.title.empty())
    p.text(panel.title, 0.5 * (a.x0 + a.x1), box.y0 + 1.5 * em, kTitleFont * scale, 0.5, 0);

  // Colour bar.
  if (colorbar) {
    const PlotHeatMap& h = *panel.heat;
    const double bx0 = a.x1 + 3 * gap, bx1 = bx0 + 0.9 * em;
    const int steps = 128;
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_NONE);
    for (int k = 0; k < steps; ++k) {
      const double f0 = static_cast<double>(k) / steps, f1 = static_cast<double>(k + 1) / steps;
      cairo_rectangle(cr, bx0, a.y1 - f1 * a.h(), bx1 - bx0, (f1 - f0) * a.h() + 0.5);
      p.color(heat_color(h, heat_value(h, (f0 + f1) / 2, heat_lo, heat_hi), heat_lo, heat_hi));
      cairo_fill(cr);
    }
    cairo_set_antialias(cr, CAIRO_ANTIALIAS_DEFAULT);
    cairo_rectangle(cr, bx0, a.y0, bx1 - bx0, a.h());
    cairo_set_line_width(cr, 0.6 * scale);
    p.color(kInk);
    cairo_stroke(cr);
    double widest = 0;
    for (const Tick& t : bar_ticks) {
      const double y = a.y1 - heat_fraction(h, t.value, heat_lo, heat_hi) * a.h();
      if (y < a.y0 - 0.01 || y > a.y1 + 0.01) continue;
      p.line(bx1, y, bx1 + tick, y, 0.7 * scale, kInk);
      p.text(t.label, bx1 + tick + gap, y, tick_font, 0, 0.5, kDim);
      widest = std::max(widest, p.width(t.label, tick_font));
    }
    for (double level : h.contours) {  // the contour levels marked on the bar
      const double y = a.y1 - heat_fraction(h, level, heat_lo, heat_hi) * a.h();
      if (y >= a.y0 && y <= a.y1) p.line(bx0, y, bx1, y, 1.4 * scale, kInk);
    }
    if (!h.label.empty())
      p.text(h.label, bx1 + tick + gap + widest + 1.1 * label_font, 0.5 * (a.y0 + a.y1), label_font,
             0.5, 0, kInk, -M_PI / 2);
  }

  // Legend.
  std::vector<const PlotSeries*> entries;
  for (const PlotSeries& s : panel.series)
    if (!s.label.empty()) entries.push_back(&s);
  if (panel.legend && !entries.empty()) {
    double w = 0;
    for (const PlotSeries* s : entries) w = std::max(w, p.width(s->label, tick_font));
    const double row = 1.35 * tick_font, swatch = 1.8 * em;
    const double lw = 0.6 * em + swatch + gap + w + 0.6 * em;
    const double lh = 0.4 * em + row * static_cast<double>(entries.size()) + 0.3 * em;
    using C = PlotPanel::Corner;
    auto box_at = [&](C corner) {
      const bool left_corner = corner == C::kTopLeft || corner == C::kBottomLeft;
      const bool top = corner == C::kTopLeft || corner == C::kTopRight;
      const bool left = left_corner || corner == C::kMiddleLeft;
      const double x = left ? a.x0 + 0.6 * em : a.x1 - 0.6 * em - lw;
      const double y = corner == C::kMiddleLeft ? 0.5 * (a.y0 + a.y1 - lh)
                       : top                    ? a.y0 + 0.6 * em
                                                : a.y1 - 0.6 * em - lh;
      return std::array<double, 2>{x, y};
    };
    C corner = panel.legend_corner;
    if (corner == C::kBest) {
      // The corner covering the least of the series: their points, and their lines sampled
      // every 2 px between points (a line of few points can cross a corner none lies in);
      // the left edge's middle too, for two curves that run along the top and the bottom.
      // Ties: the first in this order.
      std::size_t fewest = SIZE_MAX;
      const double step = 2 * scale;
      for (const C c :
           {C::kTopRight, C::kTopLeft, C::kBottomRight, C::kBottomLeft, C::kMiddleLeft}) {
        const std::array<double, 2> at = box_at(c);  // not a structured binding: a lambda uses it
        const double bx = at[0], by = at[1];
        auto inside = [&](double px, double py) {
          return px >= bx && px <= bx + lw && py >= by && py <= by + lh;
        };
        std::size_t covered = 0;
        for (const PlotSeries& s : panel.series) {
          bool have_last = false;
          double lx0 = 0, ly0 = 0;
          for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            const double px = X(s.x[i]), py = Y(s.y[i]);
            if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(px) ||
                !std::isfinite(py)) {
              have_last = false;
              continue;
            }
            covered += inside(px, py);
            if (s.line && have_last) {
              const double length = std::hypot(px - lx0, py - ly0);
              const int samples = static_cast<int>(std::min(1000.0, length / step));
              for (int k = 1; k < samples; ++k) {
                const double t = static_cast<double>(k) / samples;
                covered += inside(lx0 + t * (px - lx0), ly0 + t * (py - ly0));
              }
            }
            have_last = true;
            lx0 = px;
            ly0 = py;
          }
        }
        if (covered < fewest) fewest = covered, corner = c;
      }
    }
    const auto [lx, ly] = box_at(corner);
    cairo_rectangle(cr, lx, ly, lw, lh);
    cairo_set_source_rgba(cr, 1, 1, 1, 0.88);
    cairo_fill_preserve(cr);
    cairo_set_line_width(cr, 0.5 * scale);
    p.color(kGrid);
    cairo_stroke(cr);
    for (std::size_t k = 0; k < entries.size(); ++k) {
      const PlotSeries& s = *entries[k];
      const double y = ly + 0.4 * em + row * (static_cast<double>(k) + 0.5);
      const double sx = lx + 0.6 * em;
      if (s.line) {
        const double dash[2] = {4.0 * scale, 2.5 * scale};
        cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
        p.line(sx, y, sx + swatch, y, std::max(1.2, s.width) * scale, s.color);
        cairo_set_dash(cr, dash, 0, 0);
      }
      if (s.markers) {
        cairo_new_sub_path(cr);
        cairo_arc(cr, sx + swatch / 2, y, 2.6 * scale, 0, 2 * M_PI);
        p.color(s.color);
        cairo_fill(cr);
      }
      p.text(s.label, sx + swatch + gap, y, tick_font, 0, 0.5);
    }
  }
  if (out) {
    *out = {a.x0, a.y0, a.x1, a.y1, xs.lo, xs.hi, ys.lo, ys.hi, xs.log, ys.log};
  }
  return a;
}

void draw(cairo_t* cr, const Figure& f, double scale, FigureLayout* layout,
          std::string* svg_text = nullptr) {
  Painter p(cr, f.font_path, svg_text);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const Area all{0, 0, f.width * scale, f.height * scale};
  const Area a = draw_panel(p, f.main, all, scale, layout);
  if (f.inset) {
    const auto& b = f.inset_box;
    const Area box{a.x0 + b[0] * a.w(), a.y0 + b[1] * a.h(), a.x0 + (b[0] + b[2]) * a.w(),
                   a.y0 + (b[1] + b[3]) * a.h()};
    draw_panel(p, *f.inset, box, scale * 0.85, nullptr);
    cairo_rectangle(cr, box.x0, box.y0, box.w(), box.h());
    cairo_set_line_width(cr, 0.5 * scale);
    cairo_set_source_rgb(cr, 0.7, 0.7, 0.7);
    cairo_stroke(cr);
  }
}

void check(cairo_status_t status, const std::string& what) {
  if (status != CAIRO_STATUS_SUCCESS)
    throw FigureError(what + ": " + cairo_status_to_string(status));
}

void validate(const Figure& f) {
  if (!(f.width >= 100 && f.height >= 80 && f.width <= 5000 && f.height <= 5000))
    throw FigureError("figure size must be 100..5000 x 80..5000 pt");
  auto panel_ok = [](const PlotPanel& p) {
    if (p.heat) {
      const auto& h = *p.heat;
      if (h.x_edges.size() < 2 || h.y_edges.size() < 2 ||
          h.values.size() != (h.x_edges.size() - 1) * (h.y_edges.size() - 1))
        throw FigureError("heat map: values must be (x edges - 1) x (y edges - 1)");
    }
  };
  panel_ok(f.main);
  if (f.inset) panel_ok(*f.inset);
}

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

std::string figure_png(const Figure& f, FigureLayout* layout) {
  validate(f);
  const int w = static_cast<int>(std::lround(f.width * f.png_scale));
  const int h = static_cast<int>(std::lround(f.height * f.png_scale));
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h), cairo_surface_destroy);
  check(cairo_surface_status(surface.get()), "figure PNG surface");
  {
    const std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()),
                                                                cairo_destroy);
    draw(cr.get(), f, f.png_scale, layout);
    check(cairo_status(cr.get()), "figure drawing");
  }
  if (layout) {  // in pt
    for (double* v : {&layout->x0, &layout->y0, &layout->x1, &layout->y1}) *v /= f.png_scale;
  }
  std::string png;
  check(cairo_surface_write_to_png_stream(surface.get(), append, &png), "figure PNG");
  return png;
}

FigureLayout write_figure(const Figure& f, const std::string& base) {
  namespace fs = std::filesystem;
  validate(f);
  FigureLayout layout;
  auto finish = [](const std::string& part, const std::string& path) {
    std::error_code ec;
    fs::rename(part, path, ec);
    if (ec) {
      fs::remove(part, ec);
      throw FigureError("cannot write " + path + ": " + ec.message());
    }
  };
  {
    const std::string path = base + ".png", part = path + ".part";
    const std::string bytes = figure_png(f, &layout);
    std::FILE* out = std::fopen(part.c_str(), "wb");
    if (!out) throw FigureError("cannot write " + path + ": " + std::strerror(errno));
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), out) == bytes.size();
    if (std::fclose(out) != 0 || !ok) {
      std::remove(part.c_str());
      throw FigureError("cannot write " + path + ": " + std::strerror(errno));
    }
    finish(part, path);
  }
  for (const char* ext : {".svg", ".pdf"}) {
    const std::string path = base + ext, part = path + ".part";
    const bool svg = ext[1] == 's';
    cairo_status_t status = CAIRO_STATUS_SUCCESS;
    // The SVG is made in memory: its text goes in as <text> elements before it is written.
    std::string svg_bytes, svg_text;
    try {
      const std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> surface(
          svg ? cairo_svg_surface_create_for_stream(append, &svg_bytes, f.width, f.height)
              : cairo_pdf_surface_create(part.c_str(), f.width, f.height),
          cairo_surface_destroy);
      if (!svg) cairo_pdf_surface_set_metadata(surface.get(), CAIRO_PDF_METADATA_CREATOR, "floc");
      {
        const std::unique_ptr<cairo_t, decltype(&cairo_destroy)> cr(cairo_create(surface.get()),
                                                                    cairo_destroy);
        draw(cr.get(), f, 1.0, nullptr, svg ? &svg_text : nullptr);
        status = cairo_status(cr.get());
      }
      cairo_surface_finish(surface.get());
      if (status == CAIRO_STATUS_SUCCESS) status = cairo_surface_status(surface.get());
      if (svg && status == CAIRO_STATUS_SUCCESS) {
        const std::size_t end = svg_bytes.rfind("</svg>");
        if (end == std::string::npos) throw FigureError("cannot write " + path + ": no </svg>");
        svg_bytes.insert(end, svg_text);
        std::FILE* out = std::fopen(part.c_str(), "wb");
        if (!out) throw FigureError("cannot write " + path + ": " + std::strerror(errno));
        const bool ok = std::fwrite(svg_bytes.data(), 1, svg_bytes.size(), out) == svg_bytes.size();
        if (std::fclose(out) != 0 || !ok)
          throw FigureError("cannot write " + path + ": " + std::strerror(errno));
      }
    } catch (...) {  // nothing half-written left behind
      std::remove(part.c_str());
      throw;
    }
    if (status != CAIRO_STATUS_SUCCESS) {
      std::remove(part.c_str());
      throw FigureError("cannot write " + path + ": " + cairo_status_to_string(status));
    }
    finish(part, path);
  }
  return layout;
}

}  // namespace floc
