#include "render/gl_instances.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "render/color.h"
#include "render/colormap.h"
#include "render/theme.h"

namespace floc {

void check_frame_data(const FrameData& frame) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("FrameData: " + what); };
  if (!(frame.box > 0) || !std::isfinite(frame.box)) {
    fail("box must be positive and finite, got " + std::to_string(frame.box));
  }
  if (frame.agents < 0 || frame.samples < 0) {
    fail("agents and samples must be >= 0, got " + std::to_string(frame.agents) + " and " +
         std::to_string(frame.samples));
  }
  const auto n = static_cast<std::size_t>(frame.agents);
  const auto s = static_cast<std::size_t>(frame.samples);
  auto expect_size = [&](const char* name, std::size_t got, std::size_t expected,
                         const char* shape) {
    if (got != expected) {
      fail(std::string(name) + " has " + std::to_string(got) + " values but expected " + shape +
           " = " + std::to_string(expected));
    }
  };
  expect_size("trail", frame.trail.size(), n * s * 3, "agents x samples x 3");
  expect_size("trail_age", frame.trail_age.size(), s, "samples");
  expect_size("velocity", frame.velocity.size(), n * 3, "agents x 3");
  expect_size("history_e", frame.history_e.size(), frame.history_t.size(), "history_t's size");
}

float srgb_encode(float linear) {
  const float c = std::clamp(linear, 0.0f, 1.0f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.0f / 2.4f) - 0.055f;
}

std::vector<Rgb> agent_colors(const FrameData& frame, const RenderSettings& settings) {
  const auto n = static_cast<std::size_t>(std::max(frame.agents, 0));
  std::vector<Rgb> colors(n, settings.palette_color);
  if (settings.color_mode == ColorMode::kPalette) return colors;
  if (colors_by_quantity(settings.color_mode)) {
    // A frame built without the values (by hand) has every agent grey: no value.
    const ColorScale& scale = frame.color_scale;
    const double span = scale.hi - scale.lo;
    for (std::size_t i = 0; i < n; ++i) {
      const float v = i < frame.color_value.size() ? frame.color_value[i] : NAN;
      const float t = span != 0 ? static_cast<float>((v - scale.lo) / span) : 0.5f;
      colors[i] = colormap_color(settings.colormap, std::isfinite(v) ? t : NAN, settings.theme);
    }
    return colors;
  }
  const bool have_velocity = frame.velocity.size() >= 3 * n;
  for (std::size_t i = 0; i < n; ++i) {
    // Without velocities heading_color's zero-velocity grey is the honest answer.
    colors[i] = have_velocity ? heading_color(frame.velocity[3 * i], frame.velocity[3 * i + 1],
                                              frame.velocity[3 * i + 2], settings.theme)
                              : heading_color(0, 0, 0, settings.theme);
  }
  return colors;
}

namespace {

// Calls f(dx, dy, dz) for the 26 shifts of whole box lengths around the cube.
template <class F>
void each_image(float box, F&& f) {
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      for (int k = -1; k <= 1; ++k)
        if (i || j || k)
          f(Vec3f{static_cast<float>(i) * box, static_cast<float>(j) * box,
                  static_cast<float>(k) * box});
}

Vec3f shifted(const Vec3f& p, const Vec3f& d) {
  return {p[0] + d[0], p[1] + d[1], p[2] + d[2]};
}

// Images are drawn within this fraction of the box beyond each face: enough to see the
// structure continue across the faces, without images filling the space up to the camera.
constexpr float kImageMargin = 0.35f;

bool near_the_cube(const Vec3f& p, float box) {
  const float lo = -kImageMargin * box, hi = (1 + kImageMargin) * box;
  return p[0] >= lo && p[0] <= hi && p[1] >= lo && p[1] <= hi && p[2] >= lo && p[2] <= hi;
}

}  // namespace

void add_periodic_images(std::vector<HeadInstance>& heads, float box, const Rgb& background,
                         float fade) {
  const std::size_t n = heads.size();
  heads.reserve(5 * n);
  each_image(box, [&](const Vec3f& d) {
    for (std::size_t i = 0; i < n; ++i) {
      HeadInstance h = heads[i];
      h.centre = shifted(h.centre, d);
      if (!near_the_cube(h.centre, box)) continue;
      for (std::size_t c = 0; c < 3; ++c) h.color[c] += fade * (background[c] - h.color[c]);
      heads.push_back(h);
    }
  });
}

void add_periodic_images(std::vector<TrailInstance>& trails, float box, float fade) {
  const std::size_t n = trails.size();
  trails.reserve(5 * n);
  each_image(box, [&](const Vec3f& d) {
    for (std::size_t i = 0; i < n; ++i) {
      TrailInstance t = trails[i];
      if (!near_the_cube(shifted(t.start, d), box) && !near_the_cube(shifted(t.end, d), box))
        continue;
      t.prev = shifted(t.prev, d);
      t.start = shifted(t.start, d);
      t.end = shifted(t.end, d);
      t.next = shifted(t.next, d);
      t.fade[0] *= 1 - fade;
      t.fade[1] *= 1 - fade;
      trails.push_back(t);
    }
  });
}

float trail_alpha(float age, float max_age) {
  if (!(max_age > 0)) return 1.0f;
  const float fresh = std::clamp(1.0f - age / max_age, 0.0f, 1.0f);
  // Blending happens in display (sRGB) space, where a linear ramp already looks even.
  return fresh;
}

float trail_taper(float age, float max_age) {
  if (!(max_age > 0)) return 1.0f;
  const float fresh = std::clamp(1.0f - age / max_age, 0.0f, 1.0f);
  return 0.35f + 0.65f * fresh;
}

void build_trail_instances(const std::vector<TrailSegment>& segments,
                           const std::vector<Rgb>& colors, float max_age, float width_px,
                           std::vector<TrailInstance>& out) {
  out.clear();
  const std::size_t count = segments.size();
  out.resize(count);
  auto joined = [&](std::size_t i) {
    return i > 0 && i < count && pieces_meet(segments[i - 1], segments[i]);
  };
  const Rgb grey{0.6f, 0.6f, 0.6f};
  float start_age = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const TrailSegment& s = segments[i];
    TrailInstance& t = out[i];
    const bool from_previous = joined(i);
    // A joined piece starts exactly where the previous one ends, with the same age, so both
    // compute the same joint in the shader.
    t.start = from_previous ? segments[i - 1].b : s.a;
    start_age = from_previous ? segments[i - 1].age_b : s.age_a;
    t.prev = from_previous ? out[i - 1].start : t.start;
    t.end = s.b;
    t.next = joined(i + 1) ? segments[i + 1].b : s.b;
    const auto agent = static_cast<std::size_t>(s.agent);
    t.color = agent < colors.size() ? colors[agent] : grey;
    t.fade = {trail_alpha(start_age, max_age), trail_alpha(s.age_b, max_age),
              width_px * trail_taper(start_age, max_age), width_px * trail_taper(s.age_b, max_age)};
  }
}

void build_cube_lines(double box, const RenderSettings& settings, float pixel_scale,
                      std::vector<LineInstance>& out) {
  out.clear();
  const auto l = static_cast<float>(box);
  const Rgb c = frame_colors(settings).cube;
  if (settings.floor_grid) {
    // Ten cells a side, faint, thinner than the edges; the outermost lines are cube edges.
    constexpr int kCells = 10;
    const std::array<float, 4> grid{c[0], c[1], c[2], 0.16f};
    const float width = std::max(1.0f * pixel_scale, 0.75f);
    for (int i = 1; i < kCells; ++i) {
      const float x = l * static_cast<float>(i) / kCells;
      out.push_back({{x, 0, 0}, {x, l, 0}, grid, width});
      out.push_back({{0, x, 0}, {l, x, 0}, grid, width});
    }
  }
  // Edges stay at least one pixel wide and nearly opaque: the cube frames every frame.
  const std::array<float, 4> edge{c[0], c[1], c[2], 0.9f};
  const float width = std::max(1.5f * pixel_scale, 1.25f);
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Vec3f a{}, b{};
      a[static_cast<std::size_t>(u)] = b[static_cast<std::size_t>(u)] = (corner & 1) ? l : 0;
      a[static_cast<std::size_t>(v)] = b[static_cast<std::size_t>(v)] = (corner & 2) ? l : 0;
      b[static_cast<std::size_t>(axis)] = l;
      out.push_back({a, b, edge, width});
    }
  }
}

void build_head_instances(const FrameData& frame, const RenderSettings& settings,
                          const std::vector<Rgb>& colors, std::vector<HeadInstance>& out) {
  out.clear();
  if (settings.head_shape == HeadShape::kNone || frame.samples < 1) return;
  const auto n = static_cast<std::size_t>(std::max(frame.agents, 0));
  const auto s = static_cast<std::size_t>(frame.samples);
  if (frame.trail.size() < n * s * 3) return;
  const bool have_velocity = frame.velocity.size() >= 3 * n;
  const auto radius = static_cast<float>(settings.head_size * frame.box);
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = frame.trail.data() + (i * s + s - 1) * 3;
    HeadInstance& h = out[i];
    h.centre = {p[0], p[1], p[2]};
    h.direction = have_velocity ? Vec3f{frame.velocity[3 * i], frame.velocity[3 * i + 1],
                                        frame.velocity[3 * i + 2]}
                                : Vec3f{1, 0, 0};
    h.color = i < colors.size() ? colors[i] : settings.palette_color;
    h.radius = radius;
  }
}

std::vector<float> arrow_cone_mesh(int sides) {
  // Tip 2.2 radii ahead, base 0.8 behind: the cone's centre of area sits near the agent.
  constexpr float kTip = 2.2f, kBase = -0.8f;
  constexpr float kHeight = kTip - kBase;
  std::vector<float> mesh;
  auto vertex = [&](float x, float y, float z, float nx, float ny, float nz) {
    mesh.insert(mesh.end(), {x, y, z, nx, ny, nz});
  };
  const float slope = 1.0f / std::sqrt(kHeight * kHeight + 1.0f);
  for (int i = 0; i < sides; ++i) {
    const float t0 = 6.2831853f * static_cast<float>(i) / static_cast<float>(sides);
    const float t1 = 6.2831853f * static_cast<float>(i + 1) / static_cast<float>(sides);
    const float tm = 0.5f * (t0 + t1);
    const float c0 = std::cos(t0), s0 = std::sin(t0), c1 = std::cos(t1), s1 = std::sin(t1);
    // Side: smooth normals, the tip's normal taken mid-way between the two base vertices.
    vertex(c0, s0, kBase, kHeight * c0 * slope, kHeight * s0 * slope, slope);
    vertex(c1, s1, kBase, kHeight * c1 * slope, kHeight * s1 * slope, slope);
    vertex(0, 0, kTip, kHeight * std::cos(tm) * slope, kHeight * std::sin(tm) * slope, slope);
    // Base.
    vertex(0, 0, kBase, 0, 0, -1);
    vertex(c1, s1, kBase, 0, 0, -1);
    vertex(c0, s0, kBase, 0, 0, -1);
  }
  return mesh;
}

std::vector<float> unit_cube_faces() {
  std::vector<float> mesh;
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3, v = (axis + 2) % 3;
    for (float side : {0.0f, 1.0f}) {
      const float corners[6][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 0}, {1, 1}, {0, 1}};
      for (const auto& c : corners) {
        float p[3];
        p[axis] = side;
        p[u] = c[0];
        p[v] = c[1];
        mesh.insert(mesh.end(), {p[0], p[1], p[2]});
      }
    }
  }
  return mesh;
}

}  // namespace floc
