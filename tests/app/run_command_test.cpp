// `floc run` end to end, through the real binary.

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "cli_util.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;

TEST(RunCommand, WritesEfficiencyAndRunJson) {
  const auto dir = test::scratch("run-basic");
  const auto r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + dir.string() +
                      " --set run.duration=2 --set run.log_per_decade=5 -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(dir.string() + "/efficiency.tsv"), std::string::npos) << r.out;
  const std::string tsv = test::read_text(dir / "efficiency.tsv");
  std::istringstream lines(tsv);
  std::string header;
  std::getline(lines, header);
  EXPECT_EQ(header, "t\tE\tdir_x\tdir_y\tdir_z");
  std::vector<double> times;
  for (std::string line; std::getline(lines, line);) {
    double t, e, x, y, z;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf %lf", &t, &e, &x, &y, &z), 5) << line;
    EXPECT_GE(e, 0);
    EXPECT_LE(e, 1);
    EXPECT_NEAR(x * x + y * y + z * z, 1.0, 1e-9);
    times.push_back(t);
  }
  ASSERT_GE(times.size(), 3u);
  EXPECT_EQ(times.front(), 0.0);
  EXPECT_EQ(times.back(), 2.0);
  // 5 per decade: 1 s and 10^(1/5) = 1.585 s are among them.
  EXPECT_NE(std::find(times.begin(), times.end(), 1.0), times.end());
  EXPECT_NE(std::find(times.begin(), times.end(), 1.585), times.end());
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"status\": \"complete\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps\": 2000"), std::string::npos) << json;
  EXPECT_NE(json.find("\"git_revision\""), std::string::npos);
  EXPECT_NE(json.find("\"duration\": 2.0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"steps_per_second\""), std::string::npos);
}

TEST(RunCommand, SceneEventsChangeTheRunFromTheirTimeOn) {
  const auto plain = test::scratch("run-events-plain"), changed = test::scratch("run-events");
  fs::create_directories(plain.parent_path());
  const std::string run = "[run]\nduration = 3.0\nlog_per_decade = 20\n";
  const fs::path with = plain.parent_path() / "run-events.toml";
  const fs::path without = plain.parent_path() / "run-no-events.toml";
  std::ofstream(with) << run << "[[events]]\nt = 1.5\nset = { \"model.noise\" = 300 }\n";
  std::ofstream(without) << run;
  ASSERT_EQ(floc("run " + with.string() + " -q -o " + changed.string()).code, 0);
  ASSERT_EQ(floc("run " + without.string() + " -q -o " + plain.string()).code, 0);
  std::istringstream a(test::read_text(plain / "efficiency.tsv"));
  std::istringstream b(test::read_text(changed / "efficiency.tsv"));
  int before = 0, differ_after = 0;
  for (std::string la, lb; std::getline(a, la) && std::getline(b, lb);) {
    const double t = std::atof(la.c_str());
    if (t <= 1.5) {
      EXPECT_EQ(la, lb);
      ++before;
    } else {
      differ_after += la != lb;
    }
  }
  EXPECT_GT(before, 10);
  EXPECT_GT(differ_after, 0);
  const std::string json = test::read_text(changed / "run.json");
  EXPECT_NE(json.find("\"events_applied\": 1"), std::string::npos) << json;
  EXPECT_NE(json.find("\"model.noise\": 300"), std::string::npos) << json;
}

TEST(RunCommand, SameSeedSameNumbersOnAnyThreadCount) {
  const auto a = test::scratch("run-t1"), b = test::scratch("run-t2");
  // 3000 agents: enough for the loops to run on several threads.
  const std::string common =
      " --set run.duration=0.2 --set model.noise=30 --set model.agents=3000 --set model.box=123.3 "
      "-q";
  ASSERT_EQ(floc("run " + test::scene_path("paper-n200.toml") + " -o " + a.string() +
                 " --threads 1" + common)
                .code,
            0);
  ASSERT_EQ(floc("run " + test::scene_path("paper-n200.toml") + " -o " + b.string() +
                 " --threads 2" + common)
                .code,
            0);
  EXPECT_EQ(test::read_text(a / "efficiency.tsv"), test::read_text(b / "efficiency.tsv"));
}

TEST(RunCommand, RefusesNonEmptyDirectoryUnlessForced) {
  const auto dir = test::scratch("run-force");
  fs::create_directories(dir);
  std::ofstream(dir / "keep.txt") << "x";
  const std::string cmd = "run " + test::scene_path("paper-n200.toml") + " -o " + dir.string() +
                          " --set run.duration=0.01 -q";
  auto r = floc(cmd);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc: output directory " + dir.string() +
                       " is not empty (use --force to write into it, or -o another directory)\n");
  EXPECT_FALSE(fs::exists(dir / "efficiency.tsv"));
  r = floc(cmd + " --force");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "efficiency.tsv"));
}

TEST(RunCommand, BadInputWritesNothing) {
  const auto dir = test::scratch("run-bad");
  auto r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + dir.string() +
                " --set model.noise=-1");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "floc: --set model.noise=-1: model.noise = -1 is out of range (allowed: 0 <= "
            "noise)\n");
  EXPECT_FALSE(fs::exists(dir));
  r = floc("run /nonexistent/scene.toml -o " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "floc: /nonexistent/scene.toml: no such scene file (allowed: a TOML file, or the "
            "name of a shipped scene: floc scenes lists them)\n");
  r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + dir.string() +
           " --set start.min_distance=1.9 -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("floc: cannot place agent"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir));
  r = floc("run " + test::scene_path("paper-n200.toml") + " --threads 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--threads"), std::string::npos) << r.out;
  // Jobs beyond this machine's memory or the step counter: refused up front, one line.
  for (const std::string sets :
       {"--set model.agents=10000000 --set model.cutoff=1e9",
        "--set run.duration=1e12 --set integrator.dt=1e-5", "--set model.box=1e-320"}) {
    r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + dir.string() + " " + sets);
    EXPECT_EQ(r.code, 2) << sets << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_FALSE(fs::exists(dir)) << sets;
  }
}

TEST(RunCommand, UnwritableOutputDirectory) {
  const auto r = floc("run " + test::scene_path("paper-n200.toml") +
                      " -o /proc/floc-cannot-write --set run.duration=0.01 -q");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc: cannot create output directory /proc/floc-cannot-write: ", 0), 0u)
      << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
}

TEST(RunCommand, InterruptLeavesPartialFilesMarked) {
  const auto dir = test::scratch("run-interrupt");
  // Once the run has started writing, it is interrupted.
  EXPECT_EQ(test::floc_interrupted("run " + test::scene_path("paper-n200.toml") + " -o " +
                                       dir.string() + " --set run.duration=100000 -q",
                                   dir / "efficiency.tsv.part"),
            130);
  EXPECT_FALSE(fs::exists(dir / "efficiency.tsv"));
  EXPECT_TRUE(fs::exists(dir / "efficiency.tsv.part"));
  EXPECT_NE(test::read_text(dir / "run.json").find("\"status\": \"interrupted\""),
            std::string::npos);
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

// The command line: --set takes one value (a scene path after it stays positional), floc
// alone prints the usage, and floc scene prints a scene floc reads back.
TEST(CommandLine, SetBeforeTheSceneAndUsageAndScene) {
  const auto dir = test::scratch("cli-set-first");
  auto r = test::floc("run --set run.duration=0.5 " + test::scene_path("paper-n200.toml") +
                      " -q -o " + dir.string() + " --set model.noise=3");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"duration\": 0.5"), std::string::npos);
  EXPECT_NE(json.find("\"noise\": 3.0"), std::string::npos) << json;
  r = test::floc("");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("Usage:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("snapshot"), std::string::npos) << r.out;
  const auto toml = dir.parent_path() / "cli-set-first.toml";
  r = test::floc("scene " + test::scene_path("fig2.toml") + " --set model.noise=2.5");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ofstream(toml) << r.out;
  const auto again = test::floc("scene " + toml.string());
  EXPECT_EQ(again.out, r.out);
  EXPECT_NE(r.out.find("noise = 2.5\n"), std::string::npos) << r.out;
}

// Command-line mistakes: one line in floc's words with the nearest name, then the help of the
// command it was for; exit 2.
TEST(CommandLine, MistakesGetOneLineWithASuggestionAndTheCommandsHelp) {
  const std::string scene = test::scene_path("paper-n200.toml");
  struct Case {
    std::string args, first_line, help;
  };
  const std::vector<Case> cases{
      {"runn " + scene,
       "floc: runn is not a command (did you mean run?) (allowed: run, render, keys, snapshot, "
       "compare, scene, serve, scenes, experiment, completion)",
       "Usage: floc [OPTIONS] [SUBCOMMAND]"},
      {"run " + scene + " --treads 2",
       "floc run: unknown option --treads (did you mean --threads?)",
       "Usage: floc run [OPTIONS] [scene]"},
      {"experiment bogus",
       "floc experiment: bogus is not an experiment (allowed: ensemble, noise, delay, encounter, "
       "structure)",
       "Usage: floc experiment [OPTIONS] SUBCOMMAND"},
      {"experiment noisy",
       "floc experiment: noisy is not an experiment (did you mean noise?) "
       "(allowed: ensemble, noise, delay, encounter, structure)",
       "Usage: floc experiment"},
      {"experiment", "floc experiment needs one of: ensemble, noise, delay, encounter, structure",
       "Usage: floc experiment"},
      {"experiment noise --quick --threads 2",
       "floc: --threads does not apply to an experiment: each of its runs takes one thread "
       "(allowed: --jobs N, how many runs at once)",
       ""},
      {"experiment delay --force",
       "floc: --force does not apply to an experiment: it resumes in its own directory and "
       "refuses another's (allowed: a new -o DIR)",
       ""},
      {"snapshot " + scene + " --at -1", "floc snapshot: --at: got -1 (allowed: 0 to 1e+12 s)",
       "Usage: floc snapshot [OPTIONS] [scene]"},
      {"run " + scene + " --threads 0",
       "floc run: --threads: got 0 (allowed: a whole number 1 to 1024)", "Usage: floc run"},
      {"snapshot " + scene + " --at 1 --size 100x8",
       "floc snapshot: --size: got 100x8: render.height = 8 is out of range (allowed: 16 <= "
       "height <= 8192)",
       "Usage: floc snapshot"},
      {"snapshot " + scene + " --at 1 --size 64",
       "floc snapshot: --size: got 64 (allowed: "
       "WIDTHxHEIGHT in pixels, e.g. 640x360)",
       "Usage: floc snapshot"},
      {"render " + scene + " --egl-device gpu",
       "floc render: --egl-device: got 'gpu' (allowed: auto, software, surfaceless, default, "
       "none or a device index 0, 1, ...)",
       "Usage: floc render"},
      {"serve " + scene + " --bind 999.1.1.1",
       "floc serve: --bind: got 999.1.1.1 (allowed: an IPv4 or IPv6 address, e.g. 127.0.0.1, "
       "::1 or 0.0.0.0, or localhost)",
       "Usage: floc serve"},
  };
  for (const Case& c : cases) {
    const auto r = test::floc(c.args);
    EXPECT_EQ(r.code, 2) << c.args;
    EXPECT_EQ(r.out.substr(0, r.out.find('\n')), c.first_line) << c.args;
    EXPECT_NE(r.out.find(c.help), std::string::npos) << c.args << "\n" << r.out;
  }
}

// A scene given by the name of a shipped one, when no such file is here; floc scenes lists them.
TEST(CommandLine, AShippedSceneByNameAndTheList) {
  auto r = test::floc("scenes");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(
      r.out.find("\nfig2                    The default demo: the paper's Fig. 2 as a movie."),
      std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("\npaper-n200              "), std::string::npos) << r.out;
  r = test::floc("scene fig2 --set model.noise=7");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind("floc: fig2 is not a file here: using the shipped scene ", 0), 0u) << r.out;
  EXPECT_NE(r.out.find("scenes/fig2.toml\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("noise = 7.0"), std::string::npos) << r.out;
  r = test::floc("scene nosuchscene");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("nosuchscene: no such scene file"), std::string::npos) << r.out;
}

// floc keys marks the live keys, and filters by section, by a key's start, and --live.
TEST(CommandLine, KeysMarksTheLiveOnesAndFilters) {
  auto r = test::floc("keys");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("  model.noise = 0.0  (live)\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("  model.agents = 200\n"), std::string::npos) << r.out;
  r = test::floc("keys render");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("[render]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("[model]"), std::string::npos) << r.out;
  r = test::floc("keys model.no");
  EXPECT_NE(r.out.find("model.noise_convention"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("model.agents"), std::string::npos) << r.out;
  r = test::floc("keys --live");
  EXPECT_NE(r.out.find("model.noise"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("model.agents"), std::string::npos) << r.out;
  r = test::floc("keys rendr");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc: no scene key starts with rendr (did you mean render?)", 0), 0u)
      << r.out;
}

// FLOC_SIMD forces the kernels' target: the same numbers on each; a target that does not
// exist is refused up front, naming the allowed ones, and nothing is written.
TEST(RunCommand, FlocSimdPicksTheKernelsWithTheSameNumbers) {
  const auto dir = test::scratch("run-simd");
  const std::string scene = test::scene_path("paper-n200.toml") + " --set run.duration=3 -q";
  const auto plain = test::floc("run " + scene + " -o " + (dir / "best").string());
  ASSERT_EQ(plain.code, 0) << plain.out;
  const std::string want = test::read_bytes(dir / "best" / "efficiency.tsv");
  ASSERT_FALSE(want.empty());
  for (const std::string target : {"scalar", "avx2", "avx512"}) {
    const auto r =
        test::floc_env("FLOC_SIMD=" + target, "run " + scene + " -o " + (dir / target).string());
    if (r.code != 0) {  // a target this CPU lacks: refused with the reason
      EXPECT_EQ(r.code, 2) << r.out;
      EXPECT_NE(r.out.find("this CPU or build cannot run it"), std::string::npos) << r.out;
      continue;
    }
    EXPECT_EQ(test::read_bytes(dir / target / "efficiency.tsv"), want) << target;
    EXPECT_NE(test::read_text(dir / target / "run.json").find("\"simd\": \"" + target + "\""),
              std::string::npos)
        << target;
  }
  const auto bad =
      test::floc_env("FLOC_SIMD=avx9", "run " + scene + " -o " + (dir / "bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("FLOC_SIMD=avx9: allowed scalar, avx2, avx512"), std::string::npos)
      << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
}

}  // namespace
}  // namespace floc
