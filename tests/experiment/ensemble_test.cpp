// Ensemble statistics against hand-computed values, and `floc experiment ensemble` through
// the binary: each run's files are those of running it alone, any number of jobs gives the
// same files, and an interrupted ensemble goes on to the same result.

#include "experiment/ensemble.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "app/cli_util.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

TEST(EnsembleStats, MeanSpreadHistogramAndBinderByHand) {
  // Three runs, two times: E = (0.1, 0.2, 0.6) and (1.0, 0.995, 0.5).
  const std::vector<EfficiencySeries> runs{
      {{0, 10}, {0.1, 1.0}}, {{0, 10}, {0.2, 0.995}}, {{0, 10}, {0.6, 0.5}}};
  const EnsembleStats s = ensemble_stats(runs);
  ASSERT_EQ(s.t, (std::vector<double>{0, 10}));
  EXPECT_EQ(s.runs, 3);
  EXPECT_NEAR(s.mean[0], 0.3, 1e-15);
  // <E^2> = (0.01 + 0.04 + 0.36) / 3 = 0.13666..., minus 0.09: 0.046666...
  EXPECT_NEAR(s.stddev[0], std::sqrt(0.41 / 3 - 0.09), 1e-15);
  // <E^4> = (1e-4 + 16e-4 + 0.1296) / 3; B = 1 - <E^4> / (3 <E^2>^2)
  EXPECT_NEAR(s.binder[0], 1 - (0.1313 / 3) / (3 * (0.41 / 3) * (0.41 / 3)), 1e-13);
  EXPECT_EQ(s.histogram[0][10], 1);  // 0.1
  EXPECT_EQ(s.histogram[0][20], 1);  // 0.2
  EXPECT_EQ(s.histogram[0][60], 1);  // 0.6
  EXPECT_EQ(s.histogram[1][99], 2);  // 1.0 and 0.995 in the last bin
  EXPECT_EQ(s.histogram[1][50], 1);
  int total = 0;
  for (int c : s.histogram[1]) total += c;
  EXPECT_EQ(total, 3);
  // Identical E everywhere: B = 1 - 1/3.
  const EnsembleStats same = ensemble_stats({{{0}, {0.4}}, {{0}, {0.4}}});
  EXPECT_NEAR(same.binder[0], 2.0 / 3.0, 1e-15);
  EXPECT_EQ(same.stddev[0], 0);
  const std::string tsv = ensemble_tsv(s, 200);
  EXPECT_EQ(tsv.substr(0, tsv.find('\n')), "t\truns\tmean_E\tstd_E\tbinder\tbinder_per_agent");
  EXPECT_NE(histogram_tsv(s).find("\tE_0.99\n"), std::string::npos);
}

// Near E = 1 the spread of the runs survives: <E^2> - <E>^2 would cancel to 0 or to
// multiples of 1e-8 there (the defect the deviations fix).
TEST(EnsembleStats, TheSpreadOfRunsNearOneIsNotLostToCancellation) {
  const double a = 1 - 3e-9, b = 1 - 1e-9;
  const EnsembleStats s = ensemble_stats({{{0}, {a}}, {{0}, {b}}});
  EXPECT_NEAR(s.stddev[0], (b - a) / 2, 1e-16);
}

TEST(EnsembleStats, OrderingTimesAreTheFirstLoggedTimesAtEachLevel) {
  const std::vector<EfficiencySeries> runs{{{0, 10, 100, 1000}, {0.1, 0.6, 0.95, 0.99}},
                                           {{0, 10, 100, 1000}, {0.1, 0.2, 0.3, 0.4}}};
  EXPECT_EQ(ordering_tsv(runs, {"seed-1", "seed-2"}),
            "run\tt_E_0.5\tt_E_0.9\tE_end\n"
            "seed-1\t10\t100\t0.99\n"
            "seed-2\t-\t-\t0.4\n");
}

TEST(EnsembleStats, RunsOnOtherSchedulesAreRefused) {
  EXPECT_THROW(ensemble_stats({}), std::invalid_argument);
  EXPECT_THROW(ensemble_stats({{{0, 1}, {0.1, 0.2}}, {{0, 2}, {0.1, 0.2}}}), std::invalid_argument);
}

std::string files_of(const fs::path& dir) {
  std::string all;
  for (const char* f : {"ensemble.tsv", "histogram.tsv"}) all += test::read_bytes(dir / f);
  for (int s = 3; s <= 6; ++s)
    all += test::read_bytes(dir / "runs" / ("seed-" + std::to_string(s)) / "efficiency.tsv");
  return all;
}

const std::string kEnsemble = "experiment ensemble " + test::scene_path("paper-n200.toml") +
                              " --seeds 4 --first-seed 3 --set run.duration=30 -q"
                              " --set model.noise=10";

TEST(EnsembleCommand, EachRunIsTheRunAloneAndJobsDoNotMatter) {
  const auto one = test::scratch("ensemble-j1"), two = test::scratch("ensemble-j2");
  const auto alone = test::scratch("ensemble-alone");
  const fs::path progress = test::scratch("ensemble-progress.json");  // removed, not made
  ASSERT_EQ(test::floc(kEnsemble + " --jobs 1 -o " + one.string() + " --progress-file " +
                       progress.string())
                .code,
            0);
  ASSERT_EQ(test::floc(kEnsemble + " --jobs 2 -o " + two.string()).code, 0);
  // -q prints nothing, but the progress file is kept, and says the runs are done.
  const std::string said = test::read_bytes(progress);
  EXPECT_NE(said.find("\"fraction\":1.0"), std::string::npos) << said;
  EXPECT_TRUE(files_of(one) == files_of(two));
  for (const char* f : {"fig4-ordering.png", "fig4-ordering.pdf", "fig5-distribution.svg"})
    EXPECT_GT(fs::file_size(one / f), 1000u) << f;
  ASSERT_EQ(test::floc("run " + test::scene_path("paper-n200.toml") +
                       " --set run.duration=30 --set model.noise=10 --set start.seed=5 -q -o " +
                       alone.string())
                .code,
            0);
  EXPECT_TRUE(test::read_bytes(alone / "efficiency.tsv") ==
              test::read_bytes(one / "runs" / "seed-5" / "efficiency.tsv"));
  // Another ensemble in the same directory is refused.
  const auto other = test::floc("experiment ensemble " + test::scene_path("paper-n200.toml") +
                                " --seeds 5 --set run.duration=30 -q -o " + one.string());
  EXPECT_EQ(other.code, 2);
  EXPECT_NE(other.out.find("holds another ensemble"), std::string::npos) << other.out;
}

TEST(EnsembleCommand, MoreSeedsGoOnFromTheRunsThere) {
  // Seeds 3 and 4 first, then 3 .. 6 in the same directory: the two runs there are kept and
  // the files are those of running 3 .. 6 at once.
  const auto grown = test::scratch("ensemble-grown"), whole = test::scratch("ensemble-whole4");
  const std::string base = "experiment ensemble " + test::scene_path("paper-n200.toml") +
                           " --first-seed 3 --set run.duration=30 -q --set model.noise=10";
  ASSERT_EQ(test::floc(base + " --seeds 2 -o " + grown.string()).code, 0);
  const std::string kept = test::read_text(grown / "runs" / "seed-3" / "run.json");
  const auto more = test::floc(base + " --seeds 4 -o " + grown.string());
  ASSERT_EQ(more.code, 0) << more.out;
  // Its wall time is in run.json: the same text is the same run, not a second one.
  EXPECT_EQ(test::read_text(grown / "runs" / "seed-3" / "run.json"), kept);
  ASSERT_EQ(test::floc(base + " --seeds 4 -o " + whole.string()).code, 0);
  EXPECT_TRUE(files_of(grown) == files_of(whole));
  EXPECT_EQ(test::read_text(grown / "ensemble.spec"), test::read_text(whole / "ensemble.spec"));
  // Fewer seeds, or seeds from elsewhere, are another experiment.
  for (const char* seeds : {" --seeds 3 --first-seed 3", " --seeds 4 --first-seed 4"}) {
    const auto r = test::floc("experiment ensemble " + test::scene_path("paper-n200.toml") +
                              " --set run.duration=30 -q --set model.noise=10" + seeds + " -o " +
                              grown.string());
    EXPECT_EQ(r.code, 2) << seeds;
    EXPECT_NE(r.out.find("holds another ensemble"), std::string::npos) << r.out;
  }
}

TEST(EnsembleCommand, SeveralSizesAtTheSceneDensity) {
  const auto dir = test::scratch("ensemble-sizes");
  const auto r =
      test::floc("experiment ensemble " + test::scene_path("paper-n200.toml") +
                 " --agents 100,25 --seeds 2 --set run.duration=10 -q -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f :
       {"ensemble-N-25.tsv", "ensemble-N-100.tsv", "histogram-N-25.tsv", "fig5-distribution.pdf"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  // N = 25 at the density of 200 in 50^3: L = 50 (25/200)^(1/3) = 25.
  const std::string json = test::read_text(dir / "runs" / "N-25-seed-2" / "run.json");
  EXPECT_NE(json.find("\"agents\": 25"), std::string::npos);
  EXPECT_NE(json.find("\"box\": 25.0"), std::string::npos) << json.substr(0, 400);
  // Its binder_per_agent is B / 25.
  std::istringstream t(test::read_text(dir / "ensemble-N-25.tsv"));
  std::string line;
  std::getline(t, line);
  std::getline(t, line);
  double time, mean, sd, b, per;
  int runs;
  std::istringstream f(line);
  ASSERT_TRUE(f >> time >> runs >> mean >> sd >> b >> per) << line;
  EXPECT_EQ(runs, 2);
  EXPECT_NEAR(per, b / 25, 1e-12);
}

TEST(EnsembleCommand, AnInterruptedEnsembleGoesOnToTheSameFiles) {
  const auto whole = test::scratch("ensemble-whole"), stopped = test::scratch("ensemble-stopped");
  // One run at a time: while the first run (seed 3) goes on, the other three have not begun.
  const std::string longer =
      kEnsemble + " --jobs 1 --set run.duration=150 --set run.checkpoint_minutes=0.002";
  ASSERT_EQ(test::floc(longer + " -o " + whole.string()).code, 0);
  // Stopped (SIGSTOP) once the first run has a checkpoint, so that it starts no other run
  // however long this test takes to signal it; then the stop signal, then on again.
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(FLOC_EXE) + " " + longer + " -o " +
                            stopped.string() + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  const fs::path first = stopped / "runs" / "seed-3" / "checkpoint.floc";
  for (int i = 0; i < 24000 && !fs::exists(first); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGSTOP);
  kill(pid, SIGINT);
  kill(pid, SIGCONT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130)
      << "status " << status << ": the ensemble was not stopped by the signal";
  EXPECT_FALSE(fs::exists(stopped / "ensemble.tsv"));
  const auto r = test::floc(longer + " -o " + stopped.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(files_of(whole) == files_of(stopped));
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

TEST(NoiseCommand, OrderedAndDisorderedStartsPerNoiseAndEachRunAsAlone) {
  const auto dir = test::scratch("noise-experiment"), alone = test::scratch("noise-alone");
  const std::string scene = test::scene_path("paper-n200.toml");
  const auto r = test::floc("experiment noise " + scene +
                            " --noise 0,3000 --seeds 2 --set run.duration=20"
                            " --set start.equilibration=30 -q -o " +
                            dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::istringstream table(test::read_text(dir / "noise.tsv"));
  std::string line;
  std::getline(table, line);
  EXPECT_EQ(line, "xi\tstart\truns\tmean_E\tstd_E");
  std::vector<std::pair<std::string, double>> rows;
  while (std::getline(table, line)) {
    char start[32];
    double xi = 0, mean = 0, sd = 0;
    int runs = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %31s %d %lf %lf", &xi, start, &runs, &mean, &sd), 5);
    EXPECT_EQ(runs, 2);
    rows.emplace_back(std::to_string(static_cast<int>(xi)) + start, mean);
  }
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_GT(rows[0].second, 0.99);                  // xi = 0, ordered: stays ordered
  EXPECT_LT(rows[1].second, 0.3);                   // xi = 0, disordered
  EXPECT_LT(rows[2].second, rows[0].second - 0.2);  // strong noise breaks the order
  // Each seed's ordered starts come from a flock equilibrated on its own: at xi = 0 the two
  // seeds' runs are not copies of one run.
  std::istringstream finals_table(test::read_text(dir / "final.tsv"));
  std::vector<std::string> xi0_ordered;
  while (std::getline(finals_table, line))
    if (line.rfind("0.0\tordered\t", 0) == 0) xi0_ordered.push_back(line.substr(line.rfind('\t')));
  ASSERT_EQ(xi0_ordered.size(), 2u);
  EXPECT_NE(xi0_ordered[0], xi0_ordered[1]);
  // An ordered run is `floc run` from its seed's equilibrated checkpoint with its noise and
  // seed.
  const std::string from = (dir / "equilibrated-2" / "checkpoint.floc").string();
  ASSERT_EQ(test::floc("run " + scene +
                       " --set run.duration=20 --set start.equilibration=30"
                       " --set model.noise=3000.0 --set start.seed=2 --set 'start.from=\"" +
                       from + "\"' -q -o " + alone.string())
                .code,
            0);
  EXPECT_TRUE(test::read_bytes(alone / "efficiency.tsv") ==
              test::read_bytes(dir / "runs" / "xi-3000.0-ordered-2" / "efficiency.tsv"));
  const std::string finals = test::read_text(dir / "final.tsv");
  EXPECT_EQ(std::count(finals.begin(), finals.end(), '\n'), 9);  // header + 2 x 2 x 2 runs
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

// Without --delays: the ordered starts at 0, 10, 20, 50 ms, the disordered ones also at 1 and
// 2 ms (the caption's slowing of ordering).
TEST(DelayCommand, TheDisorderedStartsAlsoRunTheCaptionsShortDelays) {
  const auto dir = test::scratch("delay-defaults");
  const auto r = test::floc("experiment delay " + test::scene_path("fig7-delay.toml") +
                            " --seeds 1 --set run.duration=0.5 -q -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::set<std::string> groups;
  std::istringstream table(test::read_text(dir / "delay.tsv"));
  std::string line;
  std::getline(table, line);
  while (std::getline(table, line))
    groups.insert(line.substr(0, line.find('\t', line.find('\t') + 1)));
  EXPECT_EQ(groups, (std::set<std::string>{"0.0\tordered", "0.01\tordered", "0.02\tordered",
                                           "0.05\tordered", "0.0\tdisordered", "0.001\tdisordered",
                                           "0.002\tdisordered", "0.01\tdisordered",
                                           "0.02\tdisordered", "0.05\tdisordered"}));
}

// --programs: the whole sweep once per integrator.program, a program column, a figure each.
TEST(DelayCommand, ProgramsRunTheModelAndThePublishedUpdateSideBySide) {
  const auto dir = test::scratch("delay-programs");
  const std::string scene = test::scene_path("fig7-delay.toml");
  const auto r = test::floc("experiment delay " + scene +
                            " --delays 0.02 --seeds 1 --programs floc,fij-floc-2016"
                            " --set run.duration=5 -q -o " +
                            dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string table = test::read_text(dir / "delay.tsv");
  EXPECT_EQ(table.substr(0, table.find('\n')), "program\tt_d\tstart\tt\truns\tmean_E\tstd_E");
  EXPECT_NE(table.find("\nfloc\t0.02\tordered\t"), std::string::npos);
  EXPECT_NE(table.find("\nfij-floc-2016\t0.02\tdisordered\t"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "fig7-delay-floc.png"));
  EXPECT_TRUE(fs::exists(dir / "fig7-delay-fij-floc-2016.png"));
  EXPECT_FALSE(
      test::read_bytes(dir / "runs" / "floc-td-0.02-ordered-1" / "efficiency.tsv") ==
      test::read_bytes(dir / "runs" / "fij-floc-2016-td-0.02-ordered-1" / "efficiency.tsv"));
  const auto bad = test::floc("experiment delay " + scene + " --programs floc,fortran -q -o " +
                              test::scratch("delay-bad-program").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("integrator.program"), std::string::npos) << bad.out;
}

TEST(DelayCommand, MeanEOfEachDelayAndStartAndBadDelaysRefused) {
  const auto dir = test::scratch("delay-experiment"), alone = test::scratch("delay-alone");
  const std::string scene = test::scene_path("fig7-delay.toml");
  const auto r =
      test::floc("experiment delay " + scene +
                 " --delays 0,0.05 --seeds 2 --set run.duration=10 -q -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string table = test::read_text(dir / "delay.tsv");
  EXPECT_EQ(table.substr(0, table.find('\n')), "t_d\tstart\tt\truns\tmean_E\tstd_E");
  for (const char* group :
       {"\n0.0\tordered\t", "\n0.0\tdisordered\t", "\n0.05\tordered\t", "\n0.05\tdisordered\t"})
    EXPECT_NE(table.find(group), std::string::npos) << group;
  ASSERT_EQ(test::floc("run " + scene +
                       " --set run.duration=10 --set model.delay=0.05"
                       " --set start.state=disordered --set start.seed=2 -q -o " +
                       alone.string())
                .code,
            0);
  EXPECT_TRUE(test::read_bytes(alone / "efficiency.tsv") ==
              test::read_bytes(dir / "runs" / "td-0.05-disordered-2" / "efficiency.tsv"));
  const auto bad = test::floc("experiment delay " + scene + " --delays 0.0015 -q -o " +
                              test::scratch("delay-bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(bad.out,
            "floc: --set model.delay=0.0015: model.delay = 0.0015 is not a whole multiple "
            "of integrator.dt = 0.001\n");
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

// --quick caps run.duration and start.equilibration; a smaller value the user gives stands.
TEST(QuickOption, CapsButKeepsSmallerValues) {
  const auto dir = test::scratch("quick-keeps-smaller");
  const auto r = test::floc("experiment noise " + test::scene_path("paper-n200.toml") +
                            " --quick --noise 0 --seeds 1 --set run.duration=2"
                            " --set start.equilibration=3 -q -o " +
                            dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string ordered = test::read_text(dir / "runs" / "xi-0.0-ordered-1" / "run.json");
  EXPECT_NE(ordered.find("\"simulated_time\": 2.0"), std::string::npos) << ordered;
  const std::string equilibrated = test::read_text(dir / "equilibrated-1" / "run.json");
  EXPECT_NE(equilibrated.find("\"equilibration_steps\": 3000,"), std::string::npos) << equilibrated;
  const std::string spec = test::read_text(dir / "noise.spec");
  EXPECT_EQ(spec.find("run.duration=1000"), std::string::npos) << spec;
}

TEST(ExperimentDirectory, AnotherKindOfExperimentsDirectoryIsRefused) {
  const auto dir = test::scratch("experiment-foreign");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "ensemble.spec") << "scene = x.toml\nseeds = 1..2\n";
  for (const std::string kind : {"noise", "delay", "structure", "encounter"}) {
    const std::string values = kind == "noise"       ? " --noise 0 --seeds 1"
                               : kind == "delay"     ? " --delays 0 --seeds 1"
                               : kind == "encounter" ? " --d 1 --phi 90"
                                                     : "";
    const std::string scene =
        test::scene_path(kind == "encounter" ? "fig3-encounter.toml" : "paper-n200.toml");
    const auto r =
        test::floc("experiment " + kind + " " + scene + values + " --quick -q -o " + dir.string());
    EXPECT_EQ(r.code, 2) << kind << ": " << r.out;
    EXPECT_NE(r.out.find(dir.string() + " holds an ensemble experiment"), std::string::npos)
        << kind << ": " << r.out;
    EXPECT_FALSE(fs::exists(dir / (kind + ".spec"))) << kind;
  }
}

TEST(ExperimentProgress, EachRunDoneSaysTheElapsedTimeAndTheEta) {
  const auto dir = test::scratch("experiment-progress");
  fs::remove_all(dir);
  const auto r = test::floc("experiment ensemble " + test::scene_path("paper-n200.toml") +
                            " --seeds 2 --jobs 1 --set run.duration=1 -o " + dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("1/2 runs done (elapsed "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(", ETA "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2/2 runs done (elapsed "), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(dir / "runs" / "seed-1.progress"));  // gone with its run
}

TEST(ExperimentDirectory, TheDefaultFolderNamesTheKindOnce) {
  const auto dir = test::scratch("experiment-default-folder");
  fs::create_directories(dir);
  const fs::path here = fs::current_path();
  fs::current_path(dir);  // the default -o is out/<scene>-<kind> under the current directory
  const auto r = test::floc("experiment encounter --quick --d 1 --phi 90 -q");
  fs::current_path(here);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "fig3-encounter" / "encounter.spec"));
  EXPECT_FALSE(fs::exists(dir / "out" / "fig3-encounter-encounter"));
}

}  // namespace
}  // namespace floc

namespace floc {
namespace {

// --figure-size, --dpi, --title: every experiment's figures as a journal wants them.
TEST(ExperimentFigures, SizeResolutionAndTitleFromTheCommandLine) {
  const auto dir = test::scratch("figure-style");
  const auto r = test::floc(
      "experiment encounter --quick --d 1 --phi 90 --figure-size 300x200"
      " --dpi 144 --title 'Fig. 3 (a)' -q -o " +
      dir.string());
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string png = test::read_text(dir / "fig3-encounter.png");
  ASSERT_GT(png.size(), 24u);
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 600u);  // 300 pt at 144 dpi
  EXPECT_EQ(be32(20), 400u);
  // The title is drawn: the same figure under its own title differs.
  const auto own = test::scratch("figure-style-own");
  ASSERT_EQ(test::floc("experiment encounter --quick --d 1 --phi 90 --figure-size 300x200"
                       " --dpi 144 -q -o " +
                       own.string())
                .code,
            0);
  EXPECT_NE(test::read_text(own / "fig3-encounter.png"), png);
  const auto bad = test::floc("experiment encounter --quick --figure-size 10x10 -q -o " +
                              test::scratch("figure-style-bad").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("--figure-size"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace floc
