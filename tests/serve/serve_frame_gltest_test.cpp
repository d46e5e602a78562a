// A served frame is the frame `floc snapshot` draws: the same scene, camera and step give
// the same pixels, because the session makes its frames with the pipeline's FrameBuilder from
// the same trail samples (RollingTrail) and the same log-spaced E(t) points. A served
// recording is the movie `floc render` makes of the replay scene written beside it.

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "record/image_compare.h"
#include "serve/live_session.h"

namespace floc {
namespace {

using Clock = std::chrono::steady_clock;

// Waits (at most two minutes) for the first frame that shows command `seq`; its metadata.
nlohmann::json frame_after(const LiveSession& session, std::uint64_t seq) {
  LiveFrame frame;
  for (const auto give_up = Clock::now() + std::chrono::seconds(120); Clock::now() < give_up;) {
    frame = session.wait_frame(frame.id, 1000);
    if (!frame.meta.empty() && nlohmann::json::parse(frame.meta)["seq"].get<std::uint64_t>() >= seq)
      return nlohmann::json::parse(frame.meta);
  }
  return {};
}

TEST(ServeFrameGLTest, AServedFrameIsTheSnapshotOfTheSameStep) {
  const auto dir = test::scratch("serve-frame-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  // render.trail = 0.5 s in 11 samples: one every 50 steps at dt = 1e-3.
  const std::vector<std::string> sets{"render.width=320", "render.height=180", "render.trail=0.5",
                                      "render.trail_samples=11"};
  const std::string scene_file = test::scene_path("paper-n200.toml");
  const Scene scene = load_scene(scene_file, sets);
  LiveSession session(scene, "", dir.string());
  session.start();
  session.pause();
  // Once paused, the step stands still.
  nlohmann::json state;
  for (const auto give_up = Clock::now() + std::chrono::seconds(60); Clock::now() < give_up;) {
    state = nlohmann::json::parse(session.state_json());
    if (state["paused"].get<bool>()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(state["paused"].get<bool>()) << state.dump();
  const auto from = state["step"].get<std::int64_t>();
  // A step on the sample grid with a whole trail behind it.
  const std::int64_t at = std::max<std::int64_t>(1000, (from / 50 + 2) * 50);
  const std::uint64_t seq = session.step(at - from);
  LiveFrame frame;
  for (const auto give_up = Clock::now() + std::chrono::seconds(120); Clock::now() < give_up;) {
    frame = session.wait_frame(frame.id, 1000);
    if (!frame.meta.empty() && nlohmann::json::parse(frame.meta)["seq"].get<std::uint64_t>() >= seq)
      break;
  }
  const auto meta = nlohmann::json::parse(frame.meta);
  ASSERT_EQ(meta["step"].get<std::int64_t>(), at) << frame.meta;
  const std::string png = session.frame_png();
  session.stop();
  {
    std::ofstream out(dir / "served.png", std::ios::binary);
    out << png;
  }

  std::string args = "snapshot " + scene_file + " --at " +
                     std::to_string(static_cast<double>(at) * 1e-3) + " -o " +
                     (dir / "snapshot.png").string();
  for (const std::string& s : sets) args += " --set " + s;
  const auto r = test::floc(args);
  ASSERT_EQ(r.code, 0) << r.out;

  const Image served = read_png((dir / "served.png").string());
  const Image snapshot = read_png((dir / "snapshot.png").string());
  ASSERT_EQ(served.width, snapshot.width);
  ASSERT_EQ(served.height, snapshot.height);
  const ImageDifference d = compare_images(served, snapshot);
  EXPECT_EQ(d.differing, 0) << "max " << d.max << ", rms " << d.rms << " over " << d.pixels
                            << " pixels; see " << dir;
}

TEST(ServeFrameGLTest, ARecordingIsTheRenderOfItsReplayScene) {
  const auto dir = test::scratch("serve-record-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const Scene scene = load_scene(test::scene_path("paper-n200.toml"),
                                 {"render.width=320", "render.height=180", "render.trail=0.5",
                                  "render.trail_samples=11", "render.fps=30",
                                  "overlay.time_axis=linear", "overlay.plot_t_min=0",
                                  "overlay.plot_t_max=2"});
  LiveSession session(scene, "", dir.string());
  session.start();
  session.pause();
  // 1.5 simulated seconds per second at 30 frames/s: a frame every 50 steps.
  session.set({{"run.speed", "1.5"}});
  const std::string name = session.record_start();
  ASSERT_FALSE(frame_after(session, session.step(700)).empty());
  // A change of the camera and one of the model while it records: events of the replay.
  session.set({{"camera.azimuth", "70"}, {"model.noise", "30"}});
  ASSERT_FALSE(frame_after(session, session.step(430)).empty());
  session.set({{"render.trail", "0.25"}, {"camera.elevation", "10"}});
  ASSERT_FALSE(frame_after(session, session.step(300)).empty());
  EXPECT_EQ(session.record_stop(), name);
  session.stop();

  const auto movie = dir / name;
  const auto replay = dir / (name.substr(0, name.size() - 4) + ".toml");
  ASSERT_TRUE(std::filesystem::exists(replay)) << replay;
  const int frames = test::movie_frames(movie);
  EXPECT_GE(frames, 20);
  const auto r = test::floc("render " + replay.string() + " -q -o " + (dir / "replay").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(test::movie_frames(dir / "replay" / name), frames);
  // The same frames, encoded with the same settings: the same file.
  EXPECT_TRUE(test::read_bytes(movie) == test::read_bytes(dir / "replay" / name))
      << "the recording and the render of " << replay << " differ; see " << dir;
}

}  // namespace
}  // namespace floc
