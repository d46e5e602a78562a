// Tests src/render/renderer.cpp and egl_context.cpp on a real EGL context (Mesa's llvmpipe
// on machines without a GPU): golden images, the cube and background, the readback order,
// and the errors for a missing display or shader. Every suite is named *GLTest*, so
// `ctest -E GLTest` skips them on machines without EGL.
//
// Golden images live in tests/golden/. FLOC_UPDATE_GOLDEN=1 (re)writes them instead of
// comparing; a missing golden file fails. A failed comparison writes the actual image to
// <build>/golden_actual/<name>.png.

#include <gtest/gtest.h>

#include <tuple>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "record/image_compare.h"
#include "record/png_writer.h"
#include "render/camera.h"
#include "render/egl_context.h"
#include "render/frame_data.h"
#include "render/gl_functions.h"
#include "render/render_settings.h"
#include "render/renderer.h"
#include "render/theme.h"
#include "render/trail_geometry.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

constexpr int kWidth = 320, kHeight = 240;

/// Sets an environment variable for one scope and restores it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old, had_ = true;
    setenv(name, value, 1);
  }
  ~ScopedEnv() {
    if (had_) {
      setenv(name_.c_str(), old_.c_str(), 1);
    } else {
      unsetenv(name_.c_str());
    }
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_, old_;
  bool had_ = false;
};

/// Position of agent `i` at time `t` (unwrapped, m): straight lines, helices in several
/// planes, wiggles, and two agents that cross a face of the cube during their trail.
std::array<double, 3> path(int i, double t) {
  const double L = 50;
  switch (i) {
    case 0:
      return {10 + 4.0 * t, 12, 30};  // +x
    case 1:
      return {40, 12 - 3.5 * t, 18 - 1.0 * t};  // -y, sinking, leaves at y = 0
    case 2:
      return {30 - 3.0 * t, 40 - 2.0 * t, 10};  // -x -y
    case 3:
      return {20, 30, 8 + 4.0 * t};  // straight up
    case 4:
      return {25 + 7 * std::cos(0.9 * t), 25 + 7 * std::sin(0.9 * t), 25};  // xy circle
    case 5:
      return {15 + 5 * std::cos(-1.1 * t), 35, 35 + 5 * std::sin(-1.1 * t)};  // xz circle
    case 6:
      return {38, 20 + 6 * std::cos(0.7 * t), 30 + 6 * std::sin(0.7 * t)};  // yz circle
    case 7:
      return {10 + 5 * std::cos(1.3 * t), 10 + 5 * std::sin(1.3 * t), 38 + 0.8 * t};  // helix
    case 8:
      return {L - 9 + 5.0 * t, 22, 42};  // leaves through x = L
    case 9:
      return {33 + 1.5 * t, 14, L - 6 + 3.5 * t};  // leaves through z = L
    case 10:
      return {45 - 3.0 * t, 45, 20 + 3 * std::sin(1.7 * t)};  // wiggle, -x
    default:
      return {44 - 2.5 * t, 5 + 2.5 * t, 5 + 2 * std::sin(1.2 * t)};
  }
}

/// The test frame: 12 agents at L = 50 with 40 trail samples 0.1 s apart (the trail spans
/// t = 0 .. 3.9 s of each path, "now" is t = 3.9) and a 20-point E history. `samples` and
/// `dt` give other samplings of the same paths.
FrameData test_frame(int samples = 40, double dt = 0.1) {
  FrameData f;
  f.box = 50;
  f.agents = 12;
  f.samples = samples;
  f.time = 20;
  const double now = (f.samples - 1) * dt;
  for (int k = 0; k < f.samples; ++k) f.trail_age.push_back(static_cast<float>(now - k * dt));
  for (int i = 0; i < f.agents; ++i) {
    for (int k = 0; k < f.samples; ++k) {
      const auto p = path(i, k * dt);
      for (double c : p) {
        const double wrapped = c - f.box * std::floor(c / f.box);
        f.trail.push_back(static_cast<float>(wrapped));
      }
    }
    const auto a = path(i, now - 1e-3), b = path(i, now);
    for (int c = 0; c < 3; ++c) f.velocity.push_back(static_cast<float>((b[c] - a[c]) / 1e-3));
  }
  for (int k = 0; k < 20; ++k) {
    const double t = std::pow(10.0, 0.07 * k);  // 1 .. ~21 s, log spaced
    f.history_t.push_back(t);
    f.history_e.push_back(0.12 + 0.7 / (1 + std::exp(-(std::log(t) - 2.0) * 2.5)));
  }
  f.time = f.history_t.back();
  f.efficiency = f.history_e.back();
  f.heading = {0.6, 0.64, 0.48};
  f.parameters = {{"N", "12"}, {"v0", "5 m/s"}, {"L", "50 m"}, {"eta", "0.2"}};
  return f;
}

RenderSettings small_settings() {
  RenderSettings s;
  s.width = kWidth;
  s.height = kHeight;
  // 2 px at 1080p would be 0.44 px here: draw trails visibly at this small size.
  s.trail_width = 6;
  s.head_size = 0.02;
  s.camera.distance = 2.9;
  s.overlay.plot_t_max = 30;
  return s;
}

std::vector<std::uint8_t> render_one(EglContext& context, const FrameData& frame,
                                     const RenderSettings& settings, double movie_time = 0) {
  Renderer renderer(context, settings.width, settings.height, settings.samples);
  renderer.render(frame, settings, movie_time);
  std::vector<std::uint8_t> rgba;
  EXPECT_TRUE(renderer.read_pixels(rgba));
  return rgba;
}

/// Compares `rgba` with tests/golden/<name>.png: at most `max_difference` in any channel of
/// any pixel and at most `mean_difference` averaged over all channels (0..255 scale).
void expect_matches_golden(const std::string& name, const std::vector<std::uint8_t>& rgba,
                           int width, int height, int max_difference, double mean_difference) {
  const fs::path golden = fs::path(FLOC_SOURCE_DIR) / "tests" / "golden" / (name + ".png");
  if (const char* update = std::getenv("FLOC_UPDATE_GOLDEN");
      update && std::string(update) == "1") {
    write_png(golden.string(), width, height, rgba.data(), false);
    std::printf("wrote golden image %s\n", golden.c_str());
    return;
  }
  auto write_actual = [&] {
    const fs::path dir = fs::path(FLOC_BINARY_DIR) / "golden_actual";
    fs::create_directories(dir);
    write_png((dir / (name + ".png")).string(), width, height, rgba.data(), false);
    return (dir / (name + ".png")).string();
  };
  Image expected;
  try {
    expected = read_png(golden.string());
  } catch (const ImageError& e) {
    ADD_FAILURE() << "missing golden image " << golden << " (" << e.what()
                  << "; run with FLOC_UPDATE_GOLDEN=1 to create it); actual image written to "
                  << write_actual();
    return;
  }
  ASSERT_EQ(expected.width, width);
  ASSERT_EQ(expected.height, height);
  const ImageDifference d = compare_images(expected, Image{width, height, rgba});
  if (!within_tolerance(d, ImageTolerance{.max = max_difference, .mean = mean_difference})) {
    ADD_FAILURE() << name << ": max channel difference " << d.max << " (allowed " << max_difference
                  << "), mean " << d.mean << " (allowed " << mean_difference
                  << "); actual image written to " << write_actual();
  }
}

// Tolerances: llvmpipe is deterministic, so on one Mesa version the images match exactly.
// Other Mesa versions or GPUs rasterise edges, interpolate and round blending slightly
// differently: a few edge pixels may differ a lot (max 64 covers a half-covered 1 px line),
// the image as a whole very little (mean 1.0 of 255).
constexpr int kMaxDifference = 64;
constexpr double kMeanDifference = 1.0;

std::array<int, 4> pixel(const std::vector<std::uint8_t>& rgba, int width, int x, int y) {
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                         static_cast<std::size_t>(x)) *
                        4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

/// sRGB encoding of a linear channel, as the renderer's sRGB targets store it.
int srgb_byte(float linear) {
  const double c = linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1 / 2.4) - 0.055;
  return static_cast<int>(std::lround(std::clamp(c, 0.0, 1.0) * 255));
}

TEST(EglContextGLTest, CreatesOpenGL33CoreContext) {
  EglContext context;
  EXPECT_TRUE(context.gl_major() > 3 || (context.gl_major() == 3 && context.gl_minor() >= 3))
      << context.gl_version();
  EXPECT_TRUE(context.core_profile()) << context.gl_version();
  EXPECT_FALSE(context.vendor().empty());
  EXPECT_FALSE(context.renderer().empty());
  EXPECT_FALSE(context.platform().empty());
  std::printf("EGL %s, %s: %s | %s | %s\n", context.egl_version().c_str(),
              context.platform().c_str(), context.vendor().c_str(), context.renderer().c_str(),
              context.gl_version().c_str());
}

TEST(EglContextGLTest, NoDisplayGivesOneLineErrorWithInstallHint) {
  auto expect_clear_error = [](const std::string& device, const std::string& detail) {
    try {
      EglContext context(device);
      ADD_FAILURE() << "EglContext(\"" << device << "\") did not throw";
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.rfind("EGL: no usable display (", 0), 0u) << message;
      EXPECT_NE(message.find(detail), std::string::npos) << message;
      EXPECT_NE(message.find("install libegl1 libegl-mesa0 libgl1-mesa-dri"), std::string::npos)
          << message;
      EXPECT_NE(message.find("FLOC_EGL_DEVICE"), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  };
  expect_clear_error("none", "=none");
  try {
    EglContext context("999");
    ADD_FAILURE() << "device 999 did not throw";
  } catch (const std::invalid_argument& e) {  // devices listed: the index is the mistake
    const std::string message = e.what();
    EXPECT_NE(message.find("999 but there"), std::string::npos) << message;
    EXPECT_NE(
        message.find("(allowed: auto, software, surfaceless, default, none or an index below "),
        std::string::npos)
        << message;
    EXPECT_EQ(message.find("install"), std::string::npos) << message;
  } catch (const std::runtime_error& e) {  // none listed: then the installation is the question
    EXPECT_NE(std::string(e.what()).find("999 but eglQueryDevicesEXT found"), std::string::npos)
        << e.what();
  }
  {
    ScopedEnv env("FLOC_EGL_DEVICE", "none");
    expect_clear_error("", "FLOC_EGL_DEVICE=none");
  }
  try {
    EglContext context("gpu-please");
    ADD_FAILURE() << "an unknown device name did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("\"gpu-please\" is not auto, software"), std::string::npos)
        << e.what();
  }
}

TEST(EglContextGLTest, MovesToAnotherThread) {
  // Created here, released, then used (and released again) on a render thread.
  EglContext context;
  context.release_current();
  std::vector<std::uint8_t> rgba;
  std::string error;
  std::thread render_thread([&] {
    try {
      context.make_current();
      RenderSettings s = small_settings();
      s.background = {0, 0, 1};
      rgba = render_one(context, FrameData{}, s);
      context.release_current();
    } catch (const std::exception& e) {
      error = e.what();
    }
  });
  render_thread.join();
  ASSERT_EQ(error, "");
  ASSERT_FALSE(rgba.empty());
  EXPECT_EQ(pixel(rgba, kWidth, 0, 0)[2], 255);
  context.make_current();  // back here, for the destructor's tidy release
}

TEST(EglContextGLTest, SoftwareChoiceGivesAContext) {
  EglContext context("software");
  EXPECT_TRUE(context.platform() == "surfaceless" ||
              context.platform().find("software") != std::string::npos)
      << context.platform();
  EXPECT_TRUE(context.software()) << context.renderer();
}

TEST(RendererGLTest, MissingShaderGivesOneLineError) {
  EglContext context;
  ScopedEnv env("FLOC_SHADER_DIR", "/nonexistent/floc-shaders");
  try {
    Renderer renderer(context, 64, 64, 1);
    ADD_FAILURE() << "no error for a missing shader folder";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("shader file /nonexistent/floc-shaders/common.glsl not found"),
              std::string::npos)
        << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(RendererGLTest, BrokenShaderReportsTheInfoLog) {
  EglContext context;
  const fs::path dir = fs::path(FLOC_BINARY_DIR) / "test_scratch" / "render" / "broken_shaders";
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(FLOC_SHADER_DIR)) {
    fs::copy_file(entry.path(), dir / entry.path().filename());
  }
  std::ofstream(dir / "trail.frag") << "#version 330 core\nvoid main() { undefined_thing(); }\n";
  ScopedEnv env("FLOC_SHADER_DIR", dir.c_str());
  try {
    Renderer renderer(context, 64, 64, 1);
    ADD_FAILURE() << "no error for a shader that does not compile";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("GL: compiling " + (dir / "trail.frag").string() + " failed: "),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("undefined_thing"), std::string::npos) << message;  // the GL log
  }
}

TEST(RendererGLTest, BackgroundFillsCornersAndCubeEdgesAppear) {
  EglContext context;
  RenderSettings s = small_settings();
  s.background = {0.2f, 0.0f, 0.05f};
  s.cube_color = {0.0f, 1.0f, 0.0f};
  s.floor_grid = false;
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  FrameData empty;
  empty.box = 50;
  const std::vector<std::uint8_t> rgba = render_one(context, empty, s);
  ASSERT_EQ(rgba.size(), std::size_t{kWidth} * kHeight * 4);

  const std::array<int, 4> background{srgb_byte(0.2f), 0, srgb_byte(0.05f), 255};
  for (auto [x, y] :
       {std::pair{0, 0}, {kWidth - 1, 0}, {0, kHeight - 1}, {kWidth - 1, kHeight - 1}}) {
    const auto p = pixel(rgba, kWidth, x, y);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(p[c], background[c], 1) << "corner " << x << "," << y;
  }

  // Every projected cube corner has an edge pixel (green, nearly opaque) right next to it.
  const Camera camera = make_camera(s.camera, empty.box, kWidth, kHeight, 0);
  int corners_seen = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec3 world((corner & 1) ? 50.0f : 0.0f, (corner & 2) ? 50.0f : 0.0f,
                          (corner & 4) ? 50.0f : 0.0f);
    const glm::vec3 at = camera.to_pixels(world);
    ASSERT_TRUE(at.x >= 2 && at.x < kWidth - 2 && at.y >= 2 && at.y < kHeight - 2)
        << "corner " << corner << " projects outside the frame: " << at.x << "," << at.y;
    int best_green = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const auto p =
            pixel(rgba, kWidth, static_cast<int>(at.x) + dx, static_cast<int>(at.y) + dy);
        if (p[0] < 120) best_green = std::max(best_green, p[1]);
      }
    }
    EXPECT_GT(best_green, 200) << "no cube edge at corner " << corner;
    corners_seen += best_green > 200;
  }
  EXPECT_EQ(corners_seen, 8);
}

// Both readback paths: pixel buffer objects (what a GPU uses) and straight into memory (what
// llvmpipe uses); FLOC_READBACK forces one.
class ReadbackGLTest : public ::testing::TestWithParam<const char*> {};

TEST_P(ReadbackGLTest, ReturnsFramesInRenderOrder) {
  ScopedEnv readback("FLOC_READBACK", GetParam());
  EglContext context;
  RenderSettings s = small_settings();
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  s.floor_grid = false;
  FrameData empty;
  empty.box = 50;
  Renderer renderer(context, kWidth, kHeight, 4);
  const std::array<std::array<float, 3>, 4> colours{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}}};
  std::vector<std::uint8_t> rgba;
  auto corner_colour = [&] { return pixel(rgba, kWidth, 0, 0); };
  auto expect_colour = [&](const std::array<float, 3>& c, const char* when) {
    const auto p = corner_colour();
    EXPECT_EQ(p[0], srgb_byte(c[0])) << when;
    EXPECT_EQ(p[1], srgb_byte(c[1])) << when;
    EXPECT_EQ(p[2], srgb_byte(c[2])) << when;
  };

  EXPECT_FALSE(renderer.read_pixels(rgba));  // nothing queued yet
  EXPECT_FALSE(renderer.pixels_ready());
  // The pipelined pattern: render k+1, then take k.
  s.background = colours[0];
  renderer.render(empty, s, 0);
  s.background = colours[1];
  renderer.render(empty, s, 0);
  EXPECT_EQ(renderer.pending(), 2);
  ASSERT_TRUE(renderer.read_pixels(rgba));
  expect_colour(colours[0], "frame 0 after rendering frame 1");
  s.background = colours[2];
  renderer.render(empty, s, 0);
  ASSERT_TRUE(renderer.read_pixels(rgba));
  expect_colour(colours[1], "frame 1 after rendering frame 2");

  // Fill the ring; one more is refused rather than silently dropped.
  s.background = colours[3];
  renderer.render(empty, s, 0);
  renderer.render(empty, s, 0);
  EXPECT_EQ(renderer.pending(), Renderer::kReadbackRing);
  EXPECT_THROW(renderer.render(empty, s, 0), std::logic_error);

  // Frame 2 was copied out when frame 3 was rendered: its copy completes by itself.
  bool ready = false;
  for (int i = 0; i < 200 && !(ready = renderer.pixels_ready()); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_TRUE(ready);

  std::vector<std::vector<std::uint8_t>> rest;
  renderer.finish(rest);
  ASSERT_EQ(rest.size(), 3u);
  rgba = rest[0];
  expect_colour(colours[2], "frame 2 from finish()");
  rgba = rest[2];
  expect_colour(colours[3], "frame 4 from finish()");
  EXPECT_EQ(renderer.pending(), 0);
}

// Every GL object the renderer makes goes with it, with frames still queued and after its
// targets were reallocated. Names are counted by kind in the renderer's own context, which has
// no other objects.
TEST_P(ReadbackGLTest, DestroyingTheRendererDeletesEveryGlObject) {
  ScopedEnv readback("FLOC_READBACK", GetParam());
  EglContext context;
  const GlFunctions& gl = gl_functions();
  const std::array<const char*, 7> kinds{"buffers",       "vertex arrays", "framebuffers",
                                         "renderbuffers", "textures",      "programs",
                                         "shaders"};
  auto objects = [&] {
    std::array<int, 7> count{};
    for (GLuint name = 1; name <= 1024; ++name) {
      count[0] += gl.IsBuffer(name);
      count[1] += gl.IsVertexArray(name);
      count[2] += gl.IsFramebuffer(name);
      count[3] += gl.IsRenderbuffer(name);
      count[4] += gl.IsTexture(name);
      count[5] += gl.IsProgram(name);
      count[6] += gl.IsShader(name);
    }
    return count;
  };
  {
    Renderer renderer(context, kWidth, kHeight, 4);
    RenderSettings s = small_settings();
    renderer.render(test_frame(), s, 0);
    s.width = 160;
    s.height = 100;
    s.samples = 1;
    renderer.render(test_frame(), s, 0);
    renderer.render(test_frame(), s, 0);
    EXPECT_EQ(renderer.pending(), 3);
    // Shaders are left out: once attached, they are deleted with their program.
    const std::array<int, 7> alive = objects();
    for (std::size_t k = 0; k + 1 < kinds.size(); ++k) EXPECT_GT(alive[k], 0) << kinds[k];
  }
  // The last program drawn with stays in use, only flagged for deletion, until another is.
  gl.UseProgram(0);
  const std::array<int, 7> left = objects();
  for (std::size_t k = 0; k < kinds.size(); ++k) EXPECT_EQ(left[k], 0) << kinds[k];
  check_gl(gl, "counting GL objects");
}

INSTANTIATE_TEST_SUITE_P(Paths, ReadbackGLTest, ::testing::Values("pbo", "direct"),
                         [](const ::testing::TestParamInfo<const char*>& param_info) {
                           return std::string(param_info.param);
                         });

TEST(RendererGLTest, RejectsInconsistentFrameDataBeforeDrawing) {
  EglContext context;
  Renderer renderer(context, 64, 64, 1);
  RenderSettings s = small_settings();
  s.width = s.height = 64;
  FrameData frame = test_frame();
  frame.trail.pop_back();
  EXPECT_THROW(renderer.render(frame, s, 0), std::invalid_argument);
  EXPECT_EQ(renderer.pending(), 0);
  renderer.render(test_frame(), s, 0);  // and it still renders afterwards
  EXPECT_EQ(renderer.pending(), 1);
}

TEST(RendererGLTest, FollowsFrameSizeChangesInSettings) {
  EglContext context;
  RenderSettings s = small_settings();
  Renderer renderer(context, kWidth, kHeight, 4);
  const FrameData frame = test_frame();
  renderer.render(frame, s, 0);
  s.width = 160;
  s.height = 100;
  s.samples = 1;
  renderer.render(frame, s, 0);  // the first frame is still queued at its own size
  EXPECT_EQ(renderer.width(), 160);
  EXPECT_EQ(renderer.samples(), 1);
  std::vector<std::uint8_t> rgba;
  int w = 0, h = 0;
  ASSERT_TRUE(renderer.read_pixels(rgba, &w, &h));
  EXPECT_EQ(w, kWidth);
  EXPECT_EQ(h, kHeight);
  EXPECT_EQ(rgba.size(), std::size_t{kWidth} * kHeight * 4);
  ASSERT_TRUE(renderer.read_pixels(rgba, &w, &h));
  EXPECT_EQ(w, 160);
  EXPECT_EQ(h, 100);
  EXPECT_EQ(rgba.size(), std::size_t{160} * 100 * 4);
}

TEST(RendererGLTest, TrailJointsShowNoBeads) {
  // One agent moving along +x in a top view, its trail made of 60 short pieces: along the
  // centre line the trail must brighten steadily towards the head. Overlapping quads at the
  // joints would add alpha twice and show as bright beads.
  EglContext context;
  RenderSettings s = small_settings();
  s.camera.projection = Projection::kOrthographic;
  s.camera.elevation = 90;
  s.camera.azimuth = 0;
  s.head_shape = HeadShape::kNone;
  s.color_mode = ColorMode::kPalette;
  s.palette_color = {1, 1, 1};
  s.background = {0, 0, 0};
  s.floor_grid = false;
  s.trail_tolerance = 0;  // keep all 60 pieces: the joints are what is tested
  s.cube_color = {0, 0, 0};
  s.trail_width = 12;
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  FrameData f;
  f.box = 50;
  f.agents = 1;
  f.samples = 61;
  for (int k = 0; k < f.samples; ++k) {
    f.trail_age.push_back(static_cast<float>((f.samples - 1 - k) * 0.05));
    // A slight wave, so the joints have real miters; small enough to stay on one row.
    const auto kf = static_cast<float>(k);
    f.trail.insert(f.trail.end(), {8.0f + 0.55f * kf, 25.0f + 0.02f * std::sin(0.9f * kf), 25.0f});
  }
  f.velocity = {11, 0, 0};
  const std::vector<std::uint8_t> rgba = render_one(context, f, s);
  const Camera camera = make_camera(s.camera, f.box, kWidth, kHeight, 0);
  const glm::vec3 tail = camera.to_pixels({8.0f + 0.55f * 2, 25, 25});
  const glm::vec3 head = camera.to_pixels({8.0f + 0.55f * 59, 25, 25});
  const int y = static_cast<int>(tail.y);
  ASSERT_LT(tail.x, head.x);
  int previous = 0, rises = 0;
  for (int x = static_cast<int>(tail.x); x <= static_cast<int>(head.x); ++x) {
    const int v = pixel(rgba, kWidth, x, y)[0];
    EXPECT_GE(v, previous - 1) << "the trail darkens at x = " << x;
    rises += v > previous;
    previous = v;
  }
  EXPECT_GT(rises, 20);  // it does fade in: the check above is not vacuous
  EXPECT_GT(previous, 200);
}

TEST(RendererGLTest, CameraInsideTheCubeStillRenders) {
  // Trails then pass beside and behind the eye: the near-plane clipping in the shaders must
  // keep them from smearing across the frame.
  EglContext context;
  RenderSettings s = small_settings();
  s.camera.distance = 0.2;
  const std::vector<std::uint8_t> rgba = render_one(context, test_frame(), s);
  ASSERT_EQ(rgba.size(), std::size_t{kWidth} * kHeight * 4);
  std::size_t lit = 0;
  for (std::size_t i = 0; i < rgba.size(); i += 4) lit += rgba[i] + rgba[i + 1] + rgba[i + 2] > 400;
  EXPECT_LT(lit, rgba.size() / 4 / 4) << "a quarter of the frame is bright: smeared geometry?";
}

/// How two frames of the test size differ (compare_images, as `floc compare` and the golden
/// images use it).
ImageDifference compare_frames(const std::vector<std::uint8_t>& a,
                               const std::vector<std::uint8_t>& b) {
  return compare_images(Image{kWidth, kHeight, a}, Image{kWidth, kHeight, b});
}

TEST(RendererGLTest, ShaderAntialiasingLeavesLittleForMsaa) {
  // Trails, lines and heads are anti-aliased in their shaders, so on a software rasteriser,
  // where 4x MSAA costs several times the frame time, samples = 1 loses little. This pins
  // that down (arrow heads, whose cone edges only MSAA smooths, are not in this scene).
  EglContext context;
  RenderSettings s = small_settings();
  s.samples = 4;
  const std::vector<std::uint8_t> msaa = render_one(context, test_frame(), s);
  s.samples = 1;
  const std::vector<std::uint8_t> plain = render_one(context, test_frame(), s);
  ASSERT_EQ(msaa.size(), plain.size());
  const ImageDifference d = compare_frames(msaa, plain);
  std::printf("4x MSAA vs none: mean difference %.3f, max %d (of 255)\n", d.mean, d.max);
  EXPECT_LT(d.mean, 0.5);
}

TEST(RendererGLTest, TrailLevelOfDetailLooksTheSameWithFarFewerPieces) {
  // 400 samples of the same 3.9 s: most pieces are a fraction of a pixel long here. Merging
  // them (render.trail_tolerance) must not change the picture visibly.
  EglContext context;
  RenderSettings s = small_settings();
  s.samples = 1;
  const FrameData dense = test_frame(400, 0.39 / 40);
  s.trail_tolerance = 0;
  const std::vector<std::uint8_t> exact = render_one(context, dense, s);
  s.trail_tolerance = 0.25;
  const std::vector<std::uint8_t> merged = render_one(context, dense, s);
  ASSERT_EQ(exact.size(), merged.size());
  const ImageDifference d = compare_frames(exact, merged);
  const long visible = d.channels_above(16);
  std::printf(
      "trail level of detail vs every piece: mean difference %.4f, max %d (of 255), "
      "%ld channels differ by more than 16\n",
      d.mean, d.max, visible);
  // Measured: mean 0.011, max 22, 6 channels above 16 (480 pieces become 15).
  EXPECT_LT(d.mean, 0.05);
  EXPECT_LE(visible, 12);
  // And it does merge: the same segments, counted as the renderer builds them.
  std::vector<TrailSegment> segments;
  build_trail_segments(dense, 0.39f, segments);
  const std::size_t before = segments.size();
  const Camera camera = make_camera(s.camera, dense.box, s.width, s.height, 0);
  merge_subpixel_pieces(segments, camera.projection * camera.view, s.width, s.height, 0.25f);
  std::printf("pieces: %zu -> %zu\n", before, segments.size());
  EXPECT_LT(segments.size() * 4, before);
}

/// A dense flock for the head order tests: `n` agents at random in a 50 m cube, no trails.
FrameData crowd(int n, unsigned seed) {
  FrameData f;
  f.box = 50;
  f.agents = n;
  f.samples = 1;
  f.time = 1;
  f.trail_age = {0};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> at(0, 50), heading(-1, 1);
  for (int i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) f.trail.push_back(at(rng));
    for (int c = 0; c < 3; ++c) f.velocity.push_back(5 * heading(rng));
  }
  return f;
}

// Heads that nothing of would show are left out, and the others drawn as points where they
// fit the frame (head_order.h): neither may change what is seen. Leaving heads out changes no
// pixel at all; points move a pixel's colour by at most 2 of 255 (the same sphere, its pixels'
// positions found by a different path). Views where heads cross the frame's edge or come
// close to the eye, and multisampled frames, draw quads, and must equal them exactly.
TEST(RendererGLTest, LeavingHiddenHeadsOutAndPointsChangeNothingSeen) {
  EglContext context;
  struct View {
    const char* name;
    RenderSettings s;
    bool quads = false;  // heads cross the frame's edge, or multisampling
  };
  std::vector<View> views;
  RenderSettings base = small_settings();
  base.samples = 1;
  base.overlay.plot = base.overlay.text = base.overlay.legend = false;
  views.push_back({"perspective", base});
  RenderSettings ortho = base;
  ortho.camera.projection = Projection::kOrthographic;
  views.push_back({"orthographic", ortho});
  RenderSettings disc = base;
  disc.head_shape = HeadShape::kDisc;
  views.push_back({"discs", disc});
  RenderSettings images = base;
  images.images = true;
  views.push_back({"periodic images", images, true});
  RenderSettings close = base;
  close.camera.distance = 0.6;  // inside the cube: heads cross the edges and pass the eye
  views.push_back({"close", close, true});
  RenderSettings msaa = base;
  msaa.samples = 4;
  views.push_back({"4x MSAA", msaa, true});
  // Small heads and the eye inside the cube, one head just in front of the eye: nearer than
  // the near plane, it is clipped away, and must not hide the heads behind it.
  RenderSettings near_plane = base;
  near_plane.head_size = 0.003;
  near_plane.camera.distance = 0.6;
  views.push_back({"a head nearer than the near plane", near_plane, true});
  FrameData frame = crowd(3000, 7);
  {
    const Camera camera = make_camera(near_plane.camera, frame.box, base.width, base.height, 0);
    const glm::vec3 p = camera.eye + 0.008f * static_cast<float>(frame.box) * camera.forward;
    for (int c = 0; c < 3; ++c) frame.trail.push_back(p[c]);
    for (int c = 0; c < 3; ++c) frame.velocity.push_back(1);
    ++frame.agents;
  }
  for (const View& v : views) {
    std::vector<std::uint8_t> every, culled, points;
    {
      ScopedEnv cull("FLOC_HEAD_CULL", "off"), quads("FLOC_HEAD_POINTS", "off");
      every = render_one(context, frame, v.s);
    }
    {
      ScopedEnv quads("FLOC_HEAD_POINTS", "off");
      culled = render_one(context, frame, v.s);
    }
    points = render_one(context, frame, v.s);
    ASSERT_EQ(every.size(), culled.size());
    EXPECT_TRUE(every == culled) << v.name << ": leaving hidden heads out changed pixels";
    const ImageDifference d = compare_frames(every, points);
    std::printf("%s: points vs quads: max difference %d, mean %.4f\n", v.name, d.max, d.mean);
    EXPECT_LE(d.max, 2) << v.name;
    if (v.quads) {
      EXPECT_TRUE(every == points) << v.name << ": quads expected";
    } else {
      EXPECT_GT(d.differing, 0) << v.name << ": points expected";
    }
  }
}

// [[overlay.labels]]: a label shows from its `from` to its `to` (simulated s), in its corner
// or up and to the right of its agent's head. Pixels are compared with the same frame drawn
// without labels, so whatever differs is a label's.
TEST(RendererGLTest, LabelsShowBetweenTheirTimesInACornerOrByTheirAgent) {
  EglContext context;
  RenderSettings plain = small_settings();
  plain.samples = 1;
  plain.overlay.plot = plain.overlay.text = plain.overlay.legend = false;
  RenderSettings labelled = plain;
  OverlayLabel corner{"LABEL", 10, 30, Corner::kBottomLeft, -1};
  OverlayLabel pinned{"PIN", 0, 1e300, Corner::kBottomLeft, 4};
  OverlayLabel late{"LATE", 25, 1e300, Corner::kTopRight, -1};
  labelled.overlay.labels = {corner, pinned, late};
  FrameData frame = test_frame();  // t = 20
  // Where each pixel differs from the frame without labels, in a box of the frame.
  auto differs_in = [&](const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b,
                        int x0, int y0, int x1, int y1) {
    int count = 0;
    for (int y = std::max(y0, 0); y < std::min(y1, kHeight); ++y)
      for (int x = std::max(x0, 0); x < std::min(x1, kWidth); ++x)
        for (int c = 0; c < 3; ++c)
          if (pixel(a, kWidth, x, y)[c] != pixel(b, kWidth, x, y)[c]) {
            ++count;
            break;
          }
    return count;
  };
  const std::vector<std::uint8_t> without = render_one(context, frame, plain);
  const std::vector<std::uint8_t> with = render_one(context, frame, labelled);
  const int all = differs_in(with, without, 0, 0, kWidth, kHeight);
  // The corner label, bottom left.
  const int bottom_left = differs_in(with, without, 0, kHeight * 3 / 4, kWidth / 3, kHeight);
  EXPECT_GT(bottom_left, 30);
  // The pinned one: just up and to the right of agent 4's head.
  const Camera camera = make_camera(plain.camera, frame.box, kWidth, kHeight, 0, frame.time);
  const std::size_t s = static_cast<std::size_t>(frame.samples);
  const float* q = frame.trail.data() + (4 * s + s - 1) * 3;
  const glm::vec3 head = camera.to_pixels(glm::vec3(q[0], q[1], q[2]));
  const int px = static_cast<int>(head.x), py = static_cast<int>(head.y);
  const int by_agent = differs_in(with, without, px, py - kHeight / 6, px + kWidth / 4, py + 1);
  EXPECT_GT(by_agent, 20) << "agent 4 at " << px << ", " << py;
  // Nothing else: "LATE" starts after this frame.
  EXPECT_EQ(all, bottom_left + by_agent);
  EXPECT_EQ(differs_in(with, without, kWidth * 2 / 3, 0, kWidth, kHeight / 4), 0);
  // After the corner label's `to` only the pinned one is left.
  frame.time = 30;
  const std::vector<std::uint8_t> after = render_one(context, frame, labelled);
  const std::vector<std::uint8_t> after_plain = render_one(context, frame, plain);
  EXPECT_EQ(differs_in(after, after_plain, 0, kHeight * 3 / 4, kWidth / 3, kHeight), 0);
  EXPECT_GT(differs_in(after, after_plain, kWidth * 2 / 3, 0, kWidth, kHeight / 4), 20)
      << "LATE, top right, from t = 25";
}

// Golden images. They are the product's face: view them after an update.

TEST(RendererGLTest, GoldenPerspectiveWithOverlay) {
  EglContext context;
  const RenderSettings s = small_settings();  // defaults: 4x MSAA, spheres, heading colours
  expect_matches_golden("perspective_overlay", render_one(context, test_frame(), s), kWidth,
                        kHeight, kMaxDifference, kMeanDifference);
}

TEST(RendererGLTest, GoldenOrthographicTopPalette) {
  EglContext context;
  RenderSettings s = small_settings();
  s.camera.projection = Projection::kOrthographic;
  s.camera.elevation = 90;
  s.camera.azimuth = 0;
  s.color_mode = ColorMode::kPalette;
  s.head_shape = HeadShape::kDisc;
  s.cube_faces = true;
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  expect_matches_golden("orthographic_top_palette", render_one(context, test_frame(), s), kWidth,
                        kHeight, kMaxDifference, kMeanDifference);
}

TEST(RendererGLTest, GoldenArrowsOrbitNoMsaa) {
  EglContext context;
  RenderSettings s = small_settings();
  s.samples = 1;
  s.head_shape = HeadShape::kArrow;
  s.head_size = 0.025;
  s.floor_grid = false;
  s.camera.orbit_rate = 10;  // 10 degrees per second of movie: azimuth 35 + 40
  s.camera.elevation = 12;
  s.overlay.text = false;
  s.overlay.plot_time_axis = TimeAxis::kLinear;
  expect_matches_golden("arrows_orbit_no_msaa", render_one(context, test_frame(), s, 4.0), kWidth,
                        kHeight, kMaxDifference, kMeanDifference);
}

// The print theme: white paper, dark ink, no panels; the dark theme's panels are there.
TEST(RendererGLTest, PrintThemeIsDarkInkOnWhiteWithoutPanels) {
  EglContext context;
  RenderSettings s = small_settings();
  s.width = 640;
  s.height = 360;
  auto darkest_in_text_block = [&](const std::vector<std::uint8_t>& rgba) {
    int darkest = 255;
    for (int y = 10; y < 120; ++y)
      for (int x = 10; x < 100; ++x)
        darkest = std::min(darkest, static_cast<int>(pixel(rgba, 640, x, y)[1]));
    return darkest;
  };
  s.theme = Theme::kPrint;
  const auto print = render_one(context, test_frame(), s);
  EXPECT_EQ(pixel(print, 640, 0, 0), (std::array<int, 4>{255, 255, 255, 255}));
  EXPECT_EQ(pixel(print, 640, 12, 12), (std::array<int, 4>{255, 255, 255, 255}));  // no panel
  EXPECT_LT(darkest_in_text_block(print), 60);  // the text block's ink
  s.theme = Theme::kDark;
  const auto dark = render_one(context, test_frame(), s);
  const auto corner = pixel(dark, 640, 0, 0), panel = pixel(dark, 640, 12, 12);
  EXPECT_LT(corner[1], 40);
  EXPECT_NE(panel, corner);  // the panel, darker than the background
  // A colour the scene gives wins over the theme's.
  s.theme = Theme::kPrint;
  s.background = Rgb{0.2f, 0.0f, 0.05f};
  EXPECT_EQ(pixel(render_one(context, test_frame(), s), 640, 0, 0),
            (std::array<int, 4>{srgb_byte(0.2f), 0, srgb_byte(0.05f), 255}));
}

TEST(RendererGLTest, GoldenPrintTheme) {
  EglContext context;
  RenderSettings s = small_settings();
  s.width = 640;
  s.height = 360;
  s.trail_width = 4;
  s.theme = Theme::kPrint;
  expect_matches_golden("print_theme_640x360", render_one(context, test_frame(), s), 640, 360,
                        kMaxDifference, kMeanDifference);
}

// Colour by a quantity, one golden per colormap: heads and trails coloured by the values the
// frame carries (one agent without a value, grey), the colour bar with the scale's ends.
TEST(RendererGLTest, GoldenColourByQuantityPerColormap) {
  EglContext context;
  const std::array<std::tuple<Colormap, ColorMode, const char*>, 4> cases{{
      {Colormap::kViridis, ColorMode::kZ, "color_z_viridis"},
      {Colormap::kCividis, ColorMode::kLocalOrder, "color_order_cividis"},
      {Colormap::kMagma, ColorMode::kSpeed, "color_speed_magma"},
      {Colormap::kCoolwarm, ColorMode::kNearest, "color_nearest_coolwarm"},
  }};
  // Each on both themes: the print theme's colour bar, ink and the maps' ends on white.
  for (const Theme theme : {Theme::kDark, Theme::kPrint})
    for (const auto& [map, mode, name] : cases) {
      FrameData frame = test_frame();
      frame.color_value.resize(static_cast<std::size_t>(frame.agents));
      for (std::size_t i = 0; i < frame.color_value.size(); ++i)
        frame.color_value[i] = static_cast<float>(i) / 11.0f * 8.0f - 1.0f;
      frame.color_value[3] = NAN;
      frame.color_scale = {"quantity (unit)", -1, 7, "range of this frame"};
      RenderSettings s = small_settings();
      s.theme = theme;
      s.color_mode = mode;
      s.colormap = map;
      s.overlay.text = false;
      expect_matches_golden(std::string(name) + (theme == Theme::kPrint ? "_print" : ""),
                            render_one(context, frame, s), kWidth, kHeight, kMaxDifference,
                            kMeanDifference);
    }
}

// Highlighted agents and the one-colour palette, on both themes: agent 0 and 5 at full
// strength with the whole trail, the others faded with a shorter one.
TEST(RendererGLTest, GoldenHighlightsAndPalettePerTheme) {
  EglContext context;
  for (const Theme theme : {Theme::kDark, Theme::kPrint})
    for (const bool palette : {false, true}) {
      FrameData frame = test_frame();
      frame.highlighted.assign(static_cast<std::size_t>(frame.agents), 0);
      frame.highlighted[0] = frame.highlighted[5] = 1;
      frame.others_trail = 0.5f;
      RenderSettings s = small_settings();
      s.theme = theme;
      s.others_alpha = 0.3;
      if (palette) s.color_mode = ColorMode::kPalette;
      s.overlay.text = false;
      const std::string name = std::string("highlight_") + (palette ? "palette" : "heading") +
                               (theme == Theme::kPrint ? "_print" : "_dark");
      expect_matches_golden(name, render_one(context, frame, s), kWidth, kHeight, kMaxDifference,
                            kMeanDifference);
    }
}

// render.images = 1: heads appear outside the cube, where without images there is only the
// background.
TEST(RendererGLTest, PeriodicImagesFillTheViewAroundTheCube) {
  EglContext context;
  RenderSettings s = small_settings();
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  s.camera.distance = 5;
  s.head_size = 0.04;
  // The cube's outline on the frame: its corners' pixel box, and a pixel more.
  const Camera camera = make_camera(s.camera, 50, kWidth, kHeight, 0);
  float x0 = 1e9f, x1 = -1e9f, y0 = 1e9f, y1 = -1e9f;
  for (int c = 0; c < 8; ++c) {
    const glm::vec3 p =
        camera.to_pixels({(c & 1) ? 50.0f : 0.0f, (c & 2) ? 50.0f : 0.0f, (c & 4) ? 50.0f : 0.0f});
    x0 = std::min(x0, p.x - 2), x1 = std::max(x1, p.x + 2);
    y0 = std::min(y0, p.y - 2), y1 = std::max(y1, p.y + 2);
  }
  auto lit_outside = [&](const std::vector<std::uint8_t>& rgba) {
    int lit = 0;
    const auto bg = pixel(rgba, kWidth, 0, 0);
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const auto fx = static_cast<float>(x), fy = static_cast<float>(y);
        if ((fx < x0 || fx > x1 || fy < y0 || fy > y1) && pixel(rgba, kWidth, x, y) != bg) ++lit;
      }
    return lit;
  };
  const int without = lit_outside(render_one(context, test_frame(), s));
  s.images = 1;
  const int with = lit_outside(render_one(context, test_frame(), s));
  EXPECT_EQ(without, 0);
  EXPECT_GT(with, 100);
}

// render.highlight: the highlighted agent keeps its whole trail at full strength, the others'
// trails are shorter and fainter and their heads fade: fewer pixels stand out, and those of
// the highlighted agent's oldest trail stay.
TEST(RendererGLTest, HighlightedAgentsStandOutAndTheOthersFade) {
  EglContext context;
  RenderSettings s = small_settings();
  s.overlay.plot = s.overlay.text = s.overlay.legend = false;
  s.floor_grid = false;
  s.cube_color = frame_colors(s).background;  // only the agents stand out
  FrameData frame = test_frame();
  const auto plain = render_one(context, frame, s);
  frame.highlighted.assign(static_cast<std::size_t>(frame.agents), 0);
  frame.highlighted[0] = 1;
  frame.others_trail = 0.5f;
  s.others_alpha = 0.25;
  const auto picked = render_one(context, frame, s);
  // Pixels that stand out from the background.
  auto inked = [&](const std::vector<std::uint8_t>& rgba) {
    int n = 0;
    for (std::size_t i = 0; i < rgba.size(); i += 4)
      n += std::abs(rgba[i] - rgba[0]) + std::abs(rgba[i + 1] - rgba[1]) +
               std::abs(rgba[i + 2] - rgba[2]) >
           60;
    return n;
  };
  EXPECT_LT(inked(picked), inked(plain) * 6 / 10);
  // Agent 0's oldest trail sample: drawn as brightly as without highlights.
  const Camera camera = make_camera(s.camera, frame.box, kWidth, kHeight, 0, frame.time);
  const glm::vec3 p = camera.to_pixels({frame.trail[3], frame.trail[4], frame.trail[5]});
  const auto at = [&](const std::vector<std::uint8_t>& rgba) {
    return pixel(rgba, kWidth, static_cast<int>(p.x), static_cast<int>(p.y));
  };
  EXPECT_EQ(at(picked), at(plain));
}

}  // namespace
}  // namespace floc
