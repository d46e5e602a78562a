// `floc render --from TRAJ` and output.trajectory end to end, through the real binary.
// Suites named *GLTest need EGL (llvmpipe is enough).

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>
#include <cmath>

#include <chrono>
#include <fstream>
#include <thread>

#include "cli_util.h"
#include "record/image_compare.h"

namespace floc {
namespace {

namespace fs = std::filesystem;
using test::floc;
using test::movie_frames;

const std::string kSmall =
    " --set render.width=320 --set render.height=240 --set render.frames=12"
    " --set render.start=1 --set render.schedule=log --set overlay.font_size=9 -q";

int lines(const std::string& s) {
  return static_cast<int>(std::count(s.begin(), s.end(), '\n'));
}

// The acceptance test of the trajectory round trip: a file written with
// output.trajectory_every = "render" films to the very same PNG frames, byte for byte.
TEST(RenderFromGLTest, RenderScheduleTrajectoryReRendersByteIdentical) {
  const auto direct = test::scratch("from-direct");
  const auto again = test::scratch("from-again");
  auto r = floc("render " + test::scene_path("fig2.toml") + " -o " + direct.string() + kSmall +
                " --set run.duration=3 --set output.png=true --set output.trajectory=traj.h5");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(direct / "traj.h5"));
  // The file alone: it carries its scene, so no scene file is needed.
  r = floc("render --from " + (direct / "traj.h5").string() + " -o " + again.string() + " -q");
  ASSERT_EQ(r.code, 0) << r.out;
  int compared = 0;
  for (const auto& e : fs::directory_iterator(direct / "frames")) {
    const fs::path other = again / "frames" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_TRUE(test::read_bytes(e.path()) == test::read_bytes(other)) << e.path().filename();
    ++compared;
  }
  EXPECT_EQ(compared, 12);
  EXPECT_TRUE(test::read_bytes(direct / "still.png") == test::read_bytes(again / "still.png"));
  EXPECT_FALSE(fs::exists(again / "traj.h5"));  // not copied unless asked for
  const std::string json = test::read_text(again / "run.json");
  EXPECT_NE(json.find("\"source\": \"trajectory "), std::string::npos) << json;
  EXPECT_NE(json.find("\"coarse_trail_frames\": 0"), std::string::npos) << json;
  // A second camera angle from the same file.
  const auto side = test::scratch("from-side");
  r = floc("render --from " + (direct / "traj.h5").string() + " -o " + side.string() +
           " -q --set camera.preset=top --set output.png=true");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(test::read_bytes(direct / "frames/frame_000011.png") !=
              test::read_bytes(side / "frames/frame_000011.png"));
}

TEST(RenderFromGLTest, LammpsDumpFilmsWithOneCoarseTrailWarning) {
  const auto dir = test::scratch("from-lammps");
  fs::create_directories(dir);
  const fs::path dump = dir.parent_path() / "from-lammps.dump";
  {
    std::ofstream out(dump);
    for (int k = 0; k < 20; ++k) {
      out << "ITEM: TIMESTEP\n"
          << 1000 * k << "\nITEM: NUMBER OF ATOMS\n30\n"
          << "ITEM: BOX BOUNDS pp pp pp\n0 20\n0 20\n0 20\nITEM: ATOMS id x y z vx vy vz\n";
      for (int i = 30; i >= 1; --i)
        out << i << " " << (i * 0.61 + 0.5 * k) << " " << i * 0.37 << " " << i * 0.53 << " 5 0 "
            << 0.1 * i << "\n";
    }
  }
  const auto r = floc("render --from " + dump.string() + " --dt 0.001 -o " + dir.string() +
                      " --set render.width=320 --set render.height=240 --set render.frames=10"
                      " --set output.png=true -q");
  ASSERT_EQ(r.code, 0) << r.out;
  // 1 s between stored states, a 0.4 s trail: one warning line, frames made anyway.
  // The warning, then the files: movie, frames/, efficiency.tsv, run.json.
  EXPECT_EQ(lines(r.out), 1 + 4) << r.out;
  EXPECT_NE(r.out.find("floc: warning: the trajectory has only 1 state(s) in the 0.4 s trail"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir / "frames/frame_000009.png"));
  EXPECT_EQ(movie_frames(dir / "movie.mp4"), 10);
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"trajectory_format\": \"lammps\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"trajectory_frames\": 20"), std::string::npos) << json;
}

// Any trajectory renders: a dump of positions and an extra column, without ITEM: TIME, gets
// its velocities from the displacement and says so, says what it took the times to be, and
// its E(t) axis fits the file's times (linear, as they are spaced). One warning each.
TEST(RenderFromGLTest, APositionsOnlyDumpWithoutTimesRendersAndSaysWhatWasAssumed) {
  const auto dir = test::scratch("from-positions");
  fs::create_directories(dir);
  const fs::path dump = dir.parent_path() / "from-positions.dump";
  {
    std::ofstream out(dump);
    for (int k = 0; k < 12; ++k) {
      out << "ITEM: TIMESTEP\n"
          << 50 * k << "\nITEM: NUMBER OF ATOMS\n20\n"
          << "ITEM: BOX BOUNDS pp pp pp\n0 20\n0 20\n0 20\nITEM: ATOMS id type x y z c_pe\n";
      for (int i = 1; i <= 20; ++i)
        out << i << " 1 " << std::fmod(i * 0.91 + 0.2 * k, 20.0) << " " << i * 0.37 << " "
            << i * 0.53 << " -" << i << "\n";
    }
  }
  const auto r = floc("render --from " + dump.string() + " -o " + dir.string() +
                      " --set render.width=320 --set render.height=240 --set render.frames=4"
                      " --set output.movie= --set output.png=true -q");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("from-positions.dump has no velocities: they are taken from the "
                       "displacement between stored states"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("has no times (ITEM: TIME): t is the step number in seconds; give the "
                       "seconds per step with --dt"),
            std::string::npos)
      << r.out;
  EXPECT_TRUE(fs::exists(dir / "frames/frame_000003.png"));
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"time_axis\": \"linear\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"plot_t_min\": 0.0"), std::string::npos) << json;
  EXPECT_NE(json.find("\"plot_t_max\": 550.0"), std::string::npos) << json;
  // With --dt the times are known: no word about them.
  const auto d = floc("render --from " + dump.string() + " --dt 0.01 -o " + dir.string() +
                      " --force --set render.width=320 --set render.height=240"
                      " --set render.frames=2 --set output.movie= -q");
  ASSERT_EQ(d.code, 0) << d.out;
  EXPECT_EQ(d.out.find("has no times"), std::string::npos) << d.out;
}

// render.color = "column:NAME": the file's own per-agent column (here a LAMMPS dump's c_pe)
// coloured on the colormap, and in the colour bar's name; a column the file lacks, or one
// asked of a simulation, is refused in one line naming what there is (exit 2).
TEST(RenderFromGLTest, ADumpsOwnColumnColoursItsAgents) {
  const auto dir = test::scratch("from-column");
  fs::create_directories(dir);
  const fs::path dump = dir / "pe.dump";
  {
    // Agent 1 on the left with c_pe = -1, agent 2 on the right with c_pe = +1 (ids out of
    // order in the file: the values follow the ids).
    std::ofstream out(dump);
    for (int k = 0; k < 3; ++k)
      out << "ITEM: TIMESTEP\n"
          << 10 * k << "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 50\n0 50\n0 50\n"
          << "ITEM: ATOMS id type x y z vx vy vz c_pe\n"
          << "2 1 " << 40 + 0.05 * k << " 25 25 5 0 0 1\n"
          << "1 1 " << 10 + 0.05 * k << " 25 25 5 0 0 -1\n";
  }
  const std::string view =
      " --set render.width=320 --set render.height=240 --set camera.elevation=90"
      " --set camera.azimuth=0 --set camera.projection=\"orthographic\" --set render.head_size=0.04"
      " --set render.colormap=\"coolwarm\" --set render.color_range=[-1,1] --set render.trail=0"
      " --set overlay.plot=false --set overlay.text=false --force";
  const fs::path png = dir / "pe.png";
  const auto r = floc("snapshot --from " + dump.string() + " --dt 0.001 --at 0.02 -o " +
                      png.string() + " --set render.color=\"column:c_pe\"" + view);
  ASSERT_EQ(r.code, 0) << r.out;
  const Image image = read_png(png.string());
  // Blue (the cold end) and red (the warm end) pixels in the cube, left of the legend.
  double blue_x = 0, red_x = 0;
  int blue = 0, red = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width * 3 / 4; ++x) {
      const std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
      if (p[2] > p[0] + 80) blue_x += x, ++blue;
      if (p[0] > p[2] + 80) red_x += x, ++red;
    }
  ASSERT_GT(blue, 20);
  ASSERT_GT(red, 20);
  EXPECT_LT(blue_x / blue + 50, red_x / red) << "c_pe -1 (agent 1, left) blue; +1 red";
  // The wrong name and a simulation: one line each, exit 2.
  const auto missing = floc("snapshot --from " + dump.string() + " --dt 0.001 --at 0.02 -o " +
                            png.string() + " --set render.color=\"column:pe\"" + view);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("render.color = \"column:pe\": " + dump.string() +
                             " has no per-agent column pe (allowed: type, c_pe)"),
            std::string::npos)
      << missing.out;
  const auto simulated = floc("snapshot fig2 --at 0.02 --force -o " + png.string() +
                              " --set render.color=\"column:c_pe\"");
  EXPECT_EQ(simulated.code, 2);
  EXPECT_NE(simulated.out.find("it needs floc render --from FILE"), std::string::npos)
      << simulated.out;
}

// render.highlight and overlay.labels name agents of the file (here 300, more than the
// scene's model.agents = 200): checked against the file's count, one line past it.
TEST(RenderFromGLTest, HighlightsAndLabelsNameTheFilesAgents) {
  const auto dir = test::scratch("from-many");
  fs::create_directories(dir);
  const fs::path dump = dir / "many.dump";
  {
    std::ofstream out(dump);
    for (int k = 0; k < 2; ++k) {
      out << "ITEM: TIMESTEP\n"
          << 10 * k << "\nITEM: NUMBER OF ATOMS\n300\nITEM: BOX BOUNDS pp pp pp\n0 50\n0 50\n0 50\n"
          << "ITEM: ATOMS id type x y z vx vy vz\n";
      for (int i = 1; i <= 300; ++i)
        out << i << " 1 " << std::fmod(i * 0.91, 50.0) << " " << std::fmod(i * 0.37, 50.0) << " "
            << std::fmod(i * 0.53, 50.0) << " 1 0 0\n";
    }
  }
  const fs::path png = dir / "many.png";
  const std::string common = "snapshot --from " + dump.string() + " --dt 0.001 --at 0.01 -o " +
                             png.string() + " --size 320x240 --force";
  const auto r = floc(common +
                      " --set render.highlight=[250] --set "
                      "'overlay.labels=[{text=\"last\",agent=299}]'");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(png));
  const auto past = floc(common + " --set render.highlight=[300]");
  EXPECT_EQ(past.code, 2);
  EXPECT_NE(past.out.find("render.highlight names agent 300 (allowed: 0 to " + dump.string() +
                          "'s agents - 1 = 299)"),
            std::string::npos)
      << past.out;
  const auto label = floc(common + " --set 'overlay.labels=[{text=\"x\",agent=300}]'");
  EXPECT_EQ(label.code, 2);
  EXPECT_NE(label.out.find("the label \"x\" is pinned to agent 300"), std::string::npos)
      << label.out;
  // A simulation: against model.agents, as the scene is read.
  const auto sim = floc("snapshot fig2 --at 0.01 --size 320x240 --force -o " + png.string() +
                        " --set 'overlay.labels=[{text=\"x\",agent=200}]'");
  EXPECT_EQ(sim.code, 2);
  EXPECT_NE(sim.out.find("pinned to agent 200 (allowed: 0 to model.agents - 1 = 199)"),
            std::string::npos)
      << sim.out;
}

// Broken files: one line naming the file, the frame and what is wrong; exit 2; nothing
// written (the file is checked whole before the output directory exists, so no EGL needed).
TEST(RenderFrom, BrokenFilesOneLineExit2NothingWritten) {
  const fs::path base = test::scratch("from-broken");
  fs::create_directories(base);
  auto frame = [](int n, const std::string& comment, double x) {
    std::string s = std::to_string(n) + "\n" + comment + "\n";
    for (int i = 0; i < n; ++i) s += "A " + std::to_string(x + i) + " 1 2 3 4 5\n";
    return s;
  };
  const std::string ok = "Lattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3:velo:R:3";
  struct Case {
    std::string name, text, message;
  };
  const std::vector<Case> cases = {
      {"truncated", frame(3, ok + " Time=0", 1) + "3\n" + ok + " Time=1\nA 1 2 3 4 5 6\n",
       "frame 1 (line 8): truncated: 1 of 3 atom lines"},
      {"n-changes", frame(3, ok + " Time=0", 1) + frame(2, ok + " Time=1", 1),
       "frame 1 (line 6): has 2 atoms, the first frame 3 (N must not change)"},
      {"no-box", frame(2, "Properties=species:S:1:pos:R:3:velo:R:3 Time=0", 1),
       "frame 0 (line 2): no box: the comment line has no Lattice=\"...\""},
      {"not-a-number",
       frame(2, ok + " Time=0", 1) + "2\n" + ok + " Time=1\nA 1 2 3 4 5 6\nA 1 x 3 4 5 6\n",
       "frame 1 (line 8): atom 1: a position or velocity is not a finite number"},
      {"non-finite",
       frame(2, ok + " Time=0", 1) + "2\n" + ok + " Time=1\nA 1 2 3 4 5 6\nA 1 2 nan 4 5 6\n",
       "frame 1 (line 8): atom 1: a position or velocity is not a finite number"},
      {"time-backwards", frame(2, ok + " Time=2", 1) + frame(2, ok + " Time=1", 1),
       "frame 1 (line 6): time 1.000000 s is not after the previous frame's 2.000000 s (times "
       "must increase)"},
  };
  for (const Case& c : cases) {
    const fs::path file = base / (c.name + ".xyz");
    std::ofstream(file) << c.text;
    const fs::path out = base / ("out-" + c.name);
    const auto r = floc("render --from " + file.string() + " -o " + out.string());
    EXPECT_EQ(r.code, 2) << c.name << ": " << r.out;
    EXPECT_EQ(r.out, "floc: " + file.string() + ": " + c.message + "\n") << c.name;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // A truncated HDF5 file.
  const fs::path h5 = base / "good.h5";
  auto r = floc("run " + test::scene_path("fig2.toml") + " -o " + (base / "run").string() +
                " -q --set run.duration=1 --set output.trajectory=t.h5");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string whole = test::read_bytes(base / "run/t.h5");
  std::ofstream(base / "cut.h5", std::ios::binary) << whole.substr(0, whole.size() / 2);
  r = floc("render --from " + (base / "cut.h5").string() + " -o " + (base / "out-h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_EQ(r.out.rfind("floc: " + (base / "cut.h5").string() + ": ", 0), 0u) << r.out;
  EXPECT_FALSE(fs::exists(base / "out-h5"));
}

TEST(RenderFrom, ModelKeysAreRefusedWithTheReason) {
  const fs::path base = test::scratch("from-model-keys");
  auto r = floc("run " + test::scene_path("fig2.toml") + " -o " + (base / "run").string() +
                " -q --set run.duration=1 --set output.trajectory=t.xyz");
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("render --from " + (base / "run/t.xyz").string() + " -o " + (base / "out").string() +
           " --set model.noise=5");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out,
            "floc: floc render --from: model.noise does not apply (the trajectory fixes N, the "
            "box and the motion; only camera, render, overlay and output keys do): remove it\n");
  EXPECT_FALSE(fs::exists(base / "out"));
}

// The very scene the run used: its film keys are taken, N and the box checked against the
// file, the rest named once as not used.
TEST(RenderFromGLTest, TheScenesOwnFileIsTakenAndItsMotionKeysNamed) {
  const fs::path base = test::scratch("from-own-scene");
  const std::string scene = test::scene_path("fig2.toml");
  auto r = floc("run " + scene + " -o " + (base / "run").string() +
                " -q --set run.duration=1 --set output.trajectory=t.xyz");
  ASSERT_EQ(r.code, 0) << r.out;
  r = floc("render --from " + (base / "run/t.xyz").string() + " " + scene + " -o " +
           (base / "out").string() +
           " --set render.frames=3 --set render.width=160 --set render.height=120");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("floc: note: " + (base / "run/t.xyz").string() +
                       " fixes the motion; not used from " + scene + ": "),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("integrator.dt"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("model.cutoff"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("model.agents,"), std::string::npos) << r.out;  // checked, so used
  EXPECT_EQ(test::movie_frames(base / "out" / "fig2.mp4"), 3);
  // A scene of another N is refused, naming both.
  std::ofstream(base / "other.toml") << "[model]\nagents = 300\nbox = 58.5\n";
  r = floc("render --from " + (base / "run/t.xyz").string() + " " + (base / "other.toml").string() +
           " -q -o " + (base / "other").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(
      r.out.find("model.agents = 300 but " + (base / "run/t.xyz").string() + " holds 200 agents"),
      std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(base / "other"));
}

TEST(RunCommand, TrajectoryPeriodAndFormats) {
  const fs::path base = test::scratch("run-trajectory");
  auto r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + base.string() +
                " -q --set run.duration=2 --set output.trajectory=t.xyz"
                " --set output.trajectory_every=0.5");
  ASSERT_EQ(r.code, 0) << r.out;
  const std::string xyz = test::read_text(base / "t.xyz");
  EXPECT_EQ(lines(xyz), 5 * 202);  // t = 0, 0.5, 1, 1.5, 2
  EXPECT_NE(xyz.find(" Time=1.5 Step=1500 "), std::string::npos);
  EXPECT_NE(test::read_text(base / "run.json").find("\"trajectory_states\": 5"), std::string::npos);
  r = floc("run " + test::scene_path("paper-n200.toml") + " -o " + base.string() +
           " -q --force --set output.trajectory=t.dcd");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("output.trajectory = \"t.dcd\" is not allowed (allowed: a file name "
                       "ending in .h5 (H5MD) or .xyz (extended XYZ), or \"\" for none)"),
            std::string::npos)
      << r.out;
}

TEST(RenderGLTest, InterruptKeepsAPlayableMovieOfTheFramesSoFar) {
  const auto dir = test::scratch("render-interrupt-playable");
  EXPECT_EQ(
      test::floc_interrupted("render " + test::scene_path("fig2.toml") + " -o " + dir.string() +
                                 " --set render.width=320 --set render.height=240 -q"
                                 " --set run.duration=100000 --set render.frames=100000"
                                 " --set render.schedule=linear --set render.start=0",
                             dir / "fig2.mp4.part", SIGINT, std::chrono::milliseconds(1500)),
      130);
  EXPECT_FALSE(fs::exists(dir / "fig2.mp4"));  // not the name of a complete movie
  EXPECT_FALSE(fs::exists(dir / "fig2.mp4.part"));
  ASSERT_TRUE(fs::exists(dir / "fig2.partial.mp4"));
  const std::string json = test::read_text(dir / "run.json");
  EXPECT_NE(json.find("\"status\": \"interrupted\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"movie\": \"fig2.partial.mp4\""), std::string::npos) << json;
  const auto at = json.find("\"frames\": ");
  ASSERT_NE(at, std::string::npos);
  const int frames = std::atoi(json.c_str() + at + 10);
  EXPECT_GT(frames, 0);
  EXPECT_EQ(movie_frames(dir / "fig2.partial.mp4"), frames);
}

// A render killed with SIGKILL and resumed: one movie holding every frame once, and the
// PNG frames, still, efficiency log and trajectory byte-identical to an uninterrupted render.
TEST(RenderGLTest, ResumeAfterSigkillKeepsEveryFrameOnce) {
  const auto whole = test::scratch("render-resume-whole");
  const auto killed = test::scratch("render-resume-killed");
  const std::string args = test::scene_path("fig2.toml") +
                           " -q --set render.width=320 --set render.height=240"
                           " --set render.frames=240 --set render.schedule=linear"
                           " --set render.start=0 --set run.duration=60 --set output.png=true"
                           " --set output.trajectory=t.h5 --set run.checkpoint_minutes=0.004";
  ASSERT_EQ(floc("render " + args + " -o " + whole.string()).code, 0);
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec " + std::string(FLOC_EXE) + " render " + args + " -o " +
                            killed.string() + " >/dev/null 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  for (int i = 0; i < 2000 && !fs::exists(killed / "checkpoint.floc"); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the render ended before it was killed";
  ASSERT_FALSE(fs::exists(killed / "fig2.mp4"));
  const auto r = floc("render --resume " + killed.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(movie_frames(killed / "fig2.mp4"), 240);
  for (const char* f : {"efficiency.tsv", "t.h5", "still.png", "frames/frame_000000.png",
                        "frames/frame_000120.png", "frames/frame_000239.png"})
    EXPECT_TRUE(test::read_bytes(whole / f) == test::read_bytes(killed / f)) << f;
  for (const auto& e : fs::directory_iterator(killed)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".seg"), std::string::npos) << name;
    EXPECT_EQ(name.find(".part"), std::string::npos) << name;
  }
  EXPECT_NE(test::read_text(killed / "run.json").find("\"frames\": 240,"), std::string::npos);
}

}  // namespace
}  // namespace floc
