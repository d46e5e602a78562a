#include "render/trail_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace floc {
namespace {

using Vec3 = std::array<double, 3>;

// Cuts closer together (or to an end of the segment) than this fraction of L are one cut: an
// edge or a corner is crossed on several planes at once, and a sample lying on a face needs no
// cut. Merging them avoids pieces a rounding error long; the clamp absorbs what is left over.
constexpr double kMergeLength = 1e-7;

/// A cut of a segment where it meets the planes x_k = plane[k] L of the axes in `axes`.
struct Cut {
  double t;                     // parameter along the segment, in (0, 1)
  unsigned axes;                // bit k set: on a plane of axis k
  std::array<double, 3> plane;  // plane index per axis in `axes`
};

void check_frame(const FrameData& frame) {
  if (!(frame.box > 0) || !std::isfinite(frame.box))
    throw std::invalid_argument("FrameData.box must be positive and finite, got " +
                                std::to_string(frame.box));
  if (frame.agents < 0 || frame.samples < 0)
    throw std::invalid_argument("FrameData agents and samples must be >= 0, got " +
                                std::to_string(frame.agents) + " and " +
                                std::to_string(frame.samples));
  const std::size_t n = static_cast<std::size_t>(frame.agents);
  const std::size_t s = static_cast<std::size_t>(frame.samples);
  if (frame.trail.size() != n * s * 3)
    throw std::invalid_argument(
        "FrameData.trail has " + std::to_string(frame.trail.size()) +
        " floats, expected agents x samples x 3 = " + std::to_string(n * s * 3));
  if (frame.trail_age.size() != s)
    throw std::invalid_argument("FrameData.trail_age has " +
                                std::to_string(frame.trail_age.size()) +
                                " values, expected samples = " + std::to_string(s));
}

/// Appends p -> q shifted by `cell` box lengths, clamping rounding back into [0, L].
void append_shifted(const Vec3& p, const Vec3& q, const Vec3& cell, double age_p, double age_q,
                    double box, int agent, std::vector<TrailSegment>& out) {
  const auto fbox = static_cast<float>(box);
  TrailSegment seg;
  for (unsigned k = 0; k < 3; ++k) {
    const double shift = cell[k] * box;
    seg.a[k] = std::clamp(static_cast<float>(p[k] - shift), 0.0f, fbox);
    seg.b[k] = std::clamp(static_cast<float>(q[k] - shift), 0.0f, fbox);
  }
  seg.age_a = static_cast<float>(age_p);
  seg.age_b = static_cast<float>(age_q);
  seg.agent = agent;
  out.push_back(seg);
}

/// Cuts the unwrapped segment p -> q (no component longer than L/2) at the cube's planes and
/// appends the pieces, each shifted by whole box lengths into [0, L]^3.
void append_pieces(const Vec3& p, const Vec3& q, double age_p, double age_q, double box, int agent,
                   std::vector<TrailSegment>& out) {
  const Vec3 d{q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const double merge_t = kMergeLength * box / length;

  // After the minimum image each component moves by at most L/2, so the segment crosses at
  // most one plane per axis: at most three cuts.
  std::array<Cut, 3> cuts;
  std::size_t count = 0;
  std::array<double, 3> cell{};  // cell index per axis for axes that are not cut
  for (unsigned k = 0; k < 3; ++k) {
    const double cell_p = std::floor(p[k] / box), cell_q = std::floor(q[k] / box);
    const double plane = std::max(cell_p, cell_q);  // the plane between the two cells
    const double t = cell_p == cell_q ? 0 : (plane * box - p[k]) / d[k];
    if (t > merge_t && t < 1 - merge_t) {
      Cut c{t, 1u << k, {}};
      c.plane[k] = plane;
      cuts[count++] = c;
    } else {
      // Not cut, or cut within rounding of an end: the whole segment is in the cell of its
      // midpoint (an end just past the face is clamped back onto it).
      cell[k] = std::floor(0.5 * (p[k] + q[k]) / box);
    }
  }
  // Insertion sort: at most three elements (and std::sort trips a false -Warray-bounds here).
  for (std::size_t i = 1; i < count; ++i)
    for (std::size_t j = i; j > 0 && cuts[j].t < cuts[j - 1].t; --j)
      std::swap(cuts[j], cuts[j - 1]);
  std::size_t merged = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (merged > 0 && cuts[i].t - cuts[merged - 1].t < merge_t) {
      Cut& m = cuts[merged - 1];
      m.axes |= cuts[i].axes;
      for (unsigned k = 0; k < 3; ++k)
        if (cuts[i].axes & (1u << k)) m.plane[k] = cuts[i].plane[k];
    } else {
      cuts[merged++] = cuts[i];
    }
  }
  // The first piece's cell on a cut axis is the one the segment leaves: below the plane when
  // moving up, above it when moving down. Each cut on that axis then steps one cell on. This
  // is decided from the order of the cuts, not from rounded coordinates, so a piece that hugs
  // a face can never be put on the opposite face.
  for (std::size_t i = 0; i < merged; ++i)
    for (unsigned k = 0; k < 3; ++k)
      if (cuts[i].axes & (1u << k)) cell[k] = d[k] > 0 ? cuts[i].plane[k] - 1 : cuts[i].plane[k];

  Vec3 a = p;
  double ta = 0;
  for (std::size_t i = 0; i <= merged; ++i) {
    const Cut* cut = i < merged ? &cuts[i] : nullptr;
    const double tb = cut ? cut->t : 1;
    Vec3 b = q;
    if (cut) {
      // Points on a face are put exactly on it, so the two pieces meet at the same point.
      for (unsigned k = 0; k < 3; ++k)
        b[k] = (cut->axes & (1u << k)) ? cut->plane[k] * box : p[k] + tb * d[k];
    }
    append_shifted(a, b, cell, age_p + ta * (age_q - age_p), age_p + tb * (age_q - age_p), box,
                   agent, out);
    if (cut) {
      for (unsigned k = 0; k < 3; ++k)
        if (cut->axes & (1u << k)) cell[k] += d[k] > 0 ? 1 : -1;
    }
    a = b;
    ta = tb;
  }
}

}  // namespace

void build_trail_segments(const FrameData& frame, float max_age, std::vector<TrailSegment>& out,
                          const std::vector<std::uint8_t>* pick, std::uint8_t want) {
  check_frame(frame);
  const int samples = frame.samples;
  if (frame.agents == 0 || samples < 2) return;
  const double box = frame.box;
  const auto& age = frame.trail_age;

  // Ages are the same for every agent: find the oldest sample to draw once. A NaN max_age
  // draws nothing, an infinite one everything.
  int first = 0;
  while (first < samples && !(age[static_cast<std::size_t>(first)] <= max_age)) ++first;
  if (first >= samples) return;
  // The sample just older than max_age, if any, supplies the point at exactly max_age.
  const bool cut_oldest =
      first > 0 && age[static_cast<std::size_t>(first - 1)] > age[static_cast<std::size_t>(first)];
  const int begin = cut_oldest ? first - 1 : first;
  double cut_fraction = 0;  // of the way from sample `begin` to `first`
  if (cut_oldest) {
    const double older = age[static_cast<std::size_t>(begin)];
    const double newer = age[static_cast<std::size_t>(first)];
    cut_fraction = (older - static_cast<double>(max_age)) / (older - newer);
  }
  if (samples - begin < 2) return;

  out.reserve(out.size() +
              static_cast<std::size_t>(frame.agents) * static_cast<std::size_t>(samples - begin));
  const auto fbox = static_cast<float>(box), half_box = 0.5f * fbox;
  auto inside = [fbox](float x) { return x >= 0 && x <= fbox; };
  for (int agent = 0; agent < frame.agents; ++agent) {
    if (pick && static_cast<std::size_t>(agent) < pick->size() &&
        (*pick)[static_cast<std::size_t>(agent)] != want)
      continue;
    const float* w = frame.trail.data() +
                     static_cast<std::size_t>(agent) * static_cast<std::size_t>(samples) * 3;
    for (int s = begin; s + 1 < samples; ++s) {
      const float* a = w + static_cast<std::size_t>(s) * 3;
      const float* b = a + 3;
      const double age_p = (s == begin && cut_oldest) ? static_cast<double>(max_age)
                                                      : age[static_cast<std::size_t>(s)];
      const double age_q = age[static_cast<std::size_t>(s + 1)];
      // Nearly every segment joins two samples inside the cube less than L/2 apart per axis:
      // the straight segment between them is inside the (convex) cube, so it is drawn as it
      // is, bit for bit, without unwrapping.
      const bool plain = !(s == begin && cut_oldest) && inside(a[0]) && inside(a[1]) &&
                         inside(a[2]) && inside(b[0]) && inside(b[1]) && inside(b[2]) &&
                         std::abs(b[0] - a[0]) <= half_box && std::abs(b[1] - a[1]) <= half_box &&
                         std::abs(b[2] - a[2]) <= half_box;
      if (plain) {
        // A resting agent leaves nothing to draw (and a zero-length segment has no direction).
        if (a[0] == b[0] && a[1] == b[1] && a[2] == b[2]) continue;
        out.push_back({{a[0], a[1], a[2]},
                       {b[0], b[1], b[2]},
                       static_cast<float>(age_p),
                       static_cast<float>(age_q),
                       agent});
        continue;
      }
      // Otherwise unwrap b next to a by the minimum image, and cut where that leaves the cube.
      Vec3 p, q;
      for (unsigned k = 0; k < 3; ++k) {
        p[k] = a[k];
        double d = static_cast<double>(b[k]) - a[k];
        d -= box * std::round(d / box);
        q[k] = p[k] + d;
        if (s == begin && cut_oldest) p[k] += cut_fraction * d;
      }
      if (p == q) continue;
      append_pieces(p, q, age_p, age_q, box, agent, out);
    }
  }
}

bool pieces_meet(const TrailSegment& p, const TrailSegment& q) {
  if (p.agent != q.agent) return false;
  const float tolerance = 1e-5f * (1.0f + std::abs(p.b[0]) + std::abs(p.b[1]) + std::abs(p.b[2]));
  for (std::size_t k = 0; k < 3; ++k) {
    if (std::abs(p.b[k] - q.a[k]) > tolerance) return false;
  }
  return true;
}

void merge_subpixel_pieces(std::vector<TrailSegment>& segments, const glm::mat4& view_projection,
                           int width, int height, float tolerance_px, int max_merge) {
  const std::size_t count = segments.size();
  if (count < 2 || max_merge < 2) return;
  const float half_w = 0.5f * static_cast<float>(width), half_h = 0.5f * static_cast<float>(height);
  // Pixel position of a point; false when it is behind (or at) the eye plane.
  auto to_screen = [&](const std::array<float, 3>& p, glm::vec2& out) {
    const glm::vec4 c = view_projection * glm::vec4(p[0], p[1], p[2], 1.0f);
    if (!(c.w > 1e-6f)) return false;
    out = {half_w * (c.x / c.w), half_h * (c.y / c.w)};
    return true;
  };
  const float tol = 0.5f * tolerance_px;  // per axis: the square of side tolerance_px
  const float infinity = std::numeric_limits<float>::infinity();
  const auto limit = static_cast<std::size_t>(max_merge);
  std::size_t write = 0, anchor = 0;
  while (anchor < count) {
    const TrailSegment first = segments[anchor];
    glm::vec2 a;
    std::size_t last = anchor;  // the last piece merged into this one
    if (to_screen(first.a, a)) {
      // The merged piece from a runs at the screen velocity u = (end - a) / (its age span).
      // A joint q of age tau is dropped only if the piece passes within tol of it, per axis,
      // at that age: |q - a - (tau - age_a) u| <= tol, a square of side tolerance_px centred
      // on the piece's point (so at most 0.71 tolerance_px away). Each joint bounds u to a box;
      // their intersection [lo, hi] is kept, so each candidate end is tested in constant time.
      glm::vec2 lo(-infinity), hi(infinity);
      // The joint between `last` and `last + 1`, on screen; each merged piece's end becomes
      // the next joint, so every point is projected once.
      glm::vec2 b;
      const bool joint_visible = to_screen(segments[last].b, b);
      while (joint_visible && last + 1 < count && last + 1 - anchor < limit &&
             pieces_meet(segments[last], segments[last + 1])) {
        const glm::vec2 q = b - a;  // the joint to be dropped
        const float joint_span = segments[last].age_b - first.age_a;
        if (joint_span != 0) {
          const glm::vec2 u1 = (q - tol) / joint_span, u2 = (q + tol) / joint_span;
          lo = glm::max(lo, glm::min(u1, u2));
          hi = glm::min(hi, glm::max(u1, u2));
        } else if (!(std::abs(q.x) <= tol && std::abs(q.y) <= tol)) {
          break;
        }
        const TrailSegment& next = segments[last + 1];
        glm::vec2 end;
        if (!to_screen(next.b, end)) break;
        const float span = next.age_b - first.age_a;
        if (span == 0) break;
        const glm::vec2 u = (end - a) / span;
        if (!(u.x >= lo.x && u.x <= hi.x && u.y >= lo.y && u.y <= hi.y)) break;
        ++last;
        b = end;
      }
    }
    TrailSegment merged = first;
    merged.b = segments[last].b;
    merged.age_b = segments[last].age_b;
    segments[write++] = merged;
    anchor = last + 1;
  }
  segments.resize(write);
}

}  // namespace floc
