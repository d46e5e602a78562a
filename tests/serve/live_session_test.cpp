// The live session's bookkeeping that needs no GL (the session thread is not started):
// recording names that never overwrite a file, and the capped queue of changes. With GL
// (GLTest): recordings that end at their caps.

#include "serve/live_session.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli_util.h"
#include "record/mp4_encoder.h"
#include "test_scratch.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

Scene small_scene() {
  return load_scene(FLOC_SOURCE_DIR "/scenes/paper-n200.toml",
                    {"model.agents=50", "render.width=320", "render.height=180"});
}

TEST(LiveSession, RecordingsTakeTheNextUnusedNameAndNeverOverwrite) {
  const fs::path dir = test::scratch_dir("serve");
  // An earlier session's movies in the same -o directory.
  std::ofstream(dir / "live-1.mp4") << "first movie";
  std::ofstream(dir / "live-2.mp4") << "second movie";
  std::ofstream(dir / "live-7.mp4.part") << "not a movie name";
  const Scene scene = small_scene();
  LiveSession a(scene, "", dir.string());
  EXPECT_EQ(a.record_start(), "live-3.mp4");
  EXPECT_TRUE(fs::exists(dir / "live-3.mp4"));  // taken at once
  // A second session on the same directory meanwhile takes the one after.
  LiveSession b(scene, "", dir.string());
  EXPECT_EQ(b.record_start(), "live-4.mp4");
  EXPECT_EQ(test::read_text(dir / "live-1.mp4"), "first movie");
  EXPECT_EQ(test::read_text(dir / "live-2.mp4"), "second movie");
}

TEST(LiveSession, TheQueueOfChangesIsCappedWith503) {
  const fs::path dir = test::scratch_dir("serve");
  LiveLimits limits;
  limits.max_queued_commands = 8;
  LiveSession session(small_scene(), "", dir.string(), limits);
  for (int i = 0; i < 4; ++i) session.pause();
  for (int i = 0; i < 4; ++i) session.step(10);
  try {
    session.set({{"model.noise", "20"}});
    FAIL() << "a ninth change was queued";
  } catch (const UnavailableError& e) {
    EXPECT_STREQ(e.what(),
                 "the session is busy: 8 changes wait to be applied (allowed: at most 8 waiting; "
                 "try again)");
  }
  EXPECT_THROW(session.resume(), UnavailableError);
  EXPECT_THROW(session.record_start(), UnavailableError);
  EXPECT_THROW(session.restart(), UnavailableError);
  EXPECT_TRUE(fs::is_empty(dir));  // no recording was reserved
}

// With EGL: a recording ends by itself at the length or size cap, finished, listed, with a
// note saying which cap.
TEST(LiveSessionGLTest, ARecordingEndsAtItsCap) {
  set_ffmpeg_log_verbose(false);
  struct Case {
    LiveLimits limits;
    const char* note;
  };
  Case length{{}, "ended at the cap of"};
  length.limits.max_recording_minutes = 0.5 / 60;  // 15 frames at 30 frames/s
  Case size{{}, "MiB (--max-recording-mb)"};
  size.limits.max_recording_mb = 0.02;
  for (const Case& c : {length, size}) {
    const fs::path dir = test::scratch_dir("serve");
    LiveSession session(small_scene(), "", dir.string(), c.limits);
    session.start();
    const std::string name = session.record_start();
    Json state;
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < end) {
      state = Json::parse(session.state_json());
      if (state["recording"] == "") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(state["recording"], "") << "the recording did not end: " << state.dump();
    const std::string note = state["recording_note"].get<std::string>();
    EXPECT_EQ(note.rfind(name + " ended at the cap of ", 0), 0u) << note;
    EXPECT_NE(note.find(c.note), std::string::npos) << note;
    ASSERT_EQ(session.recordings(), std::vector<std::string>{name});
    const int frames = test::movie_frames(session.recording_path(name));
    if (c.limits.max_recording_minutes < 1)
      EXPECT_EQ(frames, 15);
    else
      EXPECT_GE(frames, 2);
    EXPECT_THROW(session.record_stop(), ConflictError);  // nothing runs any more
    session.stop();
  }
}

// With EGL: a recording stopped and the next started at once are two movies, and the second
// is the one running.
TEST(LiveSessionGLTest, AStopAndAStartAtOnceMakeTwoRecordings) {
  set_ffmpeg_log_verbose(false);
  const fs::path dir = test::scratch_dir("serve");
  LiveSession session(small_scene(), "", dir.string());
  session.start();
  const auto frames = [&](int n) {  // waits for n more frames
    std::uint64_t at = session.wait_frame(0, 0).id;
    for (int k = 0; k < n; ++k) at = session.wait_frame(at, 10000).id;
  };
  const std::string first = session.record_start();
  frames(3);
  EXPECT_EQ(session.record_stop(), first);
  const std::string second = session.record_start();
  EXPECT_NE(second, first);
  frames(3);
  EXPECT_EQ(Json::parse(session.state_json())["recording"], second);
  EXPECT_EQ(session.record_stop(), second);
  EXPECT_EQ(session.recordings(), (std::vector<std::string>{first, second}));
  for (const std::string& name : {first, second})
    EXPECT_GE(test::movie_frames(session.recording_path(name)), 1) << name;
  session.stop();
}

}  // namespace
}  // namespace floc
