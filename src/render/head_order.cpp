#include "render/head_order.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

namespace floc {
namespace {

/// Bits first..last (inclusive) of a word, 0 <= first <= last < 64.
std::uint64_t bit_range(int first, int last) {
  const std::uint64_t upto_last =
      last == 63 ? ~std::uint64_t{0} : (std::uint64_t{1} << (last + 1)) - 1;
  return upto_last & ~((std::uint64_t{1} << first) - 1);
}

/// One bit per pixel of the frame, set where an opaque interior has been drawn.
class CoverageMask {
 public:
  CoverageMask(std::vector<std::uint64_t>& bits, int width, int height)
      : bits_(bits), width_(width), height_(height), words_((width + 63) / 64) {
    bits_.assign(static_cast<std::size_t>(words_) * static_cast<std::size_t>(height), 0);
  }
  int width() const { return width_; }
  int height() const { return height_; }

  /// True when every pixel of columns x0..x1 of row y is set (x0 <= x1, inside the frame).
  bool row_full(int y, int x0, int x1) const {
    const std::uint64_t* row = bits_.data() + static_cast<std::size_t>(y) * words_;
    for (int w = x0 >> 6; w <= x1 >> 6; ++w) {
      const std::uint64_t want = bit_range(w == x0 >> 6 ? x0 & 63 : 0, w == x1 >> 6 ? x1 & 63 : 63);
      if ((row[w] & want) != want) return false;
    }
    return true;
  }
  void set_row(int y, int x0, int x1) {
    std::uint64_t* row = bits_.data() + static_cast<std::size_t>(y) * words_;
    for (int w = x0 >> 6; w <= x1 >> 6; ++w)
      row[w] |= bit_range(w == x0 >> 6 ? x0 & 63 : 0, w == x1 >> 6 ? x1 & 63 : 63);
  }

 private:
  std::vector<std::uint64_t>& bits_;
  int width_, height_, words_;
};

/// How far the pixel positions computed here may be from the rasteriser's (its sub-pixel
/// snapping is 1/256 px on llvmpipe, 1/16 px or finer on GPUs), in pixels.
constexpr float kMargin = 0.1f;

/// False for a head too close to the eye (or behind it) to project, or clipped by the near
/// or far plane.
bool footprint_of(const HeadInstance& h, const HeadView& v, HeadFootprint& out) {
  const glm::vec4 c = v.view * glm::vec4(h.centre[0], h.centre[1], h.centre[2], 1.0f);
  const float depth = -c.z;
  if (!(depth > 1e-3f)) return false;
  const float ppm =
      v.orthographic ? v.pixels_per_metre_at_unit_depth : v.pixels_per_metre_at_unit_depth / depth;
  const glm::vec4 clip = v.projection * c;
  if (!(clip.w > 0)) return false;
  // A quad at or near the near or far plane may be clipped away whole: it hides nothing.
  if (!(std::abs(clip.z) < clip.w * (1 - 1e-4f))) return false;
  out.x = (clip.x / clip.w * 0.5f + 0.5f) * static_cast<float>(v.width);
  out.y = (clip.y / clip.w * 0.5f + 0.5f) * static_cast<float>(v.height);
  // head.frag draws opaque (coverage 1) where the ray passes within radius - 0.5 px of the
  // centre, and a pixel's ray passes the centre no farther than its point on the quad does.
  out.opaque = h.radius * ppm - 0.5f - kMargin;
  // It discards where the ray passes radius + 0.5 px or more from the centre. A ray through
  // point P of the quad passes it at no less than |P - C| depth / |P|, and |P| <= |C| +
  // |P - C|: so nothing is drawn farther than k |C| / (depth - k) from the centre on the quad,
  // k being radius + 0.5 px (m). Orthographic rays are parallel: k itself.
  const float k = h.radius + 0.5f / ppm;
  float reach = k;
  if (!v.orthographic) {
    if (!(depth > 2 * k)) return false;
    reach = k * glm::length(glm::vec3(c)) / (depth - k);
  }
  out.visible = reach * ppm + kMargin;
  // head.vert's quad reaches as far as the ray's k does, no farther than `visible`.
  out.point = 2 * (out.visible + 0.05f);
  // A head larger than a few frames is at the eye: kept as it is. (Every pixel bound of the
  // others then converts to int: a head that is not off the frame is within this of it.)
  if (!(out.visible <= 4.0f * static_cast<float>(v.width + v.height))) return false;
  return std::isfinite(out.x) && std::isfinite(out.y) && std::isfinite(out.visible) &&
         std::isfinite(out.point);
}

/// True when no pixel of the head shows: all off the frame, or all covered. head.frag
/// discards what lies farther than radius + 0.5 px from the centre along the ray, and off the
/// view axis a ray passes the centre at no less than its point's distance on the quad divided
/// by the stretch (|point| / depth), so the pixels that can show lie within `visible` of it.
bool hidden(const HeadFootprint& f, const CoverageMask& mask) {
  const float r = f.visible;
  const float y0 = std::floor(f.y - r - 0.5f), y1 = std::ceil(f.y + r - 0.5f);
  const float x0 = std::floor(f.x - r - 0.5f), x1 = std::ceil(f.x + r - 0.5f);
  if (x1 < 0 || y1 < 0 || x0 >= static_cast<float>(mask.width()) ||
      y0 >= static_cast<float>(mask.height()))
    return true;
  const int j0 = std::max(0, static_cast<int>(y0));
  const int j1 = std::min(mask.height() - 1, static_cast<int>(y1));
  // Most heads of a dense frame lie deep under others: their whole bounding square is
  // covered, which takes no more than a word or two per row to see.
  const int b0 = std::max(0, static_cast<int>(x0)),
            b1 = std::min(mask.width() - 1, static_cast<int>(x1));
  bool square = true;
  for (int j = j0; j <= j1 && square; ++j) square = mask.row_full(j, b0, b1);
  if (square) return true;
  for (int j = j0; j <= j1; ++j) {
    // The pixels of this row whose centres are within r of (x, y).
    const float dy = static_cast<float>(j) + 0.5f - f.y;
    if (std::abs(dy) > r) continue;
    const float half = std::sqrt(r * r - dy * dy);
    const int i0 = std::max(0, static_cast<int>(std::ceil(f.x - half - 0.5f)));
    const int i1 = std::min(mask.width() - 1, static_cast<int>(std::floor(f.x + half - 0.5f)));
    if (i0 <= i1 && !mask.row_full(j, i0, i1)) return false;
  }
  return true;
}

void mark_opaque(const HeadFootprint& f, CoverageMask& mask) {
  const float r = f.opaque;
  if (!(r >= 0.5f)) return;
  const int j0 = std::max(0, static_cast<int>(std::ceil(f.y - r - 0.5f)));
  const int j1 = std::min(mask.height() - 1, static_cast<int>(std::floor(f.y + r - 0.5f)));
  for (int j = j0; j <= j1; ++j) {
    const float dy = static_cast<float>(j) + 0.5f - f.y;
    const float half = std::sqrt(std::max(r * r - dy * dy, 0.0f));
    const int i0 = std::max(0, static_cast<int>(std::ceil(f.x - half - 0.5f)));
    const int i1 = std::min(mask.width() - 1, static_cast<int>(std::floor(f.x + half - 0.5f)));
    if (i0 <= i1) mask.set_row(j, i0, i1);
  }
}

}  // namespace

HeadOrder order_heads(std::vector<HeadInstance>& heads, const HeadView& v, bool cull,
                      HeadOrderScratch& s) {
  const std::size_t n = heads.size();
  // Each head's depth and place on the frame, in agent order (memory order: the sorted order
  // below visits them at random).
  s.key.resize(n);
  s.footprint.resize(n);
  s.projects.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 p(heads[i].centre[0], heads[i].centre[1], heads[i].centre[2]);
    s.key[i] = glm::dot(p - v.eye, v.forward);
    s.projects[i] = footprint_of(heads[i], v, s.footprint[i]) ? 1 : 0;
  }
  // Far to near, equal depths in agent order (so the order never depends on the sort): a
  // stable radix sort on keys that order as unsigned integers the way the floats order,
  // inverted for far first.
  s.index.resize(n);
  s.swap_index.resize(n);
  s.radix.resize(n);
  s.swap_radix.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, &s.key[i], sizeof bits);
    bits = (bits & 0x80000000u) ? ~bits : bits | 0x80000000u;  // ascending as unsigned
    s.radix[i] = ~bits;                                        // far (large key) first
    s.index[i] = static_cast<std::uint32_t>(i);
  }
  for (int shift = 0; shift < 32; shift += 11) {
    std::array<std::uint32_t, 2049> count{};
    for (std::size_t i = 0; i < n; ++i) ++count[((s.radix[i] >> shift) & 2047u) + 1];
    for (std::size_t d = 1; d < count.size(); ++d) count[d] += count[d - 1];
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t at = count[(s.radix[i] >> shift) & 2047u]++;
      s.swap_radix[at] = s.radix[i];
      s.swap_index[at] = s.index[i];
    }
    s.radix.swap(s.swap_radix);
    s.index.swap(s.swap_index);
  }
  // The footprints in drawing order, gathered in one pass of independent loads: the
  // near-to-far loop below then reads them in sequence (its scattered reads were a third of
  // its time at 10^5 heads).
  s.ordered.resize(n);
  s.ordered_projects.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    s.ordered[k] = s.footprint[s.index[k]];
    s.ordered_projects[k] = s.projects[s.index[k]];
  }
  s.keep.assign(n, 1);
  HeadOrder result;
  result.points = v.max_point_size > 1;
  CoverageMask mask(s.covered, cull ? v.width : 0, cull ? v.height : 0);
  const float w = static_cast<float>(v.width), h = static_cast<float>(v.height);
  // Near to far: a head is tested against the interiors of those drawn after it.
  for (std::size_t k = n; k-- > 0;) {
    const HeadFootprint& f = s.ordered[k];
    if (!s.ordered_projects[k]) {
      result.points = false;
      continue;
    }
    if (cull) {
      if (hidden(f, mask)) {
        s.keep[k] = 0;
        ++result.dropped;
        continue;
      }
      mark_opaque(f, mask);
    }
    const float half = 0.5f * f.point + 1.0f;  // a pixel of margin
    if (!(f.point <= v.max_point_size && f.x - half >= 0 && f.x + half <= w && f.y - half >= 0 &&
          f.y + half <= h))
      result.points = false;
  }
  s.sorted.clear();
  s.sorted.reserve(n - result.dropped);
  for (std::size_t k = 0; k < n; ++k)
    if (s.keep[k]) s.sorted.push_back(heads[s.index[k]]);
  heads.swap(s.sorted);
  return result;
}

}  // namespace floc
