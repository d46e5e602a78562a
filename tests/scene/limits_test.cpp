// Every key at extreme values: each is refused up front with one line naming the key and the
// limit, or accepted and then runs (no crash, no exception but a refusal, no allocation
// beyond this machine). And the derived limits: steps, force history, memory.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "scene/scene.h"
#include "sim/simulation.h"

namespace floc {
namespace {

struct Refusal {
  std::vector<std::string> sets;
  std::string message;  // a part of the one line
};

TEST(Limits, ExtremeValuesAreRefusedWithTheLimit) {
  const std::vector<Refusal> cases = {
      {{"model.box=1e-320"}, "model.box = 1e-320 is out of range (allowed: 1e-100 <= value"},
      {{"model.box=1e308"}, "model.box = 1e+308 is out of range"},
      {{"model.cutoff=1e200"}, "model.cutoff = 1e+200 is out of range"},
      {{"model.speed=1e200"}, "model.speed = 1e+200 is out of range"},
      {{"integrator.dt=1e-320"}, "integrator.dt = 1e-320 is out of range (allowed: 1e-100"},
      {{"model.delay=10", "integrator.dt=1e-9"},
       "model.delay = 10 is 1e+10 steps of integrator.dt = 1e-09 (allowed: at most 1e9"},
      {{"run.duration=1e12", "integrator.dt=1e-5"},
       "run.duration = 1000000000000 is 1e+17 steps of integrator.dt = 1e-05 (allowed: at most "
       "2^53)"},
      {{"start.state=\"ordered\"", "start.equilibration=1e9", "integrator.dt=1e-8"},
       "(plus start.equilibration) is 1.00001e+17 steps"},
  };
  for (const Refusal& c : cases) {
    try {
      parse_scene("", "test.toml", c.sets);
      ADD_FAILURE() << c.sets[0] << ": accepted";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    }
  }
}

TEST(Limits, JobsBeyondThisMachinesMemoryAreRefusedWithTheEstimate) {
  // Every agent within reach of every other: the list alone would take 10^7 x 10^7 x 8 bytes.
  const Scene huge = parse_scene("", "test.toml", {"model.agents=10000000", "model.cutoff=1e9"});
  try {
    check_fits_in_memory(huge, false);
    ADD_FAILURE() << "accepted";
  } catch (const SceneError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("the job needs about 745061.4 GiB (model.agents = 10000000 with 9999999 "
                        "neighbours each within model.cutoff = 1000000000"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("more than this machine's"), std::string::npos) << what;
  }
  // The paper's system fits anywhere, with or without frames.
  const Scene paper = parse_scene("", "test.toml", {});
  EXPECT_NO_THROW(check_fits_in_memory(paper, true));
}

// Each key set to each of these (630+ combinations): a refusal is a SceneError of one line;
// what is accepted builds a Simulation that steps (model, integrator and start keys).
TEST(Limits, EveryKeyAtExtremeValuesIsRefusedInOneLineOrRuns) {
  const std::vector<std::string> values = {"0",
                                           "-1",
                                           "1e-320",
                                           "-1e-320",
                                           "1e308",
                                           "-1e308",
                                           "nan",
                                           "inf",
                                           "-inf",
                                           "1.5",
                                           "9223372036854775807",
                                           "-9223372036854775808",
                                           "\"x\"",
                                           "[1, 2]",
                                           "true",
                                           "1e-100",
                                           "1e100"};
  int refused = 0, accepted = 0, stepped = 0;
  for (const std::string& key : scene_key_names()) {
    for (const std::string& value : values) {
      const std::string set = key + "=" + value;
      Scene scene;
      try {
        scene = parse_scene("", "test.toml", {set, "run.duration=1"});
        check_fits_in_memory(scene, true);
      } catch (const SceneError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.find('\n'), std::string::npos) << set << ": " << what;
        EXPECT_FALSE(what.empty()) << set;
        ++refused;
        continue;
      }
      ++accepted;
      const bool sim_key = key.rfind("model.", 0) == 0 || key.rfind("integrator.", 0) == 0 ||
                           key == "start.seed" || key == "start.min_distance";
      if (!sim_key) continue;
      // Placement may be impossible (a PlacementError, reported as bad input); stepping
      // ends ok or with a non-finite state, never with a crash or another exception.
      try {
        Simulation sim(scene.sim);
        sim.advance(2);
        ++stepped;
      } catch (const PlacementError&) {
      }
    }
  }
  EXPECT_GT(refused, 300);
  EXPECT_GT(accepted, 100);
  EXPECT_GT(stepped, 40);
  RecordProperty("refused", refused);
  RecordProperty("accepted", accepted);
}

}  // namespace
}  // namespace floc
