// Extended XYZ (as ASE and OVITO read it): per frame a line with N, a comment line of
// key=value pairs, then one line per agent:
//   200
//   Lattice="50 0 0 0 50 0 0 0 50" Properties=species:S:1:pos:R:3:velo:R:3 Time=1.5 Step=300 ...
//   X 12.5 3.25 40.125 4.9 -0.3 0.8      (X: the dummy species ASE and OVITO know)
// Numbers are written in the shortest form that reads back exactly. Read: the Properties
// of type R or I with one column besides pos (energy:R:1, tag:I:1, ...) are kept as
// per-agent columns.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>

#include <unistd.h>

#include "io/checkpoint.h"
#include "io/text_reader.h"
#include "io/text_util.h"
#include "io/trajectory.h"
#include "sim/serialize.h"

namespace floc {

namespace {

class XyzWriter : public TrajectoryWriter {
 public:
  XyzWriter(const std::string& path, const TrajectoryMeta& meta, const std::string* resume)
      : path_(path), meta_(meta) {
    // A crash after the file was complete but before the job was: it is written again.
    if (resume && access((path_ + ".part").c_str(), F_OK) != 0)
      std::rename(path_.c_str(), (path_ + ".part").c_str());
    file_ = std::fopen((path_ + ".part").c_str(), resume ? "r+b" : "wb");
    if (!file_)
      throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
    if (resume) {
      ByteReader r(*resume);
      const auto length = r.get<std::int64_t>();
      if (::ftruncate(fileno(file_), length) != 0 || std::fseek(file_, 0, SEEK_END) != 0)
        throw std::runtime_error("cannot resume " + path_ + ".part: " + std::strerror(errno));
    }
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    lattice_ = "Lattice=\"";
    for (int i = 0; i < 9; ++i) {
      if (i) lattice_ += ' ';
      if (i % 4 == 0)
        text::append_number(lattice_, meta.box);
      else
        lattice_ += '0';
    }
    lattice_ += "\" Properties=species:S:1:pos:R:3:velo:R:3";
  }
  ~XyzWriter() override {
    if (file_) std::fclose(file_);
  }

  void write(std::int64_t step, double time, const Vec3Array& p, const Vec3Array& v,
             double efficiency) override {
    const std::size_t n = p.x.size();
    line_.clear();
    line_ += std::to_string(n);
    line_ += '\n';
    line_ += lattice_;
    line_ += " Time=";
    text::append_number(line_, time);
    line_ += " Step=" + std::to_string(step) + " E=";
    text::append_number(line_, efficiency);
    if (meta_.dt > 0) {
      line_ += " dt=";
      text::append_number(line_, meta_.dt);
    }
    if (meta_.speed > 0) {
      line_ += " v0=";
      text::append_number(line_, meta_.speed);
    }
    line_ += " pbc=\"T T T\"\n";
    for (std::size_t i = 0; i < n; ++i) {
      line_ += 'X';  // ASE's and OVITO's dummy species
      for (double c : {p.x[i], p.y[i], p.z[i], v.x[i], v.y[i], v.z[i]}) {
        line_ += ' ';
        text::append_number(line_, c);
      }
      line_ += '\n';
    }
    if (std::fwrite(line_.data(), 1, line_.size(), file_) != line_.size())
      throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
  }

  void write_efficiency(std::int64_t, double, double, const double*) override {}

  std::string checkpoint() override {
    if (std::fflush(file_) != 0)
      throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
    sync_file(fileno(file_), path_ + ".part");
    ByteWriter w;
    w.put<std::int64_t>(std::ftell(file_));
    return w.take();
  }

  void close_incomplete() override { close(path_ + ".part"); }

  void close(const std::string& final_path) override {
    const bool ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!ok) throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
    if (std::rename((path_ + ".part").c_str(), final_path.c_str()) != 0)
      throw std::runtime_error("cannot rename " + path_ + ".part to " + final_path + ": " +
                               std::strerror(errno));
  }

 private:
  std::string path_;
  TrajectoryMeta meta_;
  std::FILE* file_ = nullptr;
  std::string lattice_, line_;
};

// key=value pairs of an extended XYZ comment line; values may be "quoted".
std::map<std::string, std::string> comment_pairs(const std::string& line) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t k = i;
    while (i < line.size() && line[i] != '=' && line[i] != ' ' && line[i] != '\t') ++i;
    std::string key = line.substr(k, i - k);
    std::string value;
    if (i < line.size() && line[i] == '=') {
      ++i;
      if (i < line.size() && line[i] == '"') {
        const std::size_t close = line.find('"', i + 1);
        const std::size_t end = close == std::string::npos ? line.size() : close;
        value = line.substr(i + 1, end - i - 1);
        i = close == std::string::npos ? line.size() : close + 1;
      } else {
        const std::size_t v = i;
        while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
        value = line.substr(v, i - v);
      }
    }
    if (!key.empty()) out[key] = value;
  }
  return out;
}

class XyzReader : public TextTrajectoryReader {
 public:
  XyzReader(const std::string& path, double dt) : TextTrajectoryReader(path), dt_arg_(dt) {
    header_.format = "xyz";
    read_first("no frames (expected a line with N)");
  }

 private:
  bool read_frame(TrajectoryFrame& f) override {
    std::string line;
    do {
      if (!in_.next(line)) return false;
    } while (line.find_first_not_of(" \t") == std::string::npos);
    if (frame_ >= 0)
      ++frame_;
    else
      frame_ = 0;
    std::int64_t n = 0;
    const auto count = text::fields(line);
    if (count.size() != 1 || !text::parse_integer(count[0], n) || n < 1)
      fail("expected the number of atoms, got \"" + line.substr(0, 40) + "\"");
    if (!text::atoms_fit(n, file_bytes_))
      fail(std::to_string(n) + " atoms: more than the file can hold (or than 10^8)");
    if (header_.agents != 0 && n != header_.agents)
      fail("has " + std::to_string(n) + " atoms, the first frame " +
           std::to_string(header_.agents) + " (N must not change)");
    if (!in_.next(line)) fail("truncated: no comment line");
    const auto kv = comment_pairs(line);
    // The box.
    const auto lat = kv.find("Lattice");
    if (lat == kv.end()) fail("no box: the comment line has no Lattice=\"...\"");
    double m[9];
    const auto lf = text::fields(lat->second);
    if (lf.size() != 9) fail("Lattice needs 9 numbers, got " + std::to_string(lf.size()));
    for (int i = 0; i < 9; ++i)
      if (!text::parse_number(lf[static_cast<std::size_t>(i)], m[i]))
        fail("Lattice has a value that is not a finite number");
    const double box = m[0];
    if (!(box > 0) || m[4] != box || m[8] != box || m[1] != 0 || m[2] != 0 || m[3] != 0 ||
        m[5] != 0 || m[6] != 0 || m[7] != 0)
      fail("Lattice is not a cube \"L 0 0 0 L 0 0 0 L\" (floc films cubic periodic boxes)");
    if (header_.box != 0 && box != header_.box) fail("the box changed (floc needs a fixed box)");
    // The columns.
    const auto props = kv.find("Properties");
    if (props == kv.end()) fail("no Properties=... (need pos:R:3, and velo:R:3 or momenta:R:3)");
    int column = 0, pos = -1, vel = -1, momenta = -1, masses = -1;
    std::vector<std::pair<std::string, int>> scalars;  // R or I, one column: where it stands
    {
      std::string p = props->second;
      std::vector<std::string> parts;
      std::size_t s = 0;
      for (;;) {
        const std::size_t c = p.find(':', s);
        parts.push_back(p.substr(s, c == std::string::npos ? std::string::npos : c - s));
        if (c == std::string::npos) break;
        s = c + 1;
      }
      if (parts.size() % 3 != 0) fail("Properties is not name:type:count triples");
      for (std::size_t i = 0; i < parts.size(); i += 3) {
        std::int64_t cnt = 0;
        if (!text::parse_integer(parts[i + 2], cnt) || cnt < 1 || cnt > 1000)
          fail("Properties has a bad count for " + parts[i] + " (allowed: 1 to 1000)");
        if (column + cnt > 100000) fail("Properties names more than 100000 columns");
        if (parts[i] == "pos" && cnt == 3) pos = column;
        if ((parts[i] == "velo" || parts[i] == "vel" || parts[i] == "velocities") && cnt == 3)
          vel = column;
        if (parts[i] == "momenta" && cnt == 3) momenta = column;  // ASE
        if (parts[i] == "masses" && cnt == 1) masses = column;
        if ((parts[i + 1] == "R" || parts[i + 1] == "I") && cnt == 1 && parts[i] != "id")
          scalars.emplace_back(parts[i], column);
        column += static_cast<int>(cnt);
      }
    }
    if (pos < 0) fail("Properties has no pos:R:3");
    // Velocities: stored, or ASE's momenta (over the masses where given), or none (then
    // positions only, and the reader's caller estimates them).
    const bool from_momenta = vel < 0 && momenta >= 0;
    if (from_momenta) vel = momenta;
    // Time, step.
    double time = static_cast<double>(frame_);
    std::int64_t step = frame_;
    bool has_step = false;
    if (auto it = kv.find("Step"); it != kv.end()) {
      if (!text::parse_integer(it->second, step)) fail("Step=" + it->second + " is not an integer");
      has_step = true;
    }
    double dt = dt_arg_;
    if (auto it = kv.find("dt"); it != kv.end() && !(dt_arg_ > 0)) {
      if (!text::parse_number(it->second, dt) || !(dt > 0))
        fail("dt=" + it->second + " is not > 0");
    }
    if (auto it = kv.find("Time"); it != kv.end()) {
      if (!text::parse_number(it->second, time))
        fail("Time=" + it->second + " is not a finite number");
    } else {
      time = static_cast<double>(has_step ? step : frame_) * (dt > 0 ? dt : 1.0);
    }
    if (frame_ > 0 && !(time > last_time_))
      fail("time " + std::to_string(time) + " s is not after the previous frame's " +
           std::to_string(last_time_) + " s (times must increase)");
    last_time_ = time;
    if (frame_ == 0) {
      header_.agents = static_cast<int>(n);
      header_.box = box;
      header_.has_steps = has_step;
      header_.dt = has_step && dt > 0 ? dt : 0;
      if (auto it = kv.find("v0"); it != kv.end()) text::parse_number(it->second, header_.speed);
      header_.times_from_steps = kv.find("Time") == kv.end();
      header_.velocities = vel < 0         ? "displacement"
                           : !from_momenta ? "stored"
                           : masses >= 0   ? "momenta / masses"
                                           : "momenta";
    }
    if (frame_ > 0 && (vel < 0) != (header_.velocities == "displacement"))
      fail(vel < 0 ? "Properties has no velocities where the first frame had them"
                   : "Properties has velocities where the first frame had none");
    // The per-agent columns: the first frame names them; a later frame finds them by name.
    auto find_scalar = [&](const std::string& name) {
      for (const auto& [key, at] : scalars)
        if (key == name) return at;
      return -1;
    };
    std::vector<int> extra;  // of each kept column, where it stands in this frame's lines
    if (frame_ == 0) {
      const auto limit = static_cast<std::size_t>(trajectory_column_limit(n));
      for (const auto& [key, at] : scalars)
        if (header_.columns.size() < limit && find_scalar(key) == at) {
          header_.columns.push_back(key);
          extra.push_back(at);
        }
    } else {
      for (const std::string& name : header_.columns) {
        const int at = find_scalar(name);
        if (at < 0) fail("Properties has no " + name + ":R:1 (or :I:1), which the first frame has");
        extra.push_back(at);
      }
    }
    // The atoms.
    f.step = step;
    f.time = time;
    f.position.resize(static_cast<int>(n));
    f.velocity.resize(static_cast<int>(n));
    int need = std::max(std::max(pos, vel) + 3, masses + 1);
    for (int at : extra) need = std::max(need, at + 1);
    const auto agents = static_cast<std::size_t>(n);
    f.columns.resize(extra.size() * agents);
    for (std::int64_t i = 0; i < n; ++i) {
      if (!in_.next(line))
        fail("truncated: " + std::to_string(i) + " of " + std::to_string(n) + " atom lines");
      const auto cols = text::fields(line);
      if (static_cast<int>(cols.size()) < need)
        fail("atom " + std::to_string(i) + " has " + std::to_string(cols.size()) +
             " columns, Properties needs " + std::to_string(column));
      double c[6] = {};
      for (int k = 0; k < 3; ++k) {
        if (!text::parse_number(cols[static_cast<std::size_t>(pos + k)], c[k]) ||
            (vel >= 0 && !text::parse_number(cols[static_cast<std::size_t>(vel + k)], c[3 + k])))
          fail("atom " + std::to_string(i) + ": a position or velocity is not a finite number");
      }
      if (from_momenta && masses >= 0) {
        double mass = 0;
        if (!text::parse_number(cols[static_cast<std::size_t>(masses)], mass) || !(mass > 0))
          fail("atom " + std::to_string(i) + ": its mass is not a number > 0");
        for (int k = 3; k < 6; ++k) c[k] /= mass;
      }
      const auto u = static_cast<std::size_t>(i);
      for (std::size_t j = 0; j < extra.size(); ++j)
        if (!text::parse_value(cols[static_cast<std::size_t>(extra[j])], f.columns[j * agents + u]))
          fail("atom " + std::to_string(i) + ": its " + header_.columns[j] + " is not a number");
      f.position.x[u] = text::wrap_into(c[0], box);
      f.position.y[u] = text::wrap_into(c[1], box);
      f.position.z[u] = text::wrap_into(c[2], box);
      f.velocity.x[u] = c[3];
      f.velocity.y[u] = c[4];
      f.velocity.z[u] = c[5];
    }
    return true;
  }

  double dt_arg_;
};

}  // namespace

std::unique_ptr<TrajectoryWriter> xyz_writer(const std::string& path, const TrajectoryMeta& meta,
                                             const std::string* resume) {
  return std::make_unique<XyzWriter>(path, meta, resume);
}

std::unique_ptr<TrajectoryReader> open_xyz(const std::string& path, double dt) {
  return std::make_unique<XyzReader>(path, dt);
}

}  // namespace floc
