// LAMMPS text dumps (`dump ID all custom N FILE id x y z vx vy vz`): per frame
//   ITEM: TIMESTEP / step / ITEM: NUMBER OF ATOMS / N / ITEM: BOX BOUNDS pp pp pp /
//   3 lines "lo hi" / ITEM: ATOMS id ... / N lines,
// optionally preceded by ITEM: TIME (dump_modify time yes). Positions may be x/y/z,
// unwrapped xu/yu/zu or scaled xs/ys/zs; atoms are sorted by id. The other columns (type,
// mol, q, c_pe, ...) are kept as per-agent columns, those of text (element) left out.

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <numeric>

#include "io/text_reader.h"
#include "io/text_util.h"
#include "io/trajectory.h"

namespace floc {

namespace {

class LammpsReader : public TextTrajectoryReader {
 public:
  LammpsReader(const std::string& path, double dt)
      : TextTrajectoryReader(path), dt_(dt > 0 ? dt : 1.0) {
    header_.format = "lammps";
    header_.has_steps = true;
    header_.dt = dt_;
    read_first("no ITEM: TIMESTEP");
  }

 private:
  std::string need_line(const char* what) {
    std::string line;
    if (!in_.next(line)) fail(std::string("truncated: expected ") + what);
    return line;
  }

  bool read_frame(TrajectoryFrame& f) override {
    std::string line;
    do {
      if (!in_.next(line)) return false;
    } while (line.find_first_not_of(" \t") == std::string::npos);
    ++frame_;
    double time = 0;
    bool has_time = false;
    std::int64_t step = 0, n = -1;
    double lo[3] = {}, hi[3] = {};
    bool have_box = false;
    for (;;) {
      if (line.rfind("ITEM:", 0) != 0)
        fail("expected an ITEM: line, got \"" + line.substr(0, 40) + "\"");
      const std::string item = line.substr(5);
      const auto words = text::fields(item);
      const std::string first = words.empty() ? "" : std::string(words[0]);
      if (first == "TIME") {
        const std::string value = need_line("the time");
        const auto v = text::fields(value);
        if (v.empty() || !text::parse_number(v[0], time)) fail("ITEM: TIME is not a number");
        has_time = true;
      } else if (first == "TIMESTEP") {
        const std::string value = need_line("the timestep");
        const auto v = text::fields(value);
        if (v.empty() || !text::parse_integer(v[0], step)) fail("ITEM: TIMESTEP is not an integer");
      } else if (first == "NUMBER") {
        const std::string value = need_line("the number of atoms");
        const auto v = text::fields(value);
        if (v.empty() || !text::parse_integer(v[0], n) || n < 1)
          fail("ITEM: NUMBER OF ATOMS is not a positive integer");
        if (!text::atoms_fit(n, file_bytes_))
          fail(std::to_string(n) + " atoms: more than the file can hold (or than 10^8)");
      } else if (first == "BOX") {
        // "BOX BOUNDS [xy xz yz] pp pp pp"
        for (auto w : words)
          if (w == "xy" || w == "xz" || w == "yz")
            fail("triclinic box (floc films orthogonal cubic boxes)");
        if (words.size() < 5 || words[2] != "pp" || words[3] != "pp" || words[4] != "pp")
          fail("the box is not periodic in x, y and z (need BOX BOUNDS pp pp pp)");
        for (int d = 0; d < 3; ++d) {
          const std::string value = need_line("box bounds");
          const auto v = text::fields(value);
          if (v.size() < 2 || !text::parse_number(v[0], lo[d]) ||
              !text::parse_number(v[1], hi[d]) || !(hi[d] > lo[d]))
            fail("box bounds are not two finite numbers lo < hi");
        }
        have_box = true;
      } else if (first == "ATOMS") {
        if (n < 0) fail("ITEM: ATOMS before ITEM: NUMBER OF ATOMS");
        if (!have_box) fail("no box (ITEM: BOX BOUNDS) before ITEM: ATOMS");
        read_atoms(words, n, lo, hi, f);
        break;
      } else {
        fail("unknown item \"ITEM:" + item + "\"");
      }
      line = need_line("the next ITEM:");
    }
    const double box = hi[0] - lo[0];
    const double tol = 1e-9 * box;
    if (std::abs(hi[1] - lo[1] - box) > tol || std::abs(hi[2] - lo[2] - box) > tol)
      fail("the box is not a cube (floc films cubic periodic boxes)");
    if (frame_ == 0) {
      header_.agents = static_cast<int>(n);
      header_.box = box;
    } else {
      if (n != header_.agents)
        fail("has " + std::to_string(n) + " atoms, the first frame " +
             std::to_string(header_.agents) + " (N must not change)");
      if (std::abs(box - header_.box) > tol) fail("the box changed (floc needs a fixed box)");
    }
    f.step = step;
    f.time = has_time ? time : static_cast<double>(step) * dt_;
    if (frame_ == 0) header_.times_from_steps = !has_time;
    if (frame_ > 0 && !(f.time > last_time_))
      fail("time " + std::to_string(f.time) + " is not after the previous frame's " +
           std::to_string(last_time_) + " (times must increase)");
    last_time_ = f.time;
    return true;
  }

  void read_atoms(const std::vector<std::string_view>& words, std::int64_t n, const double* lo,
                  const double* hi, TrajectoryFrame& f) {
    int id = -1, pos[3] = {-1, -1, -1}, vel[3] = {-1, -1, -1};
    bool scaled = false;
    for (std::size_t i = 1; i < words.size(); ++i) {
      const auto w = words[i];
      const int c = static_cast<int>(i) - 1;
      if (w == "id") id = c;
      for (int d = 0; d < 3; ++d) {
        const char axis[2] = {static_cast<char>('x' + d), 0};
        if (w == axis || w == std::string(axis) + "u") pos[d] = c;
        if (w == std::string(axis) + "s") pos[d] = c, scaled = true;
        if (w == std::string("v") + axis) vel[d] = c;
      }
    }
    if (id < 0) fail("ITEM: ATOMS has no id column");
    for (int d = 0; d < 3; ++d)
      if (pos[d] < 0) fail("ITEM: ATOMS has no x, y, z (or xu/xs) columns");
    // Without vx vy vz: positions only (the reader's caller estimates the velocities).
    const bool has_velocity = vel[0] >= 0 && vel[1] >= 0 && vel[2] >= 0;
    if (frame_ == 0)
      header_.velocities = has_velocity ? "stored" : "displacement";
    else if (has_velocity != (header_.velocities == "stored"))
      fail(has_velocity ? "has vx, vy, vz columns where the first frame had none"
                        : "has no vx, vy, vz columns where the first frame had them");
    const int columns = static_cast<int>(words.size()) - 1;
    const double box = hi[0] - lo[0];
    // The per-agent columns: the first frame names them (those its first atom has a number
    // in); a later frame finds them by name, wherever they stand.
    std::vector<int> extra;  // of each kept column, where it stands in this frame's lines
    std::vector<std::string_view> candidates;
    if (frame_ == 0) {
      auto used = [&](std::string_view w) {
        if (w == words[static_cast<std::size_t>(id) + 1]) return true;
        for (int d = 0; d < 3; ++d)
          if (w == words[static_cast<std::size_t>(pos[d]) + 1] ||
              (has_velocity && w == words[static_cast<std::size_t>(vel[d]) + 1]))
            return true;
        return false;
      };
      for (int c = 0; c < columns; ++c) {
        const auto w = words[static_cast<std::size_t>(c) + 1];
        if (used(w) || std::find(candidates.begin(), candidates.end(), w) != candidates.end())
          continue;
        candidates.push_back(w);
        extra.push_back(c);
      }
    } else {
      for (const std::string& name : header_.columns) {
        int at = -1;
        for (int c = 0; c < columns && at < 0; ++c)
          if (words[static_cast<std::size_t>(c) + 1] == name) at = c;
        if (at < 0) fail("ITEM: ATOMS has no " + name + " column, which the first frame has");
        extra.push_back(at);
      }
    }
    std::vector<std::int64_t> ids(static_cast<std::size_t>(n));
    std::vector<double> raw(static_cast<std::size_t>(n) * 6);
    std::vector<double> values;  // atom-major: the kept columns of atom 0, atom 1, ...
    if (frame_ > 0) values.resize(static_cast<std::size_t>(n) * extra.size());
    for (std::int64_t i = 0; i < n; ++i) {
      std::string line;
      if (!in_.next(line))
        fail("truncated: " + std::to_string(i) + " of " + std::to_string(n) + " atom lines");
      const auto v = text::fields(line);
      if (static_cast<int>(v.size()) != columns)
        fail("atom line has " + std::to_string(v.size()) + " columns, ITEM: ATOMS names " +
             std::to_string(columns));
      const auto u = static_cast<std::size_t>(i);
      if (!text::parse_integer(v[static_cast<std::size_t>(id)], ids[u]))
        fail("an atom id is not an integer");
      if (frame_ == 0 && i == 0) {
        // Columns of text (element, type labels) are not scalars: left out.
        std::size_t kept = 0;
        const auto limit = static_cast<std::size_t>(trajectory_column_limit(n));
        for (std::size_t j = 0; j < extra.size(); ++j) {
          double x = 0;
          if (kept == limit || !text::parse_value(v[static_cast<std::size_t>(extra[j])], x))
            continue;
          header_.columns.emplace_back(candidates[j]);
          extra[kept++] = extra[j];
        }
        extra.resize(kept);
        values.resize(static_cast<std::size_t>(n) * extra.size());
      }
      for (std::size_t j = 0; j < extra.size(); ++j)
        if (!text::parse_value(v[static_cast<std::size_t>(extra[j])], values[u * extra.size() + j]))
          fail("atom " + std::to_string(ids[u]) + ": its " + header_.columns[j] +
               " is not a number");
      for (int d = 0; d < 3; ++d) {
        double p = 0, q = 0;
        if (!text::parse_number(v[static_cast<std::size_t>(pos[d])], p) ||
            (has_velocity && !text::parse_number(v[static_cast<std::size_t>(vel[d])], q)))
          fail("atom " + std::to_string(ids[u]) +
               ": a position or velocity is not a finite number");
        raw[6 * u + static_cast<std::size_t>(d)] = scaled ? p * box : p - lo[d];
        raw[6 * u + 3 + static_cast<std::size_t>(d)] = q;
      }
    }
    std::vector<std::size_t> order(static_cast<std::size_t>(n));
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return ids[a] < ids[b]; });
    for (std::size_t k = 1; k < order.size(); ++k)
      if (ids[order[k]] == ids[order[k - 1]])
        fail("atom id " + std::to_string(ids[order[k]]) + " appears twice");
    f.position.resize(static_cast<int>(n));
    f.velocity.resize(static_cast<int>(n));
    for (std::size_t k = 0; k < order.size(); ++k) {
      const double* r = &raw[6 * order[k]];
      f.position.x[k] = text::wrap_into(r[0], box);
      f.position.y[k] = text::wrap_into(r[1], box);
      f.position.z[k] = text::wrap_into(r[2], box);
      f.velocity.x[k] = r[3];
      f.velocity.y[k] = r[4];
      f.velocity.z[k] = r[5];
    }
    const std::size_t count = extra.size(), agents = order.size();
    f.columns.resize(count * agents);
    for (std::size_t k = 0; k < agents; ++k)
      for (std::size_t j = 0; j < count; ++j)
        f.columns[j * agents + k] = values[order[k] * count + j];
  }

  double dt_;
};

}  // namespace

std::unique_ptr<TrajectoryReader> open_lammps(const std::string& path, double dt) {
  return std::make_unique<LammpsReader>(path, dt);
}

}  // namespace floc
