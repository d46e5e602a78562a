// Figures (Cairo): the three formats are whole files, data land where the axes say, heat
// map cells take their colour, and the ticks are the overlay's.

#include "plot/figure.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "plot/ticks.h"
#include "stb_image_include.h"
#include "test_scratch.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

std::string font() {
  return std::string(FLOC_SOURCE_DIR) + "/assets/DejaVuSans.ttf";
}

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  std::array<int, 3> at(double x_pt, double y_pt, double scale) const {
    const int x = static_cast<int>(x_pt * scale), y = static_cast<int>(y_pt * scale);
    const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

Image decode(const std::string& png) {
  Image img;
  int channels = 0;
  unsigned char* p =
      stbi_load_from_memory(reinterpret_cast<const unsigned char*>(png.data()),
                            static_cast<int>(png.size()), &img.w, &img.h, &channels, 3);
  if (p) {
    img.rgb.assign(p, p + static_cast<std::size_t>(img.w) * img.h * 3);
    stbi_image_free(p);
  }
  return img;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Figure, ALineLandsWhereTheAxesPutIt) {
  Figure f;
  f.font_path = font();
  f.main.x = {"x", false, 0, 10};
  f.main.y = {"y", false, 0, 1};
  PlotSeries s;
  s.x = {0, 10};
  s.y = {0.25, 0.25};
  s.color = {1, 0, 0};
  s.width = 3;
  f.main.series.push_back(s);
  FigureLayout layout;
  const Image img = decode(figure_png(f, &layout));
  ASSERT_EQ(img.w, static_cast<int>(f.width * f.png_scale));
  ASSERT_EQ(img.h, static_cast<int>(f.height * f.png_scale));
  EXPECT_EQ(layout.x_lo, 0);
  EXPECT_EQ(layout.x_hi, 10);
  const double x = layout.x0 + 0.5 * (layout.x1 - layout.x0);
  const double y = layout.y1 - 0.25 * (layout.y1 - layout.y0);
  EXPECT_EQ(img.at(x, y, f.png_scale), (std::array<int, 3>{255, 0, 0}));
  // Above the line: the white background (or a light grid line), not red.
  const auto above = img.at(x + 3, y - 10, f.png_scale);
  EXPECT_GT(above[1], 200);
}

TEST(Figure, HeatMapCellsTakeTheirColourAndTheDivergingMapIsWhiteAtZero) {
  Figure f;
  f.font_path = font();
  PlotHeatMap h;
  h.x_edges = {0, 1, 2};
  h.y_edges = {0, 1};
  h.values = {-1, 0};
  h.diverging = true;
  h.label = "v";
  f.main.heat = h;
  FigureLayout layout;
  const Image img = decode(figure_png(f, &layout));
  const double yc = 0.5 * (layout.y0 + layout.y1);
  const auto neg = img.at(layout.x0 + 0.25 * (layout.x1 - layout.x0), yc, f.png_scale);
  const auto zero = img.at(layout.x0 + 0.75 * (layout.x1 - layout.x0), yc, f.png_scale);
  EXPECT_LT(neg[0], 40);  // the dark blue end
  EXPECT_GT(neg[2], 80);
  EXPECT_GT(zero[0], 240);  // white
  EXPECT_GT(zero[1], 240);
  EXPECT_GT(zero[2], 240);
}

// Each side of a diverging scale to its own extreme: a small negative value beside a large
// positive one is clearly blue (on a symmetric scale it would be white to the eye).
TEST(Figure, ADivergingScaleScalesEachSideToItsOwnRange) {
  Figure f;
  f.font_path = font();
  PlotHeatMap h;
  h.x_edges = {0, 1, 2};
  h.y_edges = {0, 1};
  h.values = {-1e-4, 0.17};
  h.diverging = true;
  f.main.heat = h;
  FigureLayout layout;
  const Image img = decode(figure_png(f, &layout));
  const double yc = 0.5 * (layout.y0 + layout.y1);
  const auto neg = img.at(layout.x0 + 0.25 * (layout.x1 - layout.x0), yc, f.png_scale);
  EXPECT_LT(neg[0], 40);  // the dark blue end, not near white
  EXPECT_GT(neg[2], 80);
}

TEST(Figure, WritesCompletePngSvgAndPdf) {
  const fs::path dir = test::scratch_dir("plot");
  Figure f;
  f.font_path = font();
  f.main.x = {"t (s)", true, NAN, NAN};
  f.main.y = {"E", false, 0, 1};
  PlotSeries s;
  s.x = {1, 10, 100, 1000};
  s.y = {0.1, 0.3, 0.8, 0.95};
  s.spread = {0.05, 0.05, 0.05, 0.02};
  s.label = "mean";
  f.main.series.push_back(s);
  PlotPanel inset;
  inset.series.push_back(s);
  f.inset = inset;
  write_figure(f, (dir / "fig").string());
  const std::string png = read_bytes(dir / "fig.png"), svg = read_bytes(dir / "fig.svg"),
                    pdf = read_bytes(dir / "fig.pdf");
  EXPECT_EQ(png.substr(1, 3), "PNG");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"480pt\""), std::string::npos);
  EXPECT_EQ(svg.substr(svg.find_last_not_of("\n") - 5, 6), "</svg>");
  EXPECT_EQ(pdf.substr(0, 5), "%PDF-");
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  // Text stays text: the PDF's as an embedded font subset with a map back to Unicode, the
  // SVG's as <text> elements (no glyph outlines), so both are selectable and searchable.
  EXPECT_NE(pdf.find("/ToUnicode"), std::string::npos);
  EXPECT_NE(pdf.find("/FontFile"), std::string::npos);
  EXPECT_NE(svg.find("<tspan>t (s)</tspan></text>"), std::string::npos) << svg.substr(0, 2000);
  EXPECT_NE(svg.find("<tspan>mean</tspan></text>"), std::string::npos);
  EXPECT_EQ(svg.find("glyph"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "fig.pdf.part"));
  // An unwritable place: an error naming the file, and nothing left behind.
  try {
    write_figure(f, (dir / "missing" / "fig").string());
    ADD_FAILURE() << "no error";
  } catch (const FigureError& e) {
    EXPECT_NE(std::string(e.what()).find("missing/fig.png"), std::string::npos) << e.what();
  }
  Figure bad = f;
  bad.font_path = (dir / "no-font.ttf").string();
  EXPECT_THROW(figure_png(bad), FigureError);
}

TEST(Ticks, LogAxesGetDecadesAndShortRangesRoundSteps) {
  const auto decades = log_ticks(1, 1e4, 10);
  std::vector<std::string> labels;
  for (const Tick& t : decades)
    if (!t.label.empty()) labels.push_back(t.label);
  EXPECT_EQ(labels, (std::vector<std::string>{"1e0", "1e1", "1e2", "1e3", "1e4"}));
  const auto lin = linear_ticks(0, 1, 5);
  ASSERT_EQ(lin.size(), 6u);
  EXPECT_EQ(lin[1].label, "0.2");
  EXPECT_EQ(format_tick(2e5, 1e5), "2e5");
  // Labels 20 units wide on a 100-unit axis, em 5: at most 100 / (20 + 7.5) of them.
  const auto fitted =
      fitted_ticks({false, 0, 100}, 100, 5, [](const std::string&) { return 20.0; });
  EXPECT_LE(fitted.size(), 4u);
  EXPECT_GE(fitted.size(), 2u);
}

}  // namespace
}  // namespace floc
