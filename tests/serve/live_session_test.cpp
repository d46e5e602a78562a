// The live session's bookkeeping that needs no GL (the session thread is not started):
// the capped queue of changes.

#include "serve/live_session.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "test_scratch.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

Scene small_scene() {
  return load_scene(FLOC_SOURCE_DIR "/scenes/paper-n200.toml",
                    {"model.agents=50", "render.width=320", "render.height=180"});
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
}

}  // namespace
}  // namespace floc
