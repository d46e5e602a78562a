// Trajectory formats: write, read back, the same numbers; LAMMPS dumps as LAMMPS writes
// them; and format detection by content.

#include "io/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <hdf5.h>

#include "test_scratch.h"

namespace floc {
namespace {

namespace fs = std::filesystem;

Vec3Array filled(int n, double seed, double scale) {
  Vec3Array v;
  v.resize(n);
  for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
    // Values with all 53 bits in use, so a lossy round trip shows.
    v.x[i] = std::fmod(scale * std::sin(seed + 1.1 * static_cast<double>(i)) + 2 * scale, scale);
    v.y[i] = std::fmod(scale * std::sin(seed + 2.3 * static_cast<double>(i)) + 2 * scale, scale);
    v.z[i] = std::fmod(scale * std::sin(seed + 3.7 * static_cast<double>(i)) + 2 * scale, scale);
  }
  return v;
}

void round_trip(const std::string& name) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / name).string();
  TrajectoryMeta meta{37, 50.0, 0.005, 5.0, "[model]\nagents = 37\n", "test"};
  std::vector<Vec3Array> pos, vel;
  {
    auto w = open_trajectory_writer(path, meta);
    for (int k = 0; k < 300; ++k) {  // more than one HDF5 chunk
      pos.push_back(filled(37, k, 50.0));
      vel.push_back(filled(37, -k, 5.0));
      w->write(20 * k, 20 * k * 0.005, pos.back(), vel.back(), 0.5);
      const double heading[3] = {1, 0, 0};
      if (k % 100 == 0) w->write_efficiency(20 * k, 20 * k * 0.005, 0.25 * k, heading);
    }
    w->close(path);
  }
  EXPECT_FALSE(fs::exists(path + ".part"));
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().agents, 37);
  EXPECT_EQ(r->header().box, 50.0);
  EXPECT_EQ(r->header().dt, 0.005);
  EXPECT_EQ(r->header().speed, 5.0);
  EXPECT_TRUE(r->header().has_steps);
  TrajectoryFrame f;
  for (int k = 0; k < 300; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    EXPECT_EQ(f.step, 20 * k);
    EXPECT_EQ(f.time, 20 * k * 0.005);
    EXPECT_EQ(f.position.x, pos[static_cast<std::size_t>(k)].x);
    EXPECT_EQ(f.position.z, pos[static_cast<std::size_t>(k)].z);
    EXPECT_EQ(f.velocity.y, vel[static_cast<std::size_t>(k)].y);
  }
  EXPECT_FALSE(r->next(f));
}

TEST(Trajectory, H5mdRoundTripIsExact) {
  round_trip("t.h5");
  const fs::path dir = test::scratch_dir("io");
  // The scene and the efficiency series come back too.
  const std::string path = (dir / "e.h5").string();
  {
    auto w = open_trajectory_writer(path, {2, 10.0, 0.01, 1.0, "[run]\nduration = 5.0\n", "x"});
    const double h[3] = {0, 1, 0};
    w->write(0, 0, filled(2, 0, 10), filled(2, 1, 1), 0.1);
    w->write_efficiency(0, 0, 0.125, h);
    w->write_efficiency(3, 0.03, 0.375, h);
    w->close(path);
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().format, "h5md");
  EXPECT_EQ(r->header().scene_toml, "[run]\nduration = 5.0\n");
  ASSERT_EQ(r->header().efficiency_log.size(), 2u);
  EXPECT_EQ(r->header().efficiency_log[1], std::make_pair(0.03, 0.375));
}

TEST(Trajectory, ExtendedXyzRoundTripIsExact) {
  round_trip("t.xyz");
}

TEST(Trajectory, ExtendedXyzWithoutStepsUsesTimes) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "ase.xyz").string();
  std::ofstream(path) << "2\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3:"
                         "vel:R:3 Time=0.5 pbc=\"T T T\"\nH 1 2 3 0.1 0 0\nH -1 12 3.5 0 1 0\n";
  auto r = open_trajectory(path);
  EXPECT_FALSE(r->header().has_steps);
  TrajectoryFrame f;
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(f.time, 0.5);
  EXPECT_EQ(f.position.x[1], 9.0);  // wrapped into the box
  EXPECT_EQ(f.position.y[1], 2.0);
  EXPECT_EQ(f.velocity.y[1], 1.0);
}

TEST(Trajectory, LammpsDumpSortedByIdWrappedAndTimed) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "dump.lammpstrj").string();
  {
    std::ofstream out(path);
    for (int k = 0; k < 3; ++k) {
      out << "ITEM: TIMESTEP\n"
          << 100 * k << "\nITEM: NUMBER OF ATOMS\n3\n"
          << "ITEM: BOX BOUNDS pp pp pp\n-5 15\n-5 15\n-5 15\n"
          << "ITEM: ATOMS id type x y z vx vy vz\n"
          << "3 1 14.5 0 0 0 0 3\n1 1 -4 0 " << k << " 1 0 0\n2 1 16 -6 0 0 2 0\n";
    }
  }
  auto r = open_trajectory(path, 0.002);
  EXPECT_EQ(r->header().format, "lammps");
  EXPECT_EQ(r->header().agents, 3);
  EXPECT_EQ(r->header().box, 20.0);
  TrajectoryFrame f;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(r->next(f));
    EXPECT_EQ(f.step, 100 * k);
    EXPECT_DOUBLE_EQ(f.time, 0.2 * k);
    EXPECT_EQ(f.velocity.x[0], 1.0);  // id 1 first
    EXPECT_EQ(f.velocity.y[1], 2.0);
    EXPECT_EQ(f.velocity.z[2], 3.0);
    EXPECT_EQ(f.position.x[0], 1.0);   // -4 - lo
    EXPECT_EQ(f.position.x[1], 1.0);   // 16 - lo = 21, wrapped
    EXPECT_EQ(f.position.y[1], 19.0);  // -6 - lo = -1, wrapped
    EXPECT_EQ(f.position.z[0], 5.0 + k);
  }
  EXPECT_FALSE(r->next(f));
}

TEST(Trajectory, UnknownContentIsRefused) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "notes.txt").string();
  std::ofstream(path) << "hello\n";
  try {
    open_trajectory(path);
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()),
              path +
                  ": not a trajectory floc reads (allowed: H5MD, extended XYZ, LAMMPS text "
                  "dump with ITEM: lines)");
  }
}

// A few kilobytes of HDF5 can declare any size: an efficiency log longer than floc reads is
// refused at open, in one line, before anything of that size is allocated.
TEST(Trajectory, H5mdEfficiencyLogBeyondTheLimitIsRefused) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "long-log.h5").string();
  {
    auto w = open_trajectory_writer(path, {2, 10.0, 0.01, 1.0, "", "x"});
    w->write(0, 0, filled(2, 0, 10), filled(2, 1, 1), 0.1);
    w->close(path);
  }
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t group = H5Gopen2(f, "observables/efficiency", H5P_DEFAULT);
    ASSERT_GE(group, 0);
    for (const char* name : {"time", "value"}) {
      if (H5Lexists(group, name, H5P_DEFAULT) > 0) H5Ldelete(group, name, H5P_DEFAULT);
      const hsize_t dims = 20000000, chunk = 4096;
      const hid_t space = H5Screate_simple(1, &dims, nullptr);
      const hid_t plist = H5Pcreate(H5P_DATASET_CREATE);
      H5Pset_chunk(plist, 1, &chunk);
      const hid_t set =
          H5Dcreate2(group, name, H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, plist, H5P_DEFAULT);
      ASSERT_GE(set, 0);
      H5Dclose(set);
      H5Pclose(plist);
      H5Sclose(space);
    }
    H5Gclose(group);
    H5Fclose(f);
  }
  EXPECT_LT(fs::file_size(path), 100000u);
  try {
    open_trajectory(path);
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ": observables/efficiency holds 20000000 points (floc reads at most 10^7)");
  }
}

// Files without velocities (ASE writes momenta, many dumps hold positions only) are read:
// velocities from the momenta over the masses, or from the displacement between states.
TEST(Trajectory, PositionsOnlyXyzGetsVelocitiesFromTheDisplacement) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "positions.xyz").string();
  {
    std::ofstream out(path);
    // Agent 0 moves +1 m/s in x through the x = 10 face; agent 1 -2 m/s in y.
    const double x0[3] = {8.5, 9.5, 0.5}, y1[3] = {5, 3, 1};
    for (int k = 0; k < 3; ++k)
      out << "2\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=species:S:1:pos:R:3 Time=" << k
          << "\nA " << x0[k] << " 1 1\nA 4 " << y1[k] << " 4\n";
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().velocities, "displacement");
  TrajectoryFrame f;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    EXPECT_NEAR(f.velocity.x[0], 1.0, 1e-12) << k;  // minimum image across the face
    EXPECT_NEAR(f.velocity.y[1], -2.0, 1e-12) << k;
    EXPECT_EQ(f.velocity.z[0], 0.0);
  }
  EXPECT_FALSE(r->next(f));
  // One state: no motion to see, zero velocities, and the header says so.
  const std::string one = (dir / "one.xyz").string();
  std::ofstream(one) << "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=pos:R:3\n1 2 3\n";
  auto single = open_trajectory(one);
  EXPECT_EQ(single->header().velocities, "none");
  ASSERT_TRUE(single->next(f));
  EXPECT_EQ(f.velocity.x[0], 0.0);
  EXPECT_FALSE(single->next(f));
}

TEST(Trajectory, AseMomentaAreDividedByTheMasses) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "ase.xyz").string();
  std::ofstream(path) << "1\nLattice=\"10 0 0 0 10 0 0 0 10\" "
                         "Properties=species:S:1:pos:R:3:masses:R:1:momenta:R:3 pbc=\"T T T\"\n"
                         "Ar 1 2 3 4.0 8 -4 2\n";
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().velocities, "momenta / masses");
  TrajectoryFrame f;
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(f.velocity.x[0], 2.0);
  EXPECT_EQ(f.velocity.y[0], -1.0);
  EXPECT_EQ(f.velocity.z[0], 0.5);
}

TEST(Trajectory, LammpsDumpOfPositionsWithoutTimes) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "xyz-only.dump").string();
  {
    std::ofstream out(path);
    for (int k = 0; k < 2; ++k)
      out << "ITEM: TIMESTEP\n"
          << 100 * k
          << "\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
             "ITEM: ATOMS id type x y z c_pe\n1 1 "
          << 1 + k << " 1 1 -3.5\n";
  }
  auto r = open_trajectory(path, 0.01);
  EXPECT_EQ(r->header().velocities, "displacement");
  EXPECT_TRUE(r->header().times_from_steps);
  TrajectoryFrame f;
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(f.time, 0.0);
  EXPECT_NEAR(f.velocity.x[0], 1.0, 1e-12);  // 1 m over 100 steps of 0.01 s
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(f.time, 1.0);
}

}  // namespace
}  // namespace floc
