// Tests src/render/gl_instances.cpp: the per-instance data the GL renderer draws, built on
// the CPU. No GL context needed, so these suites are not named *GLTest* and run everywhere.

#include "render/gl_instances.h"

#include <gtest/gtest.h>

#include <set>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "render/color.h"

namespace floc {
namespace {

TrailSegment segment(std::array<float, 3> a, std::array<float, 3> b, float age_a, float age_b,
                     int agent) {
  return TrailSegment{a, b, age_a, age_b, agent};
}

TEST(TrailInstancesTest, JoinsPiecesOfOnePolylineAndBreaksElsewhere) {
  // Agent 0: three pieces, the second ends on the face x = 50 and the third starts on x = 0
  // (a crossing: no joint there). Agent 1: one piece.
  const std::vector<TrailSegment> segments{
      segment({40, 5, 5}, {45, 5, 5}, 3, 2, 0), segment({45, 5, 5}, {50, 5, 5}, 2, 1, 0),
      segment({0, 5, 5}, {5, 5, 5}, 1, 0, 0),
      segment({45, 5, 5}, {46, 6, 6}, 3, 0, 1),  // starts where agent 0's piece ended
  };
  const std::vector<Rgb> colors{{1, 0, 0}, {0, 0, 1}};
  std::vector<TrailInstance> out;
  build_trail_instances(segments, colors, 3, 4, out);
  ASSERT_EQ(out.size(), 4u);
  // Piece 0: no predecessor; its successor is piece 1's end.
  EXPECT_EQ(out[0].prev, out[0].start);
  EXPECT_EQ(out[0].next, (Vec3f{50, 5, 5}));
  // Piece 1: joined on both sides? Only before: its end is on a face, piece 2 starts elsewhere.
  EXPECT_EQ(out[1].prev, (Vec3f{40, 5, 5}));
  EXPECT_EQ(out[1].start, out[0].end);
  EXPECT_EQ(out[1].next, out[1].end);
  // Piece 2 starts a new polyline at the opposite face.
  EXPECT_EQ(out[2].prev, out[2].start);
  // Another agent never joins, even where its points coincide.
  EXPECT_EQ(out[3].prev, out[3].start);
  EXPECT_EQ(out[3].color, colors[1]);
  // The joint carries the same alpha and width on both sides (so the shader's corners match).
  EXPECT_EQ(out[0].fade[1], out[1].fade[0]);
  EXPECT_EQ(out[0].fade[3], out[1].fade[2]);
}

TEST(TrailInstancesTest, FadesFromOpaqueNowToNothingAtTheEnd) {
  EXPECT_FLOAT_EQ(trail_alpha(0, 5), 1);
  EXPECT_FLOAT_EQ(trail_alpha(5, 5), 0);
  float previous = 1;
  for (float age = 0.25f; age <= 5; age += 0.25f) {
    EXPECT_LT(trail_alpha(age, 5), previous) << age;
    previous = trail_alpha(age, 5);
  }
  EXPECT_FLOAT_EQ(trail_taper(0, 5), 1);
  EXPECT_GT(trail_taper(5, 5), 0.2f);  // the tail thins but stays drawable
  EXPECT_LT(trail_taper(5, 5), trail_taper(1, 5));
}

TEST(CubeLinesTest, TwelveEdgesOnTheCubeAndAnOptionalFloorGrid) {
  RenderSettings settings;
  settings.floor_grid = false;
  std::vector<LineInstance> lines;
  build_cube_lines(50, settings, 1.0f, lines);
  ASSERT_EQ(lines.size(), 12u);
  for (const LineInstance& line : lines) {
    int differing = 0;
    for (int k = 0; k < 3; ++k) {
      EXPECT_TRUE(line.start[k] == 0 || line.start[k] == 50);
      EXPECT_TRUE(line.end[k] == 0 || line.end[k] == 50);
      differing += line.start[k] != line.end[k];
    }
    EXPECT_EQ(differing, 1) << "an edge runs along one axis";
    EXPECT_GE(line.width, 1.0f);
  }
  settings.floor_grid = true;
  build_cube_lines(50, settings, 1.0f, lines);
  EXPECT_EQ(lines.size(), 12u + 18u);
  for (std::size_t i = 0; i < 18; ++i) EXPECT_EQ(lines[i].start[2], 0.0f) << "grid on z = 0";
}

TEST(HeadInstancesTest, OnePerAgentAtTheNewestSampleColouredByHeading) {
  FrameData frame;
  frame.box = 20;
  frame.agents = 2;
  frame.samples = 2;
  frame.trail = {1, 1, 1, 2, 2, 2, 5, 5, 5, 6, 7, 8};
  frame.trail_age = {1, 0};
  frame.velocity = {1, 0, 0, 0, -1, 0};
  RenderSettings settings;
  settings.head_size = 0.05;
  std::vector<HeadInstance> heads;
  build_head_instances(frame, settings, agent_colors(frame, settings), heads);
  ASSERT_EQ(heads.size(), 2u);
  EXPECT_EQ(heads[0].centre, (Vec3f{2, 2, 2}));
  EXPECT_EQ(heads[1].centre, (Vec3f{6, 7, 8}));
  EXPECT_FLOAT_EQ(heads[0].radius, 1.0f);
  EXPECT_EQ(heads[1].color, heading_color(0, -1, 0));
  settings.color_mode = ColorMode::kPalette;
  build_head_instances(frame, settings, agent_colors(frame, settings), heads);
  EXPECT_EQ(heads[0].color, settings.palette_color);
  settings.head_shape = HeadShape::kNone;
  build_head_instances(frame, settings, agent_colors(frame, settings), heads);
  EXPECT_TRUE(heads.empty());
}

TEST(FrameDataCheckTest, NamesTheFieldItsSizeAndWhatWasExpected) {
  FrameData frame;
  frame.agents = 2;
  frame.samples = 3;
  frame.trail.assign(2 * 3 * 3, 1.0f);
  frame.trail_age = {2, 1, 0};
  frame.velocity.assign(6, 1.0f);
  EXPECT_NO_THROW(check_frame_data(frame));
  frame.velocity.pop_back();
  try {
    check_frame_data(frame);
    ADD_FAILURE() << "a short velocity array passed";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "FrameData: velocity has 5 values but expected agents x 3 = 6");
  }
  frame.velocity.push_back(1);
  frame.box = 0;
  EXPECT_THROW(check_frame_data(frame), std::invalid_argument);
  frame.box = 50;
  frame.trail_age.pop_back();
  EXPECT_THROW(check_frame_data(frame), std::invalid_argument);
}

TEST(MeshesTest, ConeAndCubeFacesAreClosedTriangleLists) {
  const std::vector<float> cone = arrow_cone_mesh(12);
  EXPECT_EQ(cone.size(), 12u * 6 * 6);  // 2 triangles per side, 6 floats per vertex
  for (std::size_t i = 0; i < cone.size(); i += 6) {
    const float n = std::hypot(cone[i + 3], cone[i + 4], cone[i + 5]);
    EXPECT_NEAR(n, 1.0f, 1e-5f) << "unit normals";
  }
  EXPECT_EQ(unit_cube_faces().size(), 6u * 6 * 3);
}

// Periodic images: copies shifted by whole box lengths, those within 0.35 L of the cube, heads
// faded towards the background, trails made fainter; the originals untouched and first.
TEST(GlInstances, PeriodicImagesSurroundTheCubeFaded) {
  // A head near the corner (0, 0, 0) has an image across each face, edge and corner there.
  std::vector<HeadInstance> far{{{5, 5, 5}, {1, 0, 0}, {1, 0, 0}, 0.5f}};
  add_periodic_images(far, 10, {0, 0, 1}, 0.5f);
  EXPECT_EQ(far.size(), 1u);  // the middle of the cube: every image more than 0.35 L away
  std::vector<HeadInstance> heads{{{1, 2, 3}, {1, 0, 0}, {1, 0, 0}, 0.5f}};
  add_periodic_images(heads, 10, {0, 0, 1}, 0.5f);
  ASSERT_EQ(heads.size(), 8u);
  EXPECT_EQ(heads[0].centre, (Vec3f{1, 2, 3}));
  std::set<std::array<float, 3>> centres;
  for (std::size_t i = 1; i < heads.size(); ++i) {
    centres.insert(heads[i].centre);
    EXPECT_EQ(heads[i].color, (Rgb{0.5f, 0, 0.5f}));
    for (int c = 0; c < 3; ++c) {
      const float d = heads[i].centre[static_cast<std::size_t>(c)] -
                      heads[0].centre[static_cast<std::size_t>(c)];
      EXPECT_TRUE(d == -10 || d == 0 || d == 10) << d;
    }
  }
  EXPECT_EQ(centres.size(), 7u);  // each image once
  EXPECT_EQ(centres.count({11, 12, 13}), 1u);
  std::vector<TrailInstance> trails{
      {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {3, 3, 3}, {1, 1, 1}, {0.8f, 0.4f, 3, 2}}};
  add_periodic_images(trails, 10, 0.5f);
  ASSERT_EQ(trails.size(), 8u);
  EXPECT_EQ(trails[7].start, (Vec3f{11, 11, 11}));
  EXPECT_EQ(trails[7].fade, (std::array<float, 4>{0.4f, 0.2f, 3, 2}));
}

}  // namespace
}  // namespace floc
