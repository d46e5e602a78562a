// Experiments spread over processes: shards (--shard K/N, then --merge) and MPI ranks
// (mpirun -np 2) give byte for byte the files of one process doing every run.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>

#include "app/cli_util.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

std::string tables(const fs::path& dir, const std::vector<std::string>& files) {
  std::string all;
  for (const std::string& f : files) {
    const std::string bytes = test::read_bytes(dir / f);
    EXPECT_FALSE(bytes.empty()) << (dir / f);
    all += bytes;
  }
  return all;
}

const std::string kEnsemble = "experiment ensemble " + test::scene_path("paper-n200.toml") +
                              " --seeds 5 --set run.duration=20 -q";
const std::vector<std::string> kEnsembleFiles{"ensemble.tsv", "histogram.tsv", "fig4-ordering.svg",
                                              "fig5-distribution.svg",
                                              "runs/seed-4/efficiency.tsv"};

TEST(Shards, ShardedThenMergedIsTheWholeEnsemble) {
  const auto whole = test::scratch("shards-whole"), parts = test::scratch("shards-parts");
  ASSERT_EQ(test::floc(kEnsemble + " -o " + whole.string()).code, 0);
  const auto first = test::floc(kEnsemble + " --shard 1/3 -o " + parts.string());
  ASSERT_EQ(first.code, 0) << first.out;
  EXPECT_FALSE(fs::exists(parts / "ensemble.tsv"));  // a shard writes no tables
  // Shard 1 of 3 has runs 0 and 3: seeds 1 and 4.
  EXPECT_TRUE(fs::exists(parts / "runs" / "seed-4" / "efficiency.tsv"));
  EXPECT_FALSE(fs::exists(parts / "runs" / "seed-2"));
  // A merge before every shard is done names what is missing.
  const auto early = test::floc(kEnsemble + " --merge -o " + parts.string());
  EXPECT_EQ(early.code, 2);
  EXPECT_NE(early.out.find("3 of 5 runs"), std::string::npos) << early.out;
  EXPECT_NE(early.out.find("before --merge"), std::string::npos) << early.out;
  ASSERT_EQ(test::floc(kEnsemble + " --shard 3/3 -o " + parts.string()).code, 0);
  ASSERT_EQ(test::floc(kEnsemble + " --shard 2/3 -o " + parts.string()).code, 0);
  const auto merged = test::floc(kEnsemble + " --merge -o " + parts.string());
  ASSERT_EQ(merged.code, 0) << merged.out;
  EXPECT_TRUE(tables(whole, kEnsembleFiles) == tables(parts, kEnsembleFiles));

  for (const char* bad : {"0/2", "3/2", "2", "1/2x", "a/b"}) {
    const auto r =
        test::floc(kEnsemble + " --shard " + bad + " -o " + test::scratch("shards-bad").string());
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.out.find("expected K/N with 1 <= K <= N"), std::string::npos) << r.out;
  }
}

TEST(Shards, ManyShardsStartingTogetherClaimTheDirectoryOnce) {
  // A job array starts its tasks at the same moment: each writes the spec under its own
  // name and links it; none may fail or see another's half-written spec.
  const auto parts = test::scratch("shards-together");
  const std::string eight = "experiment ensemble " + test::scene_path("paper-n200.toml") +
                            " --seeds 8 --set run.duration=10 -q";
  std::string cmd = "cd " + parts.parent_path().string() + " && ( ";
  for (int k = 1; k <= 8; ++k)
    cmd += std::string(FLOC_EXE) + " " + eight + " --shard " + std::to_string(k) + "/8 -o " +
           parts.string() + " > " + parts.string() + "-" + std::to_string(k) +
           ".log 2>&1 || echo failed " + std::to_string(k) + " & ";
  cmd += "wait )";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[256];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  pclose(p);
  EXPECT_EQ(out.find("failed"), std::string::npos) << out;
  const auto merged = test::floc(eight + " --merge -o " + parts.string());
  EXPECT_EQ(merged.code, 0) << merged.out;
  for (const auto& e : fs::directory_iterator(parts))
    EXPECT_EQ(e.path().filename().string().find(".part"), std::string::npos) << e.path();
}

TEST(Shards, TheEncounterAndTheNoiseExperimentShardToo) {
  const std::string encounter = "experiment encounter " + test::scene_path("fig3-encounter.toml") +
                                " --set integrator.dt=1e-3 --d 1,2 --phi 60,120 -q";
  const auto whole = test::scratch("shards-enc-whole"), parts = test::scratch("shards-enc-parts");
  ASSERT_EQ(test::floc(encounter + " -o " + whole.string()).code, 0);
  ASSERT_EQ(test::floc(encounter + " --shard 2/2 -o " + parts.string()).code, 0);
  ASSERT_EQ(test::floc(encounter + " --shard 1/2 -o " + parts.string()).code, 0);
  ASSERT_EQ(test::floc(encounter + " --merge -o " + parts.string()).code, 0);
  const std::vector<std::string> files{"encounter.tsv", "threshold.tsv", "encounter.json",
                                       "fig3-encounter.svg"};
  EXPECT_TRUE(tables(whole, files) == tables(parts, files));

  const std::string noise = "experiment noise " + test::scene_path("paper-n200.toml") +
                            " --noise 0,3000 --seeds 1 --set run.duration=10"
                            " --set start.equilibration=20 -q";
  const auto nw = test::scratch("shards-noise-whole"), np = test::scratch("shards-noise-parts");
  ASSERT_EQ(test::floc(noise + " -o " + nw.string()).code, 0);
  ASSERT_EQ(test::floc(noise + " --shard 1/2 -o " + np.string()).code, 0);
  ASSERT_EQ(test::floc(noise + " --shard 2/2 -o " + np.string()).code, 0);
  ASSERT_EQ(test::floc(noise + " --merge -o " + np.string()).code, 0);
  EXPECT_TRUE(tables(nw, {"noise.tsv", "final.tsv"}) == tables(np, {"noise.tsv", "final.tsv"}));
}

TEST(Mpi, TwoRanksWriteTheFilesOfOneProcess) {
#ifndef FLOC_TEST_MPIRUN
  GTEST_SKIP() << "floc was built without MPI (libopenmpi-dev not found)";
#else
  const auto whole = test::scratch("mpi-whole"), ranks = test::scratch("mpi-ranks");
  ASSERT_EQ(test::floc(kEnsemble + " -o " + whole.string()).code, 0);
  // As root, Open MPI needs to be told that this is meant.
  const std::string cmd = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                          std::string(FLOC_TEST_MPIRUN) + " --oversubscribe -np 2 " + FLOC_EXE +
                          " " + kEnsemble + " -o " + ranks.string() + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_TRUE(tables(whole, kEnsembleFiles) == tables(ranks, kEnsembleFiles));
  // One list of files on stdout (rank 0's), not one per rank.
  std::size_t listed = 0;
  for (std::size_t at = 0; (at = out.find("ensemble.tsv\n", at)) != std::string::npos; ++at)
    ++listed;
  EXPECT_EQ(listed, 1u) << out;
  // --shard under mpirun is refused: the ranks share the runs.
  const std::string both = "env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " +
                           std::string(FLOC_TEST_MPIRUN) + " --oversubscribe -np 2 " + FLOC_EXE +
                           " " + kEnsemble + " --shard 1/2 -o " +
                           test::scratch("mpi-shard").string() + " >/dev/null 2>&1";
  EXPECT_NE(std::system(both.c_str()), 0);
#endif
}

}  // namespace
}  // namespace floc
