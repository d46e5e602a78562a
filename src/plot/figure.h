#pragma once
// Figures for papers, drawn with Cairo: PNG, SVG and PDF of the same drawing. Axes with
// linear or log scales (ticks from plot/ticks.h, as the in-frame overlay lays them out),
// lines, markers with error bars, bands, a legend, a heat map with colour bar and contour
// lines, and an inset panel; text in the figure font (assets/DejaVuSans.ttf).

#include <array>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace floc {

using Rgb = std::array<float, 3>;

/// One data series. With `spread`, y +- spread is drawn as a band (lines) or as error bars
/// (markers).
struct PlotSeries {
  std::vector<double> x, y, spread;
  Rgb color{0.1f, 0.1f, 0.1f};
  double width = 1.5;  ///< line width (pt)
  double alpha = 1;    ///< opacity, for many overlapping runs
  bool line = true;
  bool dashed = false;
  bool markers = false;
  std::string label;  ///< legend entry; "" = not in the legend
};

struct PlotAxisSpec {
  std::string label;
  bool log = false;
  double lo = NAN, hi = NAN;  ///< NaN: from the data
};

/// Cells x_edges[i]..x_edges[i+1] by y_edges[j]..y_edges[j+1], value values[j * nx + i]
/// (NaN: left blank). Contours are traced through the cell centres.
struct PlotHeatMap {
  std::vector<double> x_edges, y_edges, values;
  double lo = NAN, hi = NAN;  ///< colour range; NaN: from the values
  /// blue-white-red, white at 0 in the middle of the bar, each side scaled to its own
  /// extreme; else viridis
  bool diverging = false;
  std::string label;             ///< colour bar label
  std::vector<double> contours;  ///< levels: the first drawn solid, the others dashed
};

struct PlotPanel {
  PlotAxisSpec x, y;
  std::vector<PlotSeries> series;
  std::optional<PlotHeatMap> heat;
  std::string title;
  bool legend = true;
  enum class Corner {
    kTopLeft,
    kTopRight,
    kBottomLeft,
    kBottomRight,
    kMiddleLeft,
    kBest  ///< the corner whose legend box the fewest points of the series fall in
  } legend_corner = Corner::kTopLeft;
};

struct Figure {
  double width = 480, height = 330;  ///< pt
  PlotPanel main;
  std::optional<PlotPanel> inset;
  /// The inset within the main plot area: left, top, width, height as fractions of it.
  std::array<double, 4> inset_box{0.56, 0.08, 0.4, 0.42};
  double png_scale = 3;   ///< PNG pixels per pt
  std::string font_path;  ///< a TrueType font (the experiments': assets/DejaVuSans.ttf)
};

/// Where the main plot area ended up (pt from the top left), for tests and annotations.
struct FigureLayout {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;  ///< the axes' ranges
  bool x_log = false, y_log = false;
};

class FigureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes BASE.png, BASE.svg and BASE.pdf (each complete or not there: written to a
/// temporary name, then renamed). Throws FigureError naming the file.
FigureLayout write_figure(const Figure& figure, const std::string& base);

/// The figure as PNG bytes only (tests).
std::string figure_png(const Figure& figure, FigureLayout* layout = nullptr);

}  // namespace floc
