// `floc serve` as a command: bad values of its options exit 2 with one line naming the
// option, what was given and what is allowed, before anything starts (no EGL needed).

#include <gtest/gtest.h>

#include <string>

#include "app/cli_util.h"

namespace floc {
namespace {

// floc serve with `args` on the paper's scene: its exit code and output.
test::Result serve(const std::string& args) {
  return test::floc("serve " + test::scene_path("paper-n200.toml") + " " + args);
}

// The output is one line (the message) containing `what`.
void expect_one_line(const test::Result& r, const std::string& what) {
  EXPECT_NE(r.out.find(what), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1) << r.out;
}

TEST(ServeCommand, RecordingCapsAreStatedAndBadOnesExit2) {
  const test::Result help = test::floc("serve --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--max-recording-minutes"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("this long (default 60)"), std::string::npos) << help.out;
  EXPECT_NE(help.out.find("many MiB (default 2048)"), std::string::npos) << help.out;
  test::Result r = serve("--max-recording-minutes 0");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r, "--max-recording-minutes: got 0 (allowed: a number > 0 of minutes)");
  r = serve("--max-recording-mb -5");
  EXPECT_EQ(r.code, 2);
  expect_one_line(r, "--max-recording-mb: got -5 (allowed: a number > 0 of MiB)");
}

}  // namespace
}  // namespace floc
