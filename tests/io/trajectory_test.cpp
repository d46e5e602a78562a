// Trajectory formats: write, read back, the same numbers; LAMMPS dumps as LAMMPS writes
// them; and format detection by content.

#include "io/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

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

TEST(Trajectory, ADirectoryOrAnEmptyFileIsNamedAsSuch) {
  const fs::path dir = test::scratch_dir("io");
  try {
    open_trajectory(dir.string());
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()), dir.string() +
                                         ": is a directory, not a trajectory (allowed: an H5MD, "
                                         "extended XYZ or LAMMPS text dump file)");
  }
  const std::string empty = (dir / "empty.xyz").string();
  std::ofstream{empty};
  EXPECT_THROW(open_trajectory(empty), TrajectoryError);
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

// The file's other per-agent scalars come with every frame, as columns in id order.
TEST(Trajectory, LammpsExtraColumnsInIdOrder) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "columns.lammpstrj").string();
  {
    std::ofstream out(path);
    for (int k = 0; k < 2; ++k) {
      out << "ITEM: TIMESTEP\n"
          << 10 * k << "\nITEM: NUMBER OF ATOMS\n3\n"
          << "ITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
          << "ITEM: ATOMS id type x y z vx vy vz c_pe\n"
          << "3 2 1 1 1 0 0 0 " << -3 - k << "\n"
          << "1 1 2 2 2 0 0 0 " << -1 - k << "\n"
          << "2 1 3 3 3 0 0 0 nan\n";
    }
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().columns, (std::vector<std::string>{"type", "c_pe"}));
  TrajectoryFrame f;
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    ASSERT_EQ(f.columns.size(), 6u);
    EXPECT_EQ(f.position.x[0], 2.0);  // id 1 first
    // type of ids 1, 2, 3, then c_pe of ids 1, 2, 3.
    EXPECT_EQ(f.columns[0], 1.0);
    EXPECT_EQ(f.columns[1], 1.0);
    EXPECT_EQ(f.columns[2], 2.0);
    EXPECT_EQ(f.columns[3], -1.0 - k);
    EXPECT_TRUE(std::isnan(f.columns[4]));  // kept as the file has it
    EXPECT_EQ(f.columns[5], -3.0 - k);
  }
  EXPECT_FALSE(r->next(f));
}

// A column of text (LAMMPS's element) is no scalar: left out; a column's bad number is an
// error.
TEST(Trajectory, LammpsTextColumnsAreLeftOutBadNumbersRefused) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "element.dump").string();
  auto frame = [](std::ostream& out, int step, const char* q) {
    out << "ITEM: TIMESTEP\n"
        << step << "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
        << "ITEM: ATOMS id element x y z q\n1 Ar 1 1 1 0.5\n2 Ar 2 2 2 " << q << "\n";
  };
  {
    std::ofstream out(path);
    frame(out, 0, "inf");
    frame(out, 1, "0.2x");
  }
  // Positions only: the reader reads a frame ahead, so the error comes at open.
  try {
    open_trajectory(path);
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": frame 1 (line 22): atom 2: its q is not a number");
  }
  {
    std::ofstream out(path);
    frame(out, 0, "inf");
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().columns, std::vector<std::string>{"q"});
  TrajectoryFrame f;
  ASSERT_TRUE(r->next(f));
  EXPECT_EQ(f.columns, (std::vector<double>{0.5, HUGE_VAL}));
}

// Positions only: the velocities are estimated from the displacement, each frame keeps its
// own columns.
TEST(Trajectory, LammpsPositionsOnlyKeepTheirColumns) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "positions.dump").string();
  {
    std::ofstream out(path);
    for (int k = 0; k < 4; ++k)
      out << "ITEM: TIMESTEP\n"
          << k << "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
          << "ITEM: ATOMS id x y z v_q\n2 5 5 5 " << 20 + k << "\n1 " << 1 + k << " 1 1 " << 10 + k
          << "\n";
  }
  auto r = open_trajectory(path, 1.0);
  EXPECT_EQ(r->header().velocities, "displacement");
  EXPECT_EQ(r->header().columns, std::vector<std::string>{"v_q"});
  TrajectoryFrame f;
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    EXPECT_EQ(f.step, k);
    EXPECT_NEAR(f.velocity.x[0], 1.0, 1e-12) << k;
    EXPECT_EQ(f.columns, (std::vector<double>{10.0 + k, 20.0 + k})) << k;
  }
  EXPECT_FALSE(r->next(f));
  // One state: the same.
  const std::string one = (dir / "one.dump").string();
  std::ofstream(one) << "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n"
                        "0 10\n0 10\n0 10\nITEM: ATOMS id x y z v_q\n1 1 1 1 7\n";
  auto single = open_trajectory(one);
  EXPECT_EQ(single->header().velocities, "none");
  ASSERT_TRUE(single->next(f));
  EXPECT_EQ(f.columns, std::vector<double>{7.0});
}

TEST(Trajectory, LammpsFrameLackingAColumnIsRefused) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "lacking.dump").string();
  {
    std::ofstream out(path);
    const char* atoms[2] = {"id type x y z c_pe", "id x y z type"};
    for (int k = 0; k < 2; ++k)
      out << "ITEM: TIMESTEP\n"
          << k << "\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS pp pp pp\n0 10\n0 10\n0 10\n"
          << "ITEM: ATOMS " << atoms[k] << "\n"
          << (k == 0 ? "1 1 1 1 1 -2\n" : "1 1 1 1 3\n");
  }
  try {
    auto r = open_trajectory(path);  // positions only: two frames read at open
    TrajectoryFrame f;
    while (r->next(f)) {
    }
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()),
              path +
                  ": frame 1 (line 19): ITEM: ATOMS has no c_pe column, which the first "
                  "frame has");
  }
  // The first frame alone: its columns.
  EXPECT_EQ(open_lammps(path, 0)->header().columns, (std::vector<std::string>{"type", "c_pe"}));
}

TEST(Trajectory, ExtendedXyzScalarPropertiesAreColumns) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "props.xyz").string();
  {
    std::ofstream out(path);
    for (int k = 0; k < 2; ++k)
      out << "2\nLattice=\"10 0 0 0 10 0 0 0 10\" "
             "Properties=species:S:1:pos:R:3:velo:R:3:energy:R:1:tag:I:1 Time="
          << k << "\nH 1 1 1 0 0 0 " << -0.5 * k << " 7\nO 2 2 2 0 0 0 1.5 " << 8 + k << "\n";
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().columns, (std::vector<std::string>{"energy", "tag"}));
  TrajectoryFrame f;
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(r->next(f)) << k;
    EXPECT_EQ(f.columns, (std::vector<double>{-0.5 * k, 1.5, 7.0, 8.0 + k})) << k;
  }
  EXPECT_FALSE(r->next(f));
  // A later frame without one of them is refused.
  const std::string lacking = (dir / "lacking.xyz").string();
  std::ofstream(lacking)
      << "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=pos:R:3:velo:R:3:energy:R:1 Time=0\n"
         "1 1 1 0 0 0 2\n"
         "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=pos:R:3:velo:R:3:charge:R:1 Time=1\n"
         "1 1 1 0 0 0 2\n";
  auto l = open_trajectory(lacking);
  EXPECT_EQ(l->header().columns, std::vector<std::string>{"energy"});
  try {
    while (l->next(f)) {
    }
    FAIL() << "accepted";
  } catch (const TrajectoryError& e) {
    EXPECT_EQ(std::string(e.what()),
              lacking +
                  ": frame 1 (line 5): Properties has no energy:R:1 (or :I:1), which the first "
                  "frame has");
  }
}

// A file of many columns keeps the first 64 of them.
TEST(Trajectory, AtMostSixtyFourColumnsAreKept) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "wide.xyz").string();
  {
    std::ofstream out(path);
    out << "1\nLattice=\"10 0 0 0 10 0 0 0 10\" Properties=pos:R:3";
    for (int c = 0; c < 100; ++c) out << ":c" << c << ":R:1";
    out << "\n1 1 1";
    for (int c = 0; c < 100; ++c) out << ' ' << c;
    out << '\n';
  }
  auto r = open_trajectory(path);
  ASSERT_EQ(r->header().columns.size(), 64u);
  EXPECT_EQ(r->header().columns[63], "c63");
  TrajectoryFrame f;
  ASSERT_TRUE(r->next(f));
  ASSERT_EQ(f.columns.size(), 64u);
  EXPECT_EQ(f.columns[63], 63.0);
  EXPECT_EQ(trajectory_column_limit(1000000), 33);
  EXPECT_EQ(trajectory_column_limit(100000000), 0);
}

// H5MD: the particle group's other scalar elements, time series and fixed; floc's own files
// have none.
TEST(Trajectory, H5mdScalarElementsAreColumns) {
  const fs::path dir = test::scratch_dir("io");
  const std::string path = (dir / "charge.h5").string();
  {
    auto w = open_trajectory_writer(path, {3, 10.0, 0.01, 1.0, "", "x"});
    for (int k = 0; k < 2; ++k) w->write(k, 0.01 * k, filled(3, k, 10), filled(3, -k, 1), 0.1);
    w->close(path);
  }
  EXPECT_TRUE(open_trajectory(path)->header().columns.empty());
  {
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    const hid_t flock = H5Gopen2(f, "particles/flock", H5P_DEFAULT);
    ASSERT_GE(flock, 0);
    auto dataset = [](hid_t where, const char* name, hid_t type, std::vector<hsize_t> dims,
                      const void* data, hid_t mem_type) {
      const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
      const hid_t set = H5Dcreate2(where, name, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
      H5Dclose(set);
      H5Sclose(space);
    };
    // charge: [frames, N]; energy: [frames, N, 1] of floats; mass: a fixed [N] of integers;
    // force: [frames, N, 3], no scalar; id: left out.
    const double charge[6] = {1, 2, 3, 4, 5, NAN};
    const float energy[6] = {-1, -2, -3, -4, -5, -6};
    const int mass[3] = {7, 8, 9};
    const double force[18] = {};
    const hid_t c = H5Gcreate2(flock, "charge", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    dataset(c, "value", H5T_IEEE_F64LE, {2, 3}, charge, H5T_NATIVE_DOUBLE);
    H5Lcreate_hard(flock, "position/step", c, "step", H5P_DEFAULT, H5P_DEFAULT);
    const hid_t e = H5Gcreate2(flock, "energy", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    dataset(e, "value", H5T_IEEE_F32LE, {2, 3, 1}, energy, H5T_NATIVE_FLOAT);
    const hid_t fo = H5Gcreate2(flock, "force", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    dataset(fo, "value", H5T_IEEE_F64LE, {2, 3, 3}, force, H5T_NATIVE_DOUBLE);
    const hid_t id = H5Gcreate2(flock, "id", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    dataset(id, "value", H5T_STD_I32LE, {2, 3}, charge, H5T_NATIVE_DOUBLE);
    dataset(flock, "mass", H5T_STD_I32LE, {3}, mass, H5T_NATIVE_INT);
    for (hid_t g : {c, e, fo, id}) H5Gclose(g);
    H5Gclose(flock);
    H5Fclose(f);
  }
  auto r = open_trajectory(path);
  EXPECT_EQ(r->header().columns, (std::vector<std::string>{"charge", "energy", "mass"}));
  TrajectoryFrame fr;
  ASSERT_TRUE(r->next(fr));
  EXPECT_EQ(fr.position.x, filled(3, 0, 10).x);
  EXPECT_EQ(fr.columns, (std::vector<double>{1, 2, 3, -1, -2, -3, 7, 8, 9}));
  ASSERT_TRUE(r->next(fr));
  ASSERT_EQ(fr.columns.size(), 9u);
  EXPECT_EQ(fr.columns[0], 4.0);
  EXPECT_TRUE(std::isnan(fr.columns[2]));
  EXPECT_EQ(fr.columns[3], -4.0);
  EXPECT_EQ(fr.columns[8], 9.0);
  EXPECT_FALSE(r->next(fr));
}

}  // namespace
}  // namespace floc
