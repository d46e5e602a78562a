#include "render/trail_geometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace floc {
namespace {

using P = std::array<float, 3>;

constexpr float kTol = 1e-4f;

/// A frame whose agents follow the given unwrapped paths (one row of samples per agent, oldest
/// first), stored wrapped into [0, L) as the simulation delivers them.
FrameData make_frame(double box, const std::vector<std::vector<P>>& paths,
                     const std::vector<float>& ages) {
  FrameData f;
  f.box = box;
  f.agents = static_cast<int>(paths.size());
  f.samples = static_cast<int>(ages.size());
  f.trail_age = ages;
  for (const auto& path : paths) {
    for (const P& p : path) {
      for (float x : p) {
        const double w = x - box * std::floor(x / box);
        f.trail.push_back(static_cast<float>(w));
      }
    }
  }
  f.velocity.assign(paths.size() * 3, 0.0f);
  return f;
}

std::vector<TrailSegment> build(const FrameData& f, float max_age = 1e9f) {
  std::vector<TrailSegment> out;
  build_trail_segments(f, max_age, out);
  return out;
}

float length(const P& a, const P& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

void expect_point(const P& got, const P& want, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], kTol) << what << " axis " << k;
}

void expect_inside(const std::vector<TrailSegment>& segs, float box) {
  for (const auto& s : segs)
    for (int k = 0; k < 3; ++k) {
      EXPECT_GE(s.a[k], 0.0f);
      EXPECT_LE(s.a[k], box);
      EXPECT_GE(s.b[k], 0.0f);
      EXPECT_LE(s.b[k], box);
    }
}

TEST(TrailGeometry, TrailThatNeverCrossesIsUnchanged) {
  const std::vector<P> path = {{1, 2, 3}, {2, 2.5f, 3.5f}, {3, 4, 4}, {4.5f, 5, 3}};
  const auto segs = build(make_frame(10, {path}, {3, 2, 1, 0}));
  ASSERT_EQ(segs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(segs[i].a[k], path[i][k]);
      EXPECT_EQ(segs[i].b[k], path[i + 1][k]);
    }
    EXPECT_EQ(segs[i].age_a, static_cast<float>(3 - i));
    EXPECT_EQ(segs[i].age_b, static_cast<float>(2 - i));
    EXPECT_EQ(segs[i].agent, 0);
  }
}

TEST(TrailGeometry, CrossingOneFaceSplitsIntoTwoPiecesThatMeetOnOppositeFaces) {
  // From x = 8 to x = 12 in a box of 10: leaves through x = 10 at y = 5.5, z = 5.
  const auto segs = build(make_frame(10, {{{8, 5, 5}, {12, 6, 5}}}, {1, 0}));
  ASSERT_EQ(segs.size(), 2u);
  expect_point(segs[0].a, {8, 5, 5}, "start");
  expect_point(segs[0].b, {10, 5.5f, 5}, "exit on x = L");
  expect_point(segs[1].a, {0, 5.5f, 5}, "entry on x = 0");
  expect_point(segs[1].b, {2, 6, 5}, "end");
  // The split point lies exactly on the faces, so the two pieces join without a gap.
  EXPECT_EQ(segs[0].b[0], 10.0f);
  EXPECT_EQ(segs[1].a[0], 0.0f);
  EXPECT_EQ(segs[0].b[1], segs[1].a[1]);
  EXPECT_FLOAT_EQ(segs[0].age_b, 0.5f);
  EXPECT_FLOAT_EQ(segs[1].age_a, 0.5f);
}

TEST(TrailGeometry, CrossingDownwardsEntersFromTheTopFace) {
  const auto segs = build(make_frame(10, {{{5, 5, 1}, {5, 5, -3}}}, {2, 0}));
  ASSERT_EQ(segs.size(), 2u);
  expect_point(segs[0].b, {5, 5, 0}, "exit on z = 0");
  expect_point(segs[1].a, {5, 5, 10}, "entry on z = L");
  expect_point(segs[1].b, {5, 5, 7}, "end");
  EXPECT_FLOAT_EQ(segs[0].age_b, 1.5f);
}

TEST(TrailGeometry, CrossingAnEdgeSplitsOnceWithoutZeroLengthPieces) {
  const auto segs = build(make_frame(10, {{{9, 9, 5}, {11, 11, 5}}}, {1, 0}));
  ASSERT_EQ(segs.size(), 2u);
  expect_point(segs[0].b, {10, 10, 5}, "exit through the edge");
  expect_point(segs[1].a, {0, 0, 5}, "entry through the opposite edge");
  expect_point(segs[1].b, {1, 1, 5}, "end");
  for (const auto& s : segs) EXPECT_GT(length(s.a, s.b), 1.0f);
}

TEST(TrailGeometry, CrossingACornerSplitsOnceAtTheCorner) {
  const auto segs = build(make_frame(10, {{{9, 9, 9}, {11.5f, 11.5f, 11.5f}}}, {1, 0}));
  ASSERT_EQ(segs.size(), 2u);
  expect_point(segs[0].b, {10, 10, 10}, "exit through the corner");
  expect_point(segs[1].a, {0, 0, 0}, "entry through the opposite corner");
  EXPECT_NEAR(length(segs[0].a, segs[0].b) + length(segs[1].a, segs[1].b), 2.5f * std::sqrt(3.0f),
              kTol);
  EXPECT_FLOAT_EQ(segs[0].age_b, 0.6f);
}

TEST(TrailGeometry, CrossingNearAnEdgeGivesThreePiecesOnTheRightFaces) {
  // x crosses at t = 0.5, y at t = 0.6: three pieces, each in its own periodic image.
  const auto segs = build(make_frame(10, {{{9, 9.4f, 5}, {11, 10.4f, 5}}}, {1, 0}));
  ASSERT_EQ(segs.size(), 3u);
  expect_point(segs[0].b, {10, 9.9f, 5}, "exit through x = L");
  expect_point(segs[1].a, {0, 9.9f, 5}, "entry through x = 0");
  expect_point(segs[1].b, {0.2f, 10, 5}, "exit through y = L");
  expect_point(segs[2].a, {0.2f, 0, 5}, "entry through y = 0");
  expect_point(segs[2].b, {1, 0.4f, 5}, "end");
  EXPECT_NEAR(segs[1].age_a, 0.5f, 1e-6f);
  EXPECT_NEAR(segs[1].age_b, 0.4f, 1e-6f);
}

TEST(TrailGeometry, SampleOnAFaceNeedsNoCut) {
  // Samples exactly on x = 0 (stored wrapped) and just inside: one piece, on the x = L face
  // where it comes from or the x = 0 face, never a zero-length piece.
  const auto segs = build(make_frame(10, {{{8, 5, 5}, {10, 5, 5}, {12, 5, 5}}}, {2, 1, 0}));
  ASSERT_EQ(segs.size(), 2u);
  expect_point(segs[0].a, {8, 5, 5}, "start");
  expect_point(segs[0].b, {10, 5, 5}, "arrives on x = L");
  expect_point(segs[1].a, {0, 5, 5}, "leaves from x = 0");
  expect_point(segs[1].b, {2, 5, 5}, "end");
}

TEST(TrailGeometry, RandomWalksStayInsideAndKeepTheirLength) {
  // Many agents wandering through the periodic box with steps up to 0.45 L per axis.
  const float box = 7.5f;
  const int agents = 50, samples = 60;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> start(0, box), step(-0.45f * box, 0.45f * box);
  std::vector<std::vector<P>> paths(agents);
  for (auto& path : paths) {
    P p{start(rng), start(rng), start(rng)};
    for (int s = 0; s < samples; ++s) {
      path.push_back(p);
      for (float& x : p) x += (s % 7 == 3) ? step(rng) : 0.1f * step(rng);
    }
  }
  std::vector<float> ages;
  for (int s = 0; s < samples; ++s) ages.push_back(0.5f * static_cast<float>(samples - 1 - s));
  const FrameData frame = make_frame(box, paths, ages);
  const auto segs = build(frame);
  expect_inside(segs, box);

  // Sum the pieces per source segment (found from their ages) and compare with the unwrapped
  // path; no piece may be longer than the motion between the two samples it came from.
  std::vector<double> drawn(static_cast<std::size_t>(agents * samples), 0.0);
  std::size_t crossings = 0;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const auto& s = segs[i];
    ASSERT_GE(s.age_a, s.age_b);
    const int older = samples - 1 - static_cast<int>(std::floor(s.age_a / 0.5f - 1e-4f));
    const int source = older - 1;  // the segment runs from sample `source` to `source + 1`
    ASSERT_GE(source, 0);
    ASSERT_LT(source + 1, samples);
    const auto& path = paths[static_cast<std::size_t>(s.agent)];
    const float motion =
        length(path[static_cast<std::size_t>(source)], path[static_cast<std::size_t>(source + 1)]);
    const float piece = length(s.a, s.b);
    EXPECT_LE(piece, motion + kTol);
    EXPECT_GT(piece, 1e-5f * box) << "no vanishing pieces";
    drawn[static_cast<std::size_t>(s.agent * samples + source)] += piece;
    // Consecutive pieces of one agent join: the same point, or the same point moved by L.
    if (i + 1 < segs.size() && segs[i + 1].agent == s.agent) {
      for (int k = 0; k < 3; ++k) {
        const float gap = segs[i + 1].a[k] - s.b[k];
        EXPECT_NEAR(gap - box * std::round(gap / box), 0.0f, kTol);
      }
      crossings += s.b != segs[i + 1].a;
    }
  }
  EXPECT_GT(crossings, 50u) << "the walk should cross the box many times";
  for (int a = 0; a < agents; ++a)
    for (int s = 0; s + 1 < samples; ++s) {
      const auto& path = paths[static_cast<std::size_t>(a)];
      EXPECT_NEAR(drawn[static_cast<std::size_t>(a * samples + s)],
                  length(path[static_cast<std::size_t>(s)], path[static_cast<std::size_t>(s + 1)]),
                  1e-3)
          << "agent " << a << " segment " << s;
    }
}

TEST(TrailGeometry, TrailEndsAtTheCurrentPosition) {
  const std::vector<P> path = {{9, 1, 1}, {11, -1, 1}, {13, -3, 1.5f}};
  const auto f = make_frame(10, {path}, {2, 1, 0});
  const auto segs = build(f);
  ASSERT_FALSE(segs.empty());
  expect_point(segs.back().b, {f.trail[6], f.trail[7], f.trail[8]}, "current position");
  EXPECT_EQ(segs.back().age_b, 0.0f);
}

TEST(TrailGeometry, MaxAgeDropsOldSamplesAndInterpolatesTheOldestPoint) {
  const std::vector<P> path = {{1, 1, 1}, {2, 1, 1}, {3, 1, 1}, {4, 1, 1}, {5, 1, 1}};
  const std::vector<float> ages = {4, 3, 2, 1, 0};
  const auto f = make_frame(10, {path}, ages);
  EXPECT_EQ(build(f).size(), 4u);

  const auto exact = build(f, 2.0f);
  ASSERT_EQ(exact.size(), 2u);
  expect_point(exact[0].a, {3, 1, 1}, "oldest kept sample");
  EXPECT_EQ(exact[0].age_a, 2.0f);

  const auto cut = build(f, 2.5f);
  ASSERT_EQ(cut.size(), 3u);
  expect_point(cut[0].a, {2.5f, 1, 1}, "point at exactly max_age");
  EXPECT_EQ(cut[0].age_a, 2.5f);
  EXPECT_EQ(cut[0].age_b, 2.0f);

  EXPECT_TRUE(build(f, 0.0f).empty());
  EXPECT_TRUE(build(f, -1.0f).empty());
}

TEST(TrailGeometry, MaxAgeCutOfACrossingSegmentStaysInside) {
  // The point at max_age comes from interpolating across a face crossing.
  const auto segs = build(make_frame(10, {{{8, 5, 5}, {12, 5, 5}, {13, 5, 5}}}, {2, 1, 0}), 1.75f);
  ASSERT_EQ(segs.size(), 3u);
  expect_point(segs[0].a, {9, 5, 5}, "point at max_age");
  expect_point(segs[0].b, {10, 5, 5}, "exit");
  expect_point(segs[1].a, {0, 5, 5}, "entry");
  EXPECT_FLOAT_EQ(segs[1].age_a, 1.5f);
}

TEST(TrailGeometry, AgesInterpolateAlongSplits) {
  // Unequal sample spacing in time: the split age follows the position along the segment.
  const auto segs = build(make_frame(10, {{{9, 5, 5}, {13, 5, 5}}}, {3, 1}));
  ASSERT_EQ(segs.size(), 2u);
  EXPECT_FLOAT_EQ(segs[0].age_a, 3.0f);
  EXPECT_FLOAT_EQ(segs[0].age_b, 2.5f);
  EXPECT_FLOAT_EQ(segs[1].age_a, 2.5f);
  EXPECT_FLOAT_EQ(segs[1].age_b, 1.0f);
}

TEST(TrailGeometry, RestingAgentsAndSingleSamplesDrawNothing) {
  EXPECT_TRUE(build(make_frame(10, {{{1, 1, 1}, {1, 1, 1}}}, {1, 0})).empty());
  EXPECT_TRUE(build(make_frame(10, {{{1, 1, 1}}}, {0})).empty());
  EXPECT_TRUE(build(make_frame(10, {}, {1, 0})).empty());
}

TEST(TrailGeometry, AgentsKeepTheirIndexAndOutputIsAppended) {
  const auto f = make_frame(10, {{{1, 1, 1}, {2, 1, 1}}, {{5, 5, 5}, {5, 6, 5}}}, {1, 0});
  std::vector<TrailSegment> out(1);
  build_trail_segments(f, 10, out);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[1].agent, 0);
  EXPECT_EQ(out[2].agent, 1);
}

TEST(TrailGeometry, MismatchedArraysAreRejected) {
  auto f = make_frame(10, {{{1, 1, 1}, {2, 1, 1}}}, {1, 0});
  f.trail.pop_back();
  std::vector<TrailSegment> out;
  EXPECT_THROW(build_trail_segments(f, 10, out), std::invalid_argument);
  f = make_frame(10, {{{1, 1, 1}, {2, 1, 1}}}, {1, 0});
  f.trail_age.push_back(0);
  EXPECT_THROW(build_trail_segments(f, 10, out), std::invalid_argument);
  f = make_frame(10, {{{1, 1, 1}, {2, 1, 1}}}, {1, 0});
  f.box = 0;
  EXPECT_THROW(build_trail_segments(f, 10, out), std::invalid_argument);
}

// --- merge_subpixel_pieces: level of detail on screen ---

// A view whose screen is 100 pixels per metre in x and y (clip = world; the frame is 200 x
// 200 pixels), with w = 1 everywhere except where `behind` puts the point behind the eye.
glm::mat4 flat_view() {
  return glm::mat4(1.0f);
}

// One agent's polyline through `points`, ages from 1 s (oldest) down to 0 evenly.
std::vector<TrailSegment> polyline(const std::vector<P>& points, int agent = 0) {
  std::vector<TrailSegment> out;
  const auto n = static_cast<float>(points.size() - 1);
  for (std::size_t i = 0; i + 1 < points.size(); ++i) {
    out.push_back({points[i], points[i + 1], 1.0f - static_cast<float>(i) / n,
                   1.0f - static_cast<float>(i + 1) / n, agent});
  }
  return out;
}

TEST(TrailLevelOfDetail, StraightPiecesBecomeOneWithTheExactEnds) {
  std::vector<P> points;
  for (int i = 0; i <= 10; ++i) points.push_back({0.01f * static_cast<float>(i), 0.02f, 0.3f});
  std::vector<TrailSegment> s = polyline(points);
  const TrailSegment first = s.front(), last = s.back();
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].a, first.a);
  EXPECT_EQ(s[0].b, last.b);
  EXPECT_EQ(s[0].age_a, first.age_a);
  EXPECT_EQ(s[0].age_b, last.age_b);
  EXPECT_EQ(s[0].agent, 0);
}

TEST(TrailLevelOfDetail, VisibleCornerIsKeptAndInvisibleOneDropped) {
  // A right-angle turn of 0.05 m = 5 px is kept; a 0.1 px kink is not.
  std::vector<TrailSegment> corner = polyline({{0, 0, 0}, {0.05f, 0, 0}, {0.05f, 0.05f, 0}});
  merge_subpixel_pieces(corner, flat_view(), 200, 200, 0.25f);
  EXPECT_EQ(corner.size(), 2u);
  std::vector<TrailSegment> kink = polyline({{0, 0, 0}, {0.05f, 0.001f, 0}, {0.1f, 0, 0}});
  merge_subpixel_pieces(kink, flat_view(), 200, 200, 0.25f);
  EXPECT_EQ(kink.size(), 1u);
  // The same kink is kept at a tighter tolerance.
  std::vector<TrailSegment> tight = polyline({{0, 0, 0}, {0.05f, 0.001f, 0}, {0.1f, 0, 0}});
  merge_subpixel_pieces(tight, flat_view(), 200, 200, 0.05f);
  EXPECT_EQ(tight.size(), 2u);
}

TEST(TrailLevelOfDetail, AgentsAndFaceCutsAreNeverJoined) {
  std::vector<TrailSegment> s = polyline({{0, 0, 0}, {0.01f, 0, 0}, {0.02f, 0, 0}}, 0);
  const std::vector<TrailSegment> other = polyline({{0.02f, 0, 0}, {0.03f, 0, 0}}, 1);
  s.insert(s.end(), other.begin(), other.end());
  // A piece that starts elsewhere (the opposite face after a cut) but is collinear on screen.
  s.push_back({{0.04f, 0, 0}, {0.05f, 0, 0}, 0.2f, 0.1f, 1});
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].agent, 0);
  EXPECT_EQ(s[1].agent, 1);
  EXPECT_EQ(s[2].a, (P{0.04f, 0, 0}));
}

TEST(TrailLevelOfDetail, FadeIsKeptWhereTheAgentPaused) {
  // Collinear, but the agent spent most of the time on the first hundredth of the path: the
  // age at the dropped joint would be interpolated 0.49 s wrong, so it stays.
  std::vector<TrailSegment> s = {{{0, 0, 0}, {0.001f, 0, 0}, 1.0f, 0.5f, 0},
                                 {{0.001f, 0, 0}, {0.1f, 0, 0}, 0.5f, 0.0f, 0}};
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f);
  EXPECT_EQ(s.size(), 2u);
}

TEST(TrailLevelOfDetail, AtMostMaxMergePiecesBecomeOne) {
  std::vector<P> points;
  for (int i = 0; i <= 40; ++i) points.push_back({0.001f * static_cast<float>(i), 0, 0});
  std::vector<TrailSegment> s = polyline(points);
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f, 16);
  ASSERT_EQ(s.size(), 3u);  // 16 + 16 + 8
  EXPECT_EQ(s[0].b, s[1].a);
  EXPECT_EQ(s[1].b, s[2].a);
  EXPECT_EQ(s[2].b, points.back());
}

TEST(TrailLevelOfDetail, ADefaultTrailOf48SamplesBecomesOnePiece) {
  // 48 samples 0.1 px apart, the agent at constant speed: one quad, exact ends.
  std::vector<P> points;
  for (int i = 0; i <= 47; ++i) points.push_back({0.001f * static_cast<float>(i), 0.5f, 0});
  std::vector<TrailSegment> s = polyline(points);
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].a, points.front());
  EXPECT_EQ(s[0].b, points.back());
}

TEST(TrailLevelOfDetail, AJointIsTestedPerAxisWhereThePieceIsAtItsAge) {
  // The joint 0.2 px off in x and in y of where the merged piece is at its age (the middle):
  // inside the 0.5 px square, so dropped; 0.3 px off in y, or in x, is kept.
  std::vector<TrailSegment> near =
      polyline({{0, 0, 0}, {0.052f, 0.002f, 0}, {0.1f, 0, 0}});  // 5.2 px, 0.2 px
  merge_subpixel_pieces(near, flat_view(), 200, 200, 0.5f);
  EXPECT_EQ(near.size(), 1u);
  std::vector<TrailSegment> off_y = polyline({{0, 0, 0}, {0.05f, 0.003f, 0}, {0.1f, 0, 0}});
  merge_subpixel_pieces(off_y, flat_view(), 200, 200, 0.5f);
  EXPECT_EQ(off_y.size(), 2u);
  // Collinear, but the joint is 0.3 px ahead of where its age puts the merged piece.
  std::vector<TrailSegment> off_x = polyline({{0, 0, 0}, {0.053f, 0, 0}, {0.1f, 0, 0}});
  merge_subpixel_pieces(off_x, flat_view(), 200, 200, 0.5f);
  EXPECT_EQ(off_x.size(), 2u);
}

TEST(TrailLevelOfDetail, PiecesBehindTheEyeAreKept) {
  // w = 1 - z: points with z >= 1 are behind the eye.
  glm::mat4 view(1.0f);
  view[2][3] = -1.0f;  // column 2 (z), row 3 (w)
  std::vector<TrailSegment> s =
      polyline({{0, 0, 0.5f}, {0.01f, 0, 1.5f}, {0.02f, 0, 2.5f}, {0.03f, 0, 3.5f}});
  merge_subpixel_pieces(s, view, 200, 200, 0.25f);
  EXPECT_EQ(s.size(), 3u);
}

TEST(TrailLevelOfDetail, ZeroMergeLimitOrSinglePieceChangesNothing) {
  std::vector<TrailSegment> s = polyline({{0, 0, 0}, {0.01f, 0, 0}, {0.02f, 0, 0}});
  merge_subpixel_pieces(s, flat_view(), 200, 200, 0.25f, 1);
  EXPECT_EQ(s.size(), 2u);
  std::vector<TrailSegment> one = polyline({{0, 0, 0}, {0.01f, 0, 0}});
  merge_subpixel_pieces(one, flat_view(), 200, 200, 0.25f);
  EXPECT_EQ(one.size(), 1u);
}

}  // namespace
}  // namespace floc
