#include "experiment/figures.h"

#include <algorithm>
#include <cmath>

#include "plot/figure.h"

namespace floc {

namespace {

// Distinct colours for a handful of curves (Okabe-Ito, readable in print and to most eyes).
const Rgb kPalette[] = {{0.0f, 0.447f, 0.698f},   {0.835f, 0.369f, 0.0f}, {0.0f, 0.620f, 0.451f},
                        {0.800f, 0.475f, 0.655f}, {0.902f, 0.624f, 0.0f}, {0.337f, 0.706f, 0.914f},
                        {0.941f, 0.894f, 0.259f}, {0.1f, 0.1f, 0.1f}};

Rgb palette(std::size_t k) {
  return kPalette[k % (sizeof kPalette / sizeof kPalette[0])];
}

// Cell edges around sorted centres: midpoints, and half a step beyond each end (on a log
// axis, geometric midpoints).
std::vector<double> edges_of(const std::vector<double>& c, bool log) {
  std::vector<double> e;
  if (c.size() == 1)
    return log ? std::vector<double>{c[0] / 1.5, c[0] * 1.5}
               : std::vector<double>{c[0] - 0.5, c[0] + 0.5};
  auto mid = [log](double a, double b) { return log ? std::sqrt(a * b) : (a + b) / 2; };
  auto beyond = [log](double a, double b) { return log ? a * a / b : 2 * a - b; };
  e.push_back(beyond(c[0], mid(c[0], c[1])));
  for (std::size_t i = 0; i + 1 < c.size(); ++i) e.push_back(mid(c[i], c[i + 1]));
  e.push_back(beyond(c.back(), mid(c[c.size() - 2], c.back())));
  return e;
}

// A labelled curve as a line of the figure.
PlotSeries line_of(const LabelledSeries& c, Rgb color, double width) {
  PlotSeries s;
  s.x = c.x;
  s.y = c.y;
  s.spread = c.spread;
  s.dashed = c.dashed;
  s.color = color;
  s.width = width;
  s.label = c.label;
  return s;
}

Figure base_figure(const FigureStyle& style) {
  Figure f;
  f.font_path = style.font;
  f.width = style.width;
  f.height = style.height;
  f.png_scale = style.dpi / 72;
  return f;
}

// Writes the figure, its title replaced by the style's when one is given.
void write_styled(Figure& f, const std::string& base, const FigureStyle& style) {
  if (!style.title.empty()) f.main.title = style.title;
  write_figure(f, base);
}

}  // namespace

void encounter_figure(const std::vector<double>& ds, const std::vector<double>& phis,
                      const std::vector<double>& delta_i, const std::string& base,
                      const FigureStyle& style) {
  Figure f = base_figure(style);
  f.main.x = {"\u03c6 (degrees)", false, NAN, NAN};
  f.main.y = {"d (m)", false, NAN, NAN};
  f.main.title = "Two-agent encounter: \u0394I; \u0394I = 0 (solid) and 10\u207b\u00b3 (dashed)";
  PlotHeatMap h;
  h.x_edges = edges_of(phis, false);
  h.y_edges = edges_of(ds, false);
  h.values = delta_i;  // row i (d), column j (phi): as the heat map wants
  h.diverging = true;
  h.label = "\u0394I (kg m/s)";
  // Zero, and 1e-3: the paper says every Delta I of its Fig. 3 is above 1e-3, which may be
  // the threshold it means.
  h.contours = {0.0, 1e-3};
  f.main.heat = h;
  write_styled(f, base, style);
}

void ordering_figure(const std::vector<EfficiencySeries>& runs, const EnsembleStats& stats,
                     const std::string& base, const FigureStyle& style) {
  Figure f = base_figure(style);
  f.main.x = {"t (s)", true, NAN, NAN};
  f.main.y = {"E", false, 0, 1.02};
  f.main.title = "Ordering from disordered starts: " + std::to_string(stats.runs) + " runs";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    PlotSeries s;
    s.x = runs[k].t;
    s.y = runs[k].e;
    s.color = {0.45f, 0.55f, 0.7f};
    s.width = 0.7;
    s.alpha = 0.55;
    if (k == 0) s.label = "each run";
    f.main.series.push_back(std::move(s));
  }
  PlotSeries mean;
  mean.x = stats.t;
  mean.y = stats.mean;
  mean.color = {0.8f, 0.15f, 0.1f};
  mean.width = 2.2;
  mean.label = "average";
  f.main.series.push_back(std::move(mean));
  write_styled(f, base, style);
}

bool distribution_figure(const EnsembleStats& stats, const std::vector<BinderCurve>& binder,
                         const std::string& base, const FigureStyle& style) {
  Figure f = base_figure(style);
  f.main.x = {"t (s)", true, NAN, NAN};
  f.main.y = {"E", false, 0, 1};
  f.main.title = "Distribution of E over " + std::to_string(stats.runs) + " runs" +
                 (binder.empty() ? "" : ", N = " + std::to_string(binder.back().agents));
  // Times > 0 only (the log axis); the bins of E are the histogram's.
  std::vector<double> t;
  std::vector<std::size_t> rows;
  for (std::size_t k = 0; k < stats.t.size(); ++k)
    if (stats.t[k] > 0) {
      t.push_back(stats.t[k]);
      rows.push_back(k);
    }
  if (t.empty()) return false;
  PlotHeatMap h;
  h.x_edges = edges_of(t, true);
  for (int b = 0; b <= kHistogramBins; ++b) h.y_edges.push_back(b / double(kHistogramBins));
  // Empty bins in the colour bar's 0 colour, not blank: a reader sees where no run is.
  h.values.assign(static_cast<std::size_t>(kHistogramBins) * t.size(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i)
    for (int b = 0; b < kHistogramBins; ++b) {
      const int count = stats.histogram[rows[i]][static_cast<std::size_t>(b)];
      h.values[static_cast<std::size_t>(b) * t.size() + i] = double(count) / stats.runs;
    }
  h.lo = 0;
  h.label = "fraction of runs";
  f.main.heat = h;
  PlotPanel inset;
  inset.x = {"t (s)", true, NAN, NAN};
  inset.y = {"B/N", false, NAN, NAN};
  for (std::size_t c = 0; c < binder.size(); ++c) {
    PlotSeries b;
    const EnsembleStats& e = *binder[c].stats;
    for (std::size_t k = 0; k < e.t.size(); ++k)
      if (e.t[k] > 0) {
        b.x.push_back(e.t[k]);
        b.y.push_back(e.binder[k] / binder[c].agents);
      }
    b.color = binder.size() == 1 ? Rgb{0.8f, 0.15f, 0.1f} : palette(c);
    b.width = 1.4;
    b.label = "N = " + std::to_string(binder[c].agents);
    inset.series.push_back(std::move(b));
  }
  inset.legend_corner = PlotPanel::Corner::kBest;
  f.inset = inset;
  f.inset_box = {0.04, 0.06, 0.42, 0.42};
  write_styled(f, base, style);
  return true;
}

void noise_figure(const std::vector<LabelledSeries>& starts, const std::string& base,
                  const FigureStyle& style) {
  Figure f = base_figure(style);
  // The x range padded by 5% each side, so the markers and error bars at the first and
  // last noise value are inside the frame.
  double lo = INFINITY, hi = -INFINITY;
  for (const LabelledSeries& c : starts)
    for (const double x : c.x) {
      lo = std::min(lo, x);
      hi = std::max(hi, x);
    }
  const double pad = lo < hi ? 0.05 * (hi - lo) : 1.0;
  f.main.x = {"\u03be (noise)", false, std::isfinite(lo) ? lo - pad : NAN,
              std::isfinite(hi) ? hi + pad : NAN};
  f.main.y = {"final E", false, 0, 1.02};
  f.main.title = "Noise hysteresis: ordered and disordered starts";
  f.main.legend_corner = PlotPanel::Corner::kTopRight;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    PlotSeries s = line_of(starts[k], palette(k), 0.9);
    s.markers = true;  // with error bars of the spread
    s.line = false;    // no straight lines between values: they would read as a gradual decline
    // Each start's markers moved sideways by 1% of the range, so where both starts end at
    // the same E (strong noise) neither hides the other.
    const double dodge =
        (static_cast<double>(k) - 0.5 * static_cast<double>(starts.size() - 1)) * 0.01 * (hi - lo);
    if (std::isfinite(dodge))
      for (double& x : s.x) x += dodge;
    f.main.series.push_back(std::move(s));
  }
  write_styled(f, base, style);
}

void delay_figure(const std::vector<LabelledSeries>& curves, const std::string& base,
                  const FigureStyle& style) {
  // Ordered starts stay within 1e-6 of E = 1 in the model as written: on a 0-1 axis the
  // whole branch is one line at the top. The main plot shows them as 1 - mean E on a log
  // axis (points where E rounds to 1 left out); the inset the disordered starts' mean E.
  Figure f = base_figure(style);
  f.main.x = {"t (s)", true, NAN, NAN};
  f.main.y = {"1 \u2212 mean E (ordered starts)", true, NAN, NAN};
  f.main.title = "Delay of every force: mean E(t) per delay";
  // Top left: the losses grow with t, so the curves start low there (and the inset sits
  // bottom right).
  f.main.legend_corner = PlotPanel::Corner::kTopLeft;
  PlotPanel disordered;
  disordered.x = {"t (s)", true, NAN, NAN};
  disordered.y = {"mean E (disordered)", false, 0, NAN};
  disordered.legend_corner = PlotPanel::Corner::kBest;
  // The inset's legend names only the delays the main plot has not (the disordered starts'
  // short ones): every colour on the figure is named once.
  std::vector<std::string> in_main;
  for (const LabelledSeries& c : curves)
    if (!c.dashed) in_main.push_back(c.label.substr(0, c.label.find(',')));
  std::size_t colour = 0;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    if (k > 0 && curves[k].label.substr(0, curves[k].label.find(',')) !=
                     curves[k - 1].label.substr(0, curves[k - 1].label.find(',')))
      ++colour;  // one colour per delay, in both panels
    PlotSeries s = line_of(curves[k], palette(colour), 1.6);
    s.spread.clear();  // the mean only: bands of 8 curves would hide each other
    if (curves[k].dashed) {
      s.dashed = false;
      const std::string delay = s.label.substr(0, s.label.find(','));
      s.label = std::find(in_main.begin(), in_main.end(), delay) == in_main.end() ? delay : "";
      disordered.series.push_back(std::move(s));
      continue;
    }
    PlotSeries loss = s;
    loss.x.clear();
    loss.y.clear();
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (s.y[i] < 1) {
        loss.x.push_back(s.x[i]);
        loss.y.push_back(1 - s.y[i]);
      }
    loss.label = loss.label.substr(0, loss.label.find(','));
    f.main.series.push_back(std::move(loss));
  }
  if (!disordered.series.empty()) {
    f.inset = std::move(disordered);
    f.inset_box = {0.56, 0.5, 0.4, 0.4};  // bottom right, below the ordered curves
  }
  write_styled(f, base, style);
}

void structure_figure(const std::vector<LabelledSeries>& curves, const std::string& title,
                      const std::string& base, const FigureStyle& style) {
  Figure f = base_figure(style);
  f.main.x = {"t (s)", true, NAN, NAN};
  f.main.y = {"order", false, 0, 1.02};
  f.main.title = title;
  f.main.legend_corner = PlotPanel::Corner::kMiddleLeft;
  for (std::size_t k = 0; k < curves.size(); ++k)
    f.main.series.push_back(line_of(curves[k], palette(k), 1.6));
  write_styled(f, base, style);
}

void pair_distribution_figure(const std::vector<double>& r, const std::vector<double>& g,
                              const std::string& title, const std::string& base,
                              const FigureStyle& style) {
  Figure f = base_figure(style);
  f.main.x = {"r (m)", false, 0, NAN};
  f.main.y = {"g(r)", false, 0, NAN};
  f.main.title = title;
  PlotSeries s;
  s.x = r;
  s.y = g;
  s.color = palette(0);
  s.width = 1.3;
  f.main.series.push_back(std::move(s));
  PlotSeries one;  // the ideal gas
  one.x = {r.empty() ? 0.0 : r.front(), r.empty() ? 1.0 : r.back()};
  one.y = {1, 1};
  one.color = {0.5f, 0.5f, 0.5f};
  one.width = 0.8;
  one.dashed = true;
  one.label = "ideal gas";
  f.main.series.push_back(std::move(one));
  f.main.legend_corner = PlotPanel::Corner::kTopRight;
  write_styled(f, base, style);
}

}  // namespace floc
