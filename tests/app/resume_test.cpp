// Checkpoints and `floc run --resume` through the real binary: a run killed with SIGKILL
// (or stopped with SIGINT) and resumed ends with the efficiency log, the trajectory and the
// final checkpoint byte-identical to an uninterrupted run's.

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "cli_util.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;

// Starts `args` in the background, waits until `ready` exists, then sends `sig`.
int run_and_signal(const std::string& args, const fs::path& ready, int sig) {
  return test::floc_interrupted(args, ready, sig, std::chrono::milliseconds(200));
}

void expect_same_outputs(const fs::path& a, const fs::path& b, const std::string& trajectory) {
  EXPECT_TRUE(test::read_bytes(a / "efficiency.tsv") == test::read_bytes(b / "efficiency.tsv"));
  EXPECT_TRUE(test::read_bytes(a / trajectory) == test::read_bytes(b / trajectory)) << trajectory;
  // The end checkpoint holds the final state (agents, histories, step).
  EXPECT_TRUE(test::read_bytes(a / "checkpoint.floc") == test::read_bytes(b / "checkpoint.floc"));
  for (const auto& e : fs::directory_iterator(b)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".part"), std::string::npos) << name;
    EXPECT_EQ(name.find(".seg"), std::string::npos) << name;
  }
}

const std::string kScene = test::scene_path("paper-n200.toml") +
                           " -q --set model.noise=20 --set model.delay=0.01"
                           " --set run.checkpoint_minutes=0.004";  // every 0.24 s

TEST(Resume, AfterSigkillTheRunIsByteIdentical) {
  const auto whole = test::scratch("resume-kill-whole");
  const auto killed = test::scratch("resume-kill");
  const std::string args = kScene +
                           " --set run.duration=200 --set output.trajectory=t.h5"
                           " --set output.trajectory_every=0.05";
  ASSERT_EQ(floc("run " + args + " -o " + whole.string()).code, 0);
  const int code =
      run_and_signal("run " + args + " -o " + killed.string(), killed / "checkpoint.floc", SIGKILL);
  ASSERT_EQ(code, 128 + SIGKILL) << "the run ended before it was killed";
  ASSERT_FALSE(fs::exists(killed / "efficiency.tsv"));
  const auto r = floc("run --resume " + killed.string());
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_outputs(whole, killed, "t.h5");
  EXPECT_NE(test::read_text(killed / "run.json").find("\"resumed\": true"), std::string::npos);
}

TEST(Resume, AcrossSceneEventsTheRunIsByteIdentical) {
  // Events before and after the kill change the delay (the force history's length), the
  // noise and the cutoff; the resumed run applies those of the checkpoint first.
  const auto whole = test::scratch("resume-events-whole");
  const auto killed = test::scratch("resume-events");
  fs::create_directories(whole.parent_path());
  const fs::path scene = whole.parent_path() / "resume-events.toml";
  std::ofstream(scene)
      << "[[events]]\nt = 1.0\nset = { \"model.delay\" = 0.03, \"model.noise\" = 60 }\n"
         "[[events]]\nt = 120.0\nset = { \"model.noise\" = 5, \"model.cutoff\" = 7 }\n"
         "[[events]]\nt = 160.0\nset = { \"model.delay\" = 0.0 }\n";
  const std::string args = scene.string() + " " + kScene.substr(kScene.find(" -q")) +
                           " --set run.duration=200 --set output.trajectory=t.h5"
                           " --set output.trajectory_every=0.5";
  ASSERT_EQ(floc("run " + args + " -o " + whole.string()).code, 0);
  const int code =
      run_and_signal("run " + args + " -o " + killed.string(), killed / "checkpoint.floc", SIGKILL);
  ASSERT_EQ(code, 128 + SIGKILL) << "the run ended before it was killed";
  const auto r = floc("run --resume " + killed.string());
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_outputs(whole, killed, "t.h5");
  EXPECT_NE(test::read_text(killed / "run.json").find("\"events_applied\": 3"), std::string::npos);
}

TEST(Resume, TheStructureLogGoesOnByteIdentical) {
  const auto whole = test::scratch("resume-structure-whole");
  const auto killed = test::scratch("resume-structure");
  const std::string args = kScene + " --set run.duration=200 --set output.structure=true"
                                    " --set output.trajectory=t.xyz --set output.trajectory_every=50";
  ASSERT_EQ(floc("run " + args + " -o " + whole.string()).code, 0);
  const int code =
      run_and_signal("run " + args + " -o " + killed.string(), killed / "checkpoint.floc", SIGKILL);
  ASSERT_EQ(code, 128 + SIGKILL) << "the run ended before it was killed";
  ASSERT_FALSE(fs::exists(killed / "structure.tsv"));
  const auto r = floc("run --resume " + killed.string());
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_outputs(whole, killed, "t.xyz");
  for (const char* f : {"structure.tsv", "gr.tsv"})
    EXPECT_TRUE(test::read_bytes(whole / f) == test::read_bytes(killed / f)) << f;
  // One structure line per efficiency line, at the same times.
  std::istringstream e(test::read_text(whole / "efficiency.tsv")),
      q(test::read_text(whole / "structure.tsv"));
  std::string le, lq;
  int lines = 0;
  while (std::getline(e, le) && std::getline(q, lq)) {
    if (lines++ > 0) {
      EXPECT_EQ(le.substr(0, le.find('\t')), lq.substr(0, lq.find('\t')));
    }
  }
  EXPECT_FALSE(std::getline(q, lq));
  EXPECT_GT(lines, 50);
}

TEST(Resume, AfterSigintTheRunIsByteIdenticalExtendedXyz) {
  const auto whole = test::scratch("resume-int-whole");
  const auto stopped = test::scratch("resume-int");
  const std::string args = kScene +
                           " --set run.duration=120 --set output.trajectory=t.xyz"
                           " --set output.trajectory_every=0.5";
  ASSERT_EQ(floc("run " + args + " -o " + whole.string()).code, 0);
  const int code = run_and_signal("run " + args + " -o " + stopped.string(),
                                  stopped / "efficiency.tsv.part", SIGINT);
  ASSERT_EQ(code, 130);
  EXPECT_NE(test::read_text(stopped / "run.json").find("\"status\": \"interrupted\""),
            std::string::npos);
  EXPECT_TRUE(fs::exists(stopped / "t.xyz.part"));
  const auto r = floc("run --resume " + stopped.string());
  ASSERT_EQ(r.code, 0) << r.out;
  expect_same_outputs(whole, stopped, "t.xyz");
}

TEST(Resume, AnInterruptedRunSaysHowToGoOnAndTheResumeWhereItPicksUp) {
  const auto dir = test::scratch("resume-says");
  const fs::path log = dir.parent_path() / "resume-says.log";
  const int code = test::floc_interrupted(
      "run " + kScene + " --set run.duration=600 -o " + dir.string(), dir / "efficiency.tsv.part",
      SIGINT, std::chrono::milliseconds(200), log);
  ASSERT_EQ(code, 130);
  const std::string said = test::read_text(log);
  EXPECT_NE(said.find("; go on with: floc run --resume " + dir.string() + "\n"), std::string::npos)
      << said;
  // The resume says where it picks up (once its stop handlers are in place), and is stopped
  // there again: no need to run it to the end.
  const fs::path again = dir.parent_path() / "resume-says-again.log";
  fs::remove(again);  // (an earlier run's would say "resuming" before this one does)
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(FLOC_EXE) + " run --resume " + dir.string() + " 2>" + again.string();
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  const std::string wanted = "floc run: resuming " + dir.string() + " from t = ";
  for (int i = 0; i < 24000 && test::read_text(again).find(wanted) == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  const std::string resumed = test::read_text(again);
  EXPECT_NE(resumed.find(wanted), std::string::npos) << resumed;
  // (0 if it was done before the signal came)
  EXPECT_TRUE(WIFEXITED(status) && (WEXITSTATUS(status) == 130 || WEXITSTATUS(status) == 0))
      << "status " << status << ": " << resumed;
}

TEST(Resume, ASecondSignalExitsAtOnce) {
  const auto dir = test::scratch("resume-second-signal");
  fs::create_directories(dir.parent_path());
  const fs::path log = dir.parent_path() / "resume-second-signal.log";
  const pid_t pid = fork();
  if (pid == 0) {
    // 20000 agents: the equilibration looks for a stop every 100000 steps, which takes
    // minutes here, so the second signal always comes while the first waits.
    const std::string cmd = "exec " + std::string(FLOC_EXE) + " run " + kScene +
                            " --set model.agents=20000 --set model.box=232"
                            " --set start.state=ordered --set start.equilibration=1e5"
                            " -o " +
                            dir.string() + " 2>" + log.string();
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  // The output directory exists once the stop handlers are in place.
  for (int i = 0; i < 60000 && !fs::exists(dir); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGINT);
  // Signals sent close together can arrive as one: signal until the process has gone (the
  // first asks for a stop at the next safe point, minutes away; a later one exits at once).
  int status = 0;
  pid_t done = 0;
  for (int i = 0; i < 6000 && done == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    done = waitpid(pid, &status, WNOHANG);
    if (done == 0) kill(pid, SIGINT);
  }
  if (done == 0) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
    FAIL() << "floc did not exit within two minutes of the second signal";
  }
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string err = test::read_text(log);
  EXPECT_NE(err.find("floc: second signal: exiting at once"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "run.json"));  // it did not wait to write it
}

TEST(Resume, CompleteOrMissingCheckpointsAreRefused) {
  const auto dir = test::scratch("resume-refused");
  ASSERT_EQ(floc("run " + kScene + " --set run.duration=1 -o " + dir.string()).code, 0);
  auto r = floc("run --resume " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "floc: " + dir.string() +
                       "/checkpoint.floc: the job is complete, there is "
                       "nothing to resume (start.from = \"" +
                       dir.string() + "/checkpoint.floc\" starts a new run from its end)\n");
  r = floc("run --resume " + dir.string() + "/nothing");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out.rfind("floc: " + dir.string() + "/nothing/checkpoint.floc: cannot read", 0), 0u)
      << r.out;
  r = floc("run --resume " + dir.string() + " " + kScene);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("--resume DIR takes no scene"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace floc
