// Theme colours: the dark theme is floc's original look, print is ink on white, and every
// colour the scene gives wins over its theme's.

#include "render/theme.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "render/color.h"

namespace floc {
namespace {

float luminance(const Rgb& c) {
  return 0.2126f * c[0] + 0.7152f * c[1] + 0.0722f * c[2];
}
float luminance(const Rgba& c) {
  return luminance(Rgb{c[0], c[1], c[2]});
}

TEST(Theme, DarkIsLightOnNearBlackWithPanels) {
  const FrameColors c = frame_colors(RenderSettings{});
  EXPECT_LT(luminance(c.background), 0.02f);
  EXPECT_GT(luminance(c.text), 0.5f);
  EXPECT_GT(c.panel[3], 0.5f);
  EXPECT_LT(luminance(c.panel), luminance(c.background));
}

TEST(Theme, PrintIsInkOnWhiteWithoutPanels) {
  RenderSettings s;
  s.theme = Theme::kPrint;
  const FrameColors c = frame_colors(s);
  EXPECT_EQ(c.background, (Rgb{1, 1, 1}));
  // Contrast against the paper (WCAG's ratio of relative luminances): the text near black,
  // labels and the cube at least 4.5 : 1 (WCAG's AA for text).
  auto contrast = [](float y) { return 1.05f / (y + 0.05f); };
  EXPECT_GT(contrast(luminance(c.text)), 15.0f);
  EXPECT_GT(contrast(luminance(c.text_dim)), 4.5f);
  EXPECT_GT(contrast(luminance(c.axis)), 3.0f);  // graphics: 3 : 1
  EXPECT_GT(contrast(luminance(c.cube)), 4.5f);
  EXPECT_EQ(c.panel[3], 0.0f);
  // Every heading colour keeps a contrast of at least 3.5 : 1 against the paper (WCAG's
  // relative luminance); the dark map's brightest ones would not.
  float lightest = 0;
  for (int i = 0; i <= 36; ++i)
    for (int j = 0; j <= 18; ++j) {
      const float phi = 0.1745329f * static_cast<float>(i),
                  theta = 0.1745329f * static_cast<float>(j);
      const Rgb h = heading_color(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                  std::cos(theta), Theme::kPrint);
      lightest = std::max(lightest, luminance(h));
    }
  EXPECT_GT(contrast(lightest), 3.5f);
  EXPECT_LT(contrast(luminance(heading_color(0, 0, 1))), 3.5f);
}

TEST(Theme, ColoursGivenWinOverTheTheme) {
  RenderSettings s;
  s.theme = Theme::kPrint;
  s.background = Rgb{0, 0, 0};
  s.cube_color = Rgb{0, 1, 0};
  s.overlay.text_color = Rgb{1, 1, 0};
  s.overlay.curve_color = Rgb{0, 0, 1};
  s.overlay.panel = {PanelFill::Kind::kColor, {0.5f, 0.5f, 0.5f}};
  const FrameColors c = frame_colors(s);
  EXPECT_EQ(c.background, (Rgb{0, 0, 0}));
  EXPECT_EQ(c.cube, (Rgb{0, 1, 0}));
  EXPECT_EQ(c.text, (Rgba{1, 1, 0, 1}));
  EXPECT_EQ(c.curve, (Rgba{0, 0, 1, 1}));
  EXPECT_EQ(c.panel, (Rgba{0.5f, 0.5f, 0.5f, 0.78f}));
  // Secondary ink lies between the text colour and the background.
  EXPECT_GT(c.text_dim[0], 0.0f);
  EXPECT_LT(c.text_dim[0], 1.0f);
  s.overlay.panel = {PanelFill::Kind::kNone, {}};
  s.theme = Theme::kDark;
  EXPECT_EQ(frame_colors(s).panel[3], 0.0f);
}

}  // namespace
}  // namespace floc
