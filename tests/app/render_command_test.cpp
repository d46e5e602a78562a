// `floc render` end to end through the real binary. Suites named *GLTest need EGL
// (llvmpipe is enough); `ctest -E GLTest` skips them on machines without it.

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>

#include "cli_util.h"
#include "record/image_compare.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> png_size(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  unsigned char h[24] = {};
  in.read(reinterpret_cast<char*>(h), sizeof h);
  auto be32 = [&](int o) { return (h[o] << 24) | (h[o + 1] << 16) | (h[o + 2] << 8) | h[o + 3]; };
  return {be32(16), be32(20)};
}

const std::string kSmall =
    " --set render.width=320 --set render.height=240 --set render.frames=12"
    " --set run.duration=3 --set render.start=1 --set render.schedule=log"
    " --set overlay.font_size=9 -q";

TEST(RenderGLTest, WritesMovieFramesStillAndRunJson) {
  const auto dir = test::scratch("render-basic");
  const auto r = floc("render " + test::scene_path("fig2.toml") + " -o " + dir.string() + kSmall +
                      " --set output.png=true --set output.still=true");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "fig2.mp4"));
  EXPECT_FALSE(fs::exists(dir / "fig2.mp4.part"));
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 12);
  EXPECT_EQ(png_size(dir / "frames" / "frame_000000.png"), std::make_pair(320, 240));
  EXPECT_EQ(png_size(dir / "still.png"), std::make_pair(640, 240));
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"status\": \"complete\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"frames\": 12,"), std::string::npos) << json;
  EXPECT_NE(json.find("\"gl_renderer\": \""), std::string::npos);
  EXPECT_NE(json.find("\"encoder\": \"libx264\""), std::string::npos) << json;
  // The movie's efficiency log is the same as `floc run` writes for the same scene.
  const auto plain = test::scratch("render-basic-run");
  ASSERT_EQ(floc("run " + test::scene_path("fig2.toml") + " -o " + plain.string() + kSmall).code,
            0);
  EXPECT_EQ(test::read_text(dir / "efficiency.tsv"), test::read_text(plain / "efficiency.tsv"));
}

// The still as a figure: output.still_gap pixels of background between the first and the
// last frame, and output.still_letters "(a)" and "(b)" in a strip of background above each.
TEST(RenderGLTest, TheStillCarriesPanelLettersAndAGap) {
  const auto dir = test::scratch("render-still-letters");
  const auto r = floc("render " + test::scene_path("fig2.toml") + " -o " + dir.string() + kSmall +
                      " --set output.png=true --set output.still=true --set output.movie="
                      " --set output.still_letters=true --set output.still_gap=20");
  ASSERT_EQ(r.code, 0) << r.out;
  const Image still = read_png((dir / "still.png").string());
  const Image first = read_png((dir / "frames" / "frame_000000.png").string());
  const Image last = read_png((dir / "frames" / "frame_000011.png").string());
  ASSERT_EQ(still.width, 2 * 320 + 20);
  const int strip = still.height - 240;
  ASSERT_GT(strip, 8);
  auto at = [](const Image& im, int x, int y) {
    return &im.rgba[(static_cast<std::size_t>(y) * static_cast<std::size_t>(im.width) +
                     static_cast<std::size_t>(x)) *
                    4];
  };
  // The frames as they are, below the strip, either side of the gap.
  int wrong = 0;
  for (int y = 0; y < 240; ++y)
    for (int x = 0; x < 320; ++x) {
      wrong += std::memcmp(at(still, x, y + strip), at(first, x, y), 4) != 0;
      wrong += std::memcmp(at(still, x + 340, y + strip), at(last, x, y), 4) != 0;
    }
  EXPECT_EQ(wrong, 0);
  // The gap and the strip are background (the corner pixel of a frame is background), but
  // for the letters at the left of each panel's strip.
  const std::uint8_t* bg = at(first, 0, 0);
  auto ink_in = [&](int x0, int x1, int y0, int y1) {
    int n = 0;
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) n += std::memcmp(at(still, x, y), bg, 3) != 0;
    return n;
  };
  EXPECT_EQ(ink_in(320, 340, strip, still.height), 0) << "the gap";
  EXPECT_GT(ink_in(0, 60, 0, strip), 10) << "(a)";
  EXPECT_GT(ink_in(340, 400, 0, strip), 10) << "(b)";
  EXPECT_EQ(ink_in(80, 320, 0, strip) + ink_in(420, 660, 0, strip), 0) << "nothing else";
}

// camera.frame = "flock": an ordered flock stands still, so two frames a second apart differ
// far less than in the lab frame, where it streams through the cube.
TEST(RenderGLTest, TheFlockFrameHoldsAnOrderedFlockStill) {
  auto rms_between_frames = [](const std::string& frame) {
    const auto dir = test::scratch("render-frame-" + frame);
    const auto r = floc("render " + test::scene_path("fig2.toml") + " -o " + dir.string() +
                        " --set render.width=320 --set render.height=180 --set render.frames=3"
                        " --set run.duration=4 --set render.start=2 --set output.png=true"
                        " --set output.movie= --set start.state=ordered"
                        " --set start.equilibration=0 --set render.trail=0.5"
                        " --set overlay.plot=false --set overlay.text=false"
                        " --set overlay.legend=false --set camera.orbit_rate=0"
                        " --set render.schedule=linear -q --set camera.frame=" +
                        frame);
    EXPECT_EQ(r.code, 0) << r.out;
    const auto c = floc("compare " + (dir / "frames" / "frame_000001.png").string() + " " +
                        (dir / "frames" / "frame_000002.png").string() + " --rms 255");
    const auto at = c.out.find("rms ");
    EXPECT_NE(at, std::string::npos) << c.out;
    return at == std::string::npos ? -1.0 : std::stod(c.out.substr(at + 4));
  };
  const double lab = rms_between_frames("lab"), flock = rms_between_frames("flock");
  std::printf("rms between frames 1 s apart: lab %.3f, flock %.3f\n", lab, flock);
  EXPECT_GT(lab, 2.0);
  EXPECT_LT(flock, 0.25 * lab);  // measured: 11.5 and 2.0 (what is left: repulsion)
}

// No EGL display: a one-line error, a non-zero exit, and nothing written. `floc run`
// does not need EGL at all.
TEST(RenderWithoutEgl, OneLineErrorAndNothingWritten) {
  const auto dir = test::scratch("render-no-egl");
  const auto r = floc("render " + test::scene_path("fig2.toml") + " -o " + dir.string() +
                      " --egl-device none" + kSmall);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(r.out.rfind("floc: EGL", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("libegl-mesa0"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
  const auto ok = floc("run " + test::scene_path("fig2.toml") + " -o " + dir.string() + kSmall);
  EXPECT_EQ(ok.code, 0) << ok.out;
}

TEST(RenderGLTest, UnwritableOutputDirectory) {
  const auto r = floc("render " + test::scene_path("fig2.toml") + " -o /proc/floc-no" + kSmall);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc: cannot create output directory /proc/floc-no: ", 0), 0u) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

// The encoder failing mid-movie (a test hook makes it fail at frame 7 of 12): exit 1, one line
// naming the movie; the 7 frames before it kept as a playable partial movie, run.json saying
// the job failed, why, and which movie it left; nothing under the final name.
TEST(RenderGLTest, EncoderFailingMidMovieKeepsThePlayableFramesSoFar) {
  const auto dir = test::scratch("render-encoder-fails");
  const auto r = test::floc_env(
      "FLOC_TEST_ENCODER_FAILS_AT=7",
      "render " + test::scene_path("paper-n200.toml") + " -o " + dir.string() + kSmall);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("the encoder failed at frame 7"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(test::movie_frames(dir / "movie.partial.mp4"), 7);
  EXPECT_FALSE(fs::exists(dir / "movie.mp4"));
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"status\": \"failed\""), std::string::npos) << json;
  EXPECT_NE(json.find("the encoder failed at frame 7"), std::string::npos) << json;
  EXPECT_NE(json.find("\"movie\": \"movie.partial.mp4\""), std::string::npos) << json;
}

}  // namespace
}  // namespace floc
