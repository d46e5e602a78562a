// Tests src/render/head_order.cpp: the far-to-near order of the heads, which of them are left
// out as hidden, and when they can be drawn as points. (That leaving them out changes no
// pixel is RendererGLTest.LeavingHiddenHeadsOutAndPointsChangeNothingSeen.)

#include "render/head_order.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace floc {
namespace {

constexpr int kWidth = 400, kHeight = 300;

/// The default camera on a 50 m cube, as the renderer sets it up (without its y flip).
HeadView test_view(bool orthographic = false) {
  CameraSettings c;
  c.projection = orthographic ? Projection::kOrthographic : Projection::kPerspective;
  const Camera cam = make_camera(c, 50, kWidth, kHeight, 0);
  HeadView v;
  v.view = cam.view;
  v.projection = cam.projection;
  v.eye = cam.eye;
  v.forward = cam.forward;
  v.orthographic = cam.orthographic;
  v.width = kWidth;
  v.height = kHeight;
  v.pixels_per_metre_at_unit_depth = 0.5f * kHeight * std::abs(cam.projection[1][1]);
  v.max_point_size = 64;
  return v;
}

HeadInstance head_at(const glm::vec3& p, float radius, float id) {
  HeadInstance h{};
  h.centre = {p.x, p.y, p.z};
  h.color = {id, 0, 0};  // the colour tells heads apart after the sort
  h.radius = radius;
  return h;
}

TEST(HeadOrder, FarToNearEqualDepthsInAgentOrder) {
  const HeadView v = test_view();
  const glm::vec3 centre(25, 25, 25);
  std::vector<HeadInstance> heads;
  // Depths along the view: 0, +5, -5, +5 (a tie with head 1), 0 (a tie with head 0), side by
  // side so that none hides another.
  const glm::vec3 side = glm::normalize(glm::cross(v.forward, glm::vec3(0, 0, 1)));
  const float along[] = {0, 5, -5, 5, 0};
  for (int i = 0; i < 5; ++i)
    heads.push_back(head_at(centre + along[i] * v.forward + (4.0f * static_cast<float>(i - 2)) * side, 0.3f,
                            static_cast<float>(i)));
  HeadOrderScratch scratch;
  const HeadOrder order = order_heads(heads, v, true, scratch);
  EXPECT_EQ(order.dropped, 0u);
  ASSERT_EQ(heads.size(), 5u);
  const float expected[] = {1, 3, 0, 4, 2};  // far first; ties keep agent order
  for (int k = 0; k < 5; ++k) EXPECT_EQ(heads[k].color[0], expected[k]) << "position " << k;
  EXPECT_TRUE(order.points);
}

TEST(HeadOrder, HeadsUnderNearerOpaqueOnesAndOffTheFrameAreLeftOut) {
  for (bool orthographic : {false, true}) {
    SCOPED_TRACE(orthographic ? "orthographic" : "perspective");
    const HeadView v = test_view(orthographic);
    HeadOrderScratch scratch;
    const glm::vec3 centre(25, 25, 25);
    const glm::vec3 side = glm::normalize(glm::cross(v.forward, glm::vec3(0, 0, 1)));
    std::vector<HeadInstance> heads = {
        head_at(centre, 3.0f, 0),                      // big, near
        head_at(centre + 10.0f * v.forward, 1.0f, 1),  // small, straight behind: hidden
        head_at(centre + 10.0f * v.forward + 2.6f * side, 1.0f, 2),  // behind the rim: shows
        head_at(centre + 500.0f * side, 1.0f, 3),                    // far off the frame
    };
    const HeadOrder order = order_heads(heads, v, true, scratch);
    EXPECT_EQ(order.dropped, 2u);
    ASSERT_EQ(heads.size(), 2u);
    EXPECT_EQ(heads[0].color[0], 2);  // the farther one first
    EXPECT_EQ(heads[1].color[0], 0);
    // Without culling all four stay, and one off the frame rules points out.
    std::vector<HeadInstance> all = {head_at(centre, 3.0f, 0),
                                     head_at(centre + 500.0f * side, 1, 3)};
    const HeadOrder kept = order_heads(all, v, false, scratch);
    EXPECT_EQ(kept.dropped, 0u);
    EXPECT_EQ(all.size(), 2u);
    EXPECT_FALSE(kept.points);
  }
}

TEST(HeadOrder, PointsOnlyWhereEveryHeadFitsTheFrameAndTheGl) {
  HeadView v = test_view();
  HeadOrderScratch scratch;
  const glm::vec3 centre(25, 25, 25);
  std::vector<HeadInstance> heads = {head_at(centre, 1.0f, 0)};
  EXPECT_TRUE(order_heads(heads, v, true, scratch).points);
  // A head whose square crosses the frame's edge: a point would be clipped away whole.
  const glm::vec3 up = glm::normalize(
      glm::cross(glm::normalize(glm::cross(v.forward, glm::vec3(0, 0, 1))), v.forward));
  float edge = 0;  // how far up the top of the frame is at the centre's depth
  for (float d = 0; d < 100; d += 0.05f) {
    const glm::vec4 clip = v.projection * v.view * glm::vec4(centre + d * up, 1.0f);
    if (std::abs(clip.y / clip.w) >= 1) {
      edge = d;
      break;
    }
  }
  ASSERT_GT(edge, 0);
  heads = {head_at(centre, 1.0f, 0), head_at(centre + edge * up, 1.0f, 1)};
  const HeadOrder at_edge = order_heads(heads, v, true, scratch);
  EXPECT_EQ(heads.size(), 2u);  // half of it shows
  EXPECT_FALSE(at_edge.points);
  // Larger than the GL's largest point, or a GL without program point sizes.
  heads = {head_at(centre, 20.0f, 0)};
  EXPECT_FALSE(order_heads(heads, v, true, scratch).points);
  v.max_point_size = 1;
  heads = {head_at(centre, 1.0f, 0)};
  EXPECT_FALSE(order_heads(heads, v, true, scratch).points);
}

TEST(HeadOrder, HeadsAtTheEyeAreKeptAndHideNothing) {
  const HeadView v = test_view();
  HeadOrderScratch scratch;
  std::vector<HeadInstance> heads = {head_at(v.eye + 0.5f * v.forward, 2.0f, 0),
                                     head_at(glm::vec3(25, 25, 25), 1.0f, 1)};
  const HeadOrder order = order_heads(heads, v, true, scratch);
  EXPECT_EQ(order.dropped, 0u);
  EXPECT_EQ(heads.size(), 2u);
  EXPECT_FALSE(order.points);
}

TEST(HeadOrder, MostOfADenseCrowdIsLeftOut) {
  // 20 000 heads of the renderer's default size at the paper's density in a cube seen whole:
  // only the front layers show.
  const HeadView v = test_view();
  HeadOrderScratch scratch;
  std::vector<HeadInstance> heads;
  unsigned state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return static_cast<float>(state >> 8) / 16777216.0f;
  };
  for (int i = 0; i < 20000; ++i)
    heads.push_back(head_at(glm::vec3(50 * next(), 50 * next(), 50 * next()), 1.5f, 0));
  const HeadOrder order = order_heads(heads, v, true, scratch);
  std::printf("dense crowd: %zu of 20000 heads left out\n", order.dropped);
  EXPECT_GT(order.dropped, 10000u);
  EXPECT_EQ(heads.size() + order.dropped, 20000u);
  EXPECT_TRUE(order.points);
}

}  // namespace
}  // namespace floc
