// The two-agent encounter (Fig. 3): agents placed by hand (start.positions and
// start.velocities), the mirror symmetry the motion keeps, Delta I, and
// `floc experiment encounter` through the binary.

#include "experiment/encounter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "app/cli_util.h"
#include "sim/simulation.h"
#include "test_scratch.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

SimConfig encounter_base(double dt) {
  SimConfig c;
  c.model.agents = 2;
  c.model.box = 1e6;
  c.model.cutoff = 0;
  c.model.speed = 1;
  c.model.noise = 0;
  c.integrator.dt = dt;
  c.integrator.method = Method::kEuler;
  return c;
}

TEST(Placement, AgentsStartWhereTheConfigPutsThemWithTheirVelocities) {
  SimConfig c = encounter_base(1e-3);
  c.model.box = 10;
  c.start.positions = {{1, 2, 3}, {-1, 12, 4.5}};  // wrapped into the cube
  c.start.velocities = {{0, 3, 4}, {0, 0, 0}};
  const Simulation sim(c);
  const AgentState& s = sim.state();
  EXPECT_EQ(s.position.x[1], 9);
  EXPECT_EQ(s.position.y[1], 2);
  EXPECT_EQ(s.position.z[0], 3);
  EXPECT_EQ(s.velocity.y[0], 3);
  EXPECT_EQ(s.velocity.z[0], 4);
  EXPECT_DOUBLE_EQ(s.heading.y[0], 0.6);  // the velocity's direction
  EXPECT_DOUBLE_EQ(s.heading.z[0], 0.8);
  // v = 0: a random unit heading, as a fresh start draws.
  EXPECT_NEAR(std::hypot(s.heading.x[1], s.heading.y[1], s.heading.z[1]), 1, 1e-15);
  EXPECT_EQ(s.velocity.x[1], 0);

  c.start.positions.pop_back();
  EXPECT_THROW(Simulation{c}, std::invalid_argument);
}

TEST(Encounter, KeepsTheMirrorSymmetryItStartsWith) {
  // The half turn about the y axis through the centre maps agent 1 onto agent 2.
  const SimConfig c = encounter_config(encounter_base(1e-3), {0.7, 75, 60, 66});
  const EncounterResult r = run_encounter(c, 66);
  ASSERT_TRUE(r.ok) << r.error;
  Simulation sim(c);
  ASSERT_TRUE(sim.advance(r.steps).ok);
  const AgentState& s = sim.state();
  const double centre = c.model.box / 2;
  EXPECT_NEAR(s.position.x[0] + s.position.x[1], 2 * centre, 1e-8);
  EXPECT_NEAR(s.position.z[0] + s.position.z[1], 2 * centre, 1e-8);
  EXPECT_EQ(s.position.y[0], s.position.y[1]);  // the force has no y component: exact
  EXPECT_NEAR(s.velocity.x[0] + s.velocity.x[1], 0, 1e-12);
  EXPECT_NEAR(s.velocity.z[0] + s.velocity.z[1], 0, 1e-12);
  EXPECT_EQ(s.velocity.y[0], s.velocity.y[1]);
  // Pushed apart along z as well: the planes do not stay where they were.
  EXPECT_GT(std::abs(s.position.z[1] - s.position.z[0]), 0.7 + 1);
  // Delta I is the change of |v1 + v2| (m = 1): 2 v_y at the end minus at the start.
  EXPECT_NEAR(r.delta_i, 2 * s.velocity.y[0] - 2 * std::cos(75 * M_PI / 360), 1e-12);
  EXPECT_GE(r.t_end, 60.0 / (2 * std::sin(75 * M_PI / 360)));
}

TEST(Encounter, LargeAnglesAlignAndSmallOnesDoNot) {
  // The paper's result in brief: above a threshold angle Delta I > 0.
  auto delta = [](double phi) {
    const EncounterResult r =
        run_encounter(encounter_config(encounter_base(1e-3), {1, phi, 200, 220}), 220);
    EXPECT_TRUE(r.ok) << r.error;
    return r.delta_i;
  };
  EXPECT_GT(delta(120), 1e-3);
  EXPECT_LT(delta(15), 0);
}

TEST(Encounter, BadSetupsAreRefused) {
  EXPECT_THROW(encounter_config(encounter_base(1e-3), {1, 0, 1000, 1100}), std::invalid_argument);
  EXPECT_THROW(encounter_config(encounter_base(1e-3), {-1, 90, 1000, 1100}), std::invalid_argument);
  SimConfig small = encounter_base(1e-3);
  small.model.box = 2000;  // the pair would see its periodic image
  EXPECT_THROW(encounter_config(small, {1, 90, 1000, 1100}), std::invalid_argument);
  SimConfig three = encounter_base(1e-3);
  three.model.agents = 3;
  EXPECT_THROW(encounter_config(three, {1, 90, 1000, 1100}), std::invalid_argument);
}

const std::string kEncounter = "experiment encounter " + test::scene_path("fig3-encounter.toml") +
                               " --set integrator.dt=1e-3 --d 1,2 --phi 30,120 -q";

TEST(EncounterCommand, WritesTheGridAndJobsDoNotMatter) {
  const auto one = test::scratch("encounter-j1"), two = test::scratch("encounter-j2");
  const auto r = test::floc(kEncounter + " --jobs 1 -o " + one.string());
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_EQ(test::floc(kEncounter + " --jobs 2 -o " + two.string()).code, 0);
  for (const char* f : {"encounter.tsv", "threshold.tsv", "encounter.json"})
    EXPECT_TRUE(test::read_bytes(one / f) == test::read_bytes(two / f)) << f;
  std::istringstream table(test::read_text(one / "encounter.tsv"));
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "d\tphi\tdelta_I\tdelta_I_10dt\tfinal_angle\tclosest\tt_end");
  int rows = 0;
  double first_d = 0, first_phi = 0, delta = 0;
  while (std::getline(table, line)) {
    std::istringstream f(line);
    double d, phi, di, di10;
    ASSERT_TRUE(f >> d >> phi >> di >> di10) << line;
    if (rows == 0) first_d = d, first_phi = phi;
    if (d == 1 && phi == 120) delta = di;
    ++rows;
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(first_d, 1);
  EXPECT_EQ(first_phi, 30);
  // The same point through the library: the command adds nothing of its own.
  const EncounterResult lib =
      run_encounter(encounter_config(encounter_base(1e-3), {1, 120, 1000, 1100}), 1100);
  EXPECT_EQ(delta, lib.delta_i);
  EXPECT_NE(test::read_text(one / "threshold.tsv").find("d\tphi_threshold\n1.0\t"),
            std::string::npos);
  EXPECT_NE(test::read_text(one / "encounter.json").find("max_abs_delta_I_difference"),
            std::string::npos);
  for (const char* f : {"fig3-encounter.png", "fig3-encounter.svg", "fig3-encounter.pdf"})
    EXPECT_GT(fs::file_size(one / f), 1000u) << f;
}

TEST(EncounterCommand, FinishedPointsAreKeptAndBadGridsRefused) {
  const auto dir = test::scratch("encounter-resume");
  ASSERT_EQ(test::floc(kEncounter + " -o " + dir.string()).code, 0);
  const std::string whole = test::read_bytes(dir / "encounter.tsv");
  // Keep two finished points, as an interruption would have left them, and a line cut short.
  std::istringstream in(test::read_text(dir / "points.tsv"));
  std::string header, a, b;
  std::getline(in, header);
  std::getline(in, a);
  std::getline(in, b);
  {
    std::ofstream out(dir / "points.tsv", std::ios::trunc);
    out << header << "\n" << a << "\n" << b << "\n1.0\t12";
  }
  fs::remove(dir / "encounter.tsv");
  const auto r = test::floc(kEncounter + " -o " + dir.string() + "");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(test::read_bytes(dir / "encounter.tsv") == whole);

  const auto bad = test::floc("experiment encounter " + test::scene_path("fig3-encounter.toml") +
                              " --phi 0,90 -q -o " + test::scratch("encounter-bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("phi must be between 0 and 180"), std::string::npos) << bad.out;
  // A cube the run's own limit (0.4 of it) would stop: refused before anything runs.
  const auto small = test::floc(kEncounter + " --set model.box=2300 -o " +
                                test::scratch("encounter-small").string());
  EXPECT_EQ(small.code, 2);
  EXPECT_NE(small.out.find("2.5 times"), std::string::npos) << small.out;
  // Unsorted, repeated angles: the grid sorted, each once.
  const auto messy = test::scratch("encounter-messy");
  ASSERT_EQ(test::floc("experiment encounter " + test::scene_path("fig3-encounter.toml") +
                       " --set integrator.dt=1e-3 --d 1 --phi 120,30,120 -q -o " + messy.string())
                .code,
            0);
  const std::string table = test::read_text(messy / "encounter.tsv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 3);  // header, phi 30, phi 120
  EXPECT_LT(table.find("\n1.0\t30.0\t"), table.find("\n1.0\t120.0\t"));
  const auto many = test::floc("experiment encounter " + test::scene_path("paper-n200.toml") +
                               " -q -o " + test::scratch("encounter-n200").string());
  EXPECT_EQ(many.code, 2);
  EXPECT_NE(many.out.find("(allowed: 2)"), std::string::npos) << many.out;
}

}  // namespace
}  // namespace floc
