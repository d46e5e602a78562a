// start.from: a run starting from a checkpoint's or a trajectory's agents.

#include <gtest/gtest.h>

#include "cli_util.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;

// The second line of efficiency.tsv: the state at t = 0.
std::string first_state(const fs::path& dir) {
  const std::string t = test::read_text(dir / "efficiency.tsv");
  const auto a = t.find('\n') + 1;
  return t.substr(a, t.find('\n', a) - a);
}

TEST(StartFrom, EquilibrateOnceThenReuseForOtherNoise) {
  const auto eq = test::scratch("start-from-eq");
  const auto noisy = test::scratch("start-from-noisy");
  const std::string scene = test::scene_path("fig6-noise-ordered.toml");
  auto r = floc("run " + scene + " -q -o " + eq.string() +
                " --set start.equilibration=20 --set run.duration=0");
  ASSERT_EQ(r.code, 0) << r.out;
  // The ordered scene again, its equilibration replaced by the stored state.
  r = floc("run " + scene + " -q -o " + noisy.string() + " --set start.from=" + eq.string() +
           "/checkpoint.floc --set model.noise=50 --set run.duration=1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(first_state(eq), first_state(noisy));
  const std::string json = test::read_text(noisy / "run.json");
  EXPECT_NE(json.find("\"equilibration_steps\": 0,"), std::string::npos) << json;
  EXPECT_NE(test::read_text(noisy / "efficiency.tsv"), test::read_text(eq / "efficiency.tsv"));
}

TEST(StartFrom, TrajectoryStateAtFromTime) {
  const auto traj = test::scratch("start-from-traj");
  const auto next = test::scratch("start-from-traj-next");
  const std::string scene = test::scene_path("paper-n200.toml");
  auto r = floc("run " + scene + " -q -o " + traj.string() +
                " --set run.duration=3 --set output.trajectory=t.xyz"
                " --set output.trajectory_every=1");
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("run " + scene + " -q -o " + next.string() + " --set start.from=" + traj.string() +
           "/t.xyz --set start.from_time=2.5 --set run.duration=1");
  ASSERT_EQ(r.code, 0) << r.out;
  // The state at t = 2 (the last at or before 2.5): its E, as the XYZ comment line has it.
  const std::string xyz = test::read_text(traj / "t.xyz");
  const auto at = xyz.find("Time=2 Step=2000 E=");
  ASSERT_NE(at, std::string::npos);
  const std::string e = xyz.substr(at + 19, xyz.find(' ', at + 19) - at - 19);
  EXPECT_EQ(std::stod(first_state(next).substr(2)), std::stod(e));
}

TEST(StartFrom, MismatchesAreOneLineErrors) {
  const auto eq = test::scratch("start-from-bad");
  const std::string scene = test::scene_path("paper-n200.toml");
  ASSERT_EQ(floc("run " + scene + " -q -o " + eq.string() + " --set run.duration=0").code, 0);
  auto r = floc("run " + scene + " -q -o " + eq.string() + "-2 --set start.from=" + eq.string() +
                "/checkpoint.floc --set model.agents=100");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc: start.from = \"" + eq.string() +
                       "/checkpoint.floc\" holds 200 agents in a box of 50 m, the scene has "
                       "model.agents = 100 and model.box = 50 (they must agree)\n");
  EXPECT_FALSE(fs::exists(eq.string() + "-2"));
  r = floc("run " + scene + " -q -o " + eq.string() + "-2 --set start.from=/nonexistent.h5");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc: start.from = \"/nonexistent.h5\": cannot read it: ", 0), 0u)
      << r.out;
}

}  // namespace
}  // namespace floc
