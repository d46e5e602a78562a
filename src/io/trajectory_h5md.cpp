// H5MD 1.1 (https://nongnu.org/h5md/h5md.html) on HDF5:
//   /h5md                      version = [1, 1]; author/name; creator/name, creator/version
//   /particles/flock/box       dimension = 3, boundary = periodic x 3; edges = [L, L, L]
//   /particles/flock/position  step [T], time [T], value [T, N, 3]  (chunked, deflate)
//   /particles/flock/velocity  step and time linked to position's; value [T, N, 3]
//   (read, besides: the group's other per-particle scalar elements, such as charge with
//   value [T, N] or [T, N, 1], or a fixed [N] dataset, as per-agent columns)
//   /observables/efficiency    step, time, value [T']: the run's log-spaced E(t)
//   /observables/flock_heading value [T', 3] (step and time linked to efficiency's)
//   /parameters                floc_scene (the resolved scene, TOML), dt, speed
// The writer buffers a chunk's worth of frames and writes them at once.

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <filesystem>

#include "io/checkpoint.h"
#include "io/text_util.h"
#include "io/trajectory.h"
#include "sim/serialize.h"

namespace floc {

namespace {

// HDF5 prints its error stack by default; floc reports one line instead.
void quiet_hdf5() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

// Closes an hid_t with the right function when it goes out of scope.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }
  /// Gives up the id without closing it (the caller closed it).
  void release() { id_ = -1; }

 private:
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

void string_attribute(hid_t where, const char* name, const std::string& value) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), std::max<std::size_t>(1, value.size() + 1));
  H5Tset_strpad(type.get(), H5T_STR_NULLTERM);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(where, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr.get(), type.get(), value.c_str());
}

template <class T>
void number_attribute(hid_t where, const char* name, hid_t file_type, hid_t mem_type,
                      const T* values, hsize_t count) {
  Handle space(count == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), H5Sclose);
  Handle attr(H5Acreate2(where, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  H5Awrite(attr.get(), mem_type, values);
}

// A dataset that grows along its first axis: [T, inner...].
class Series {
 public:
  Series() = default;
  Series(hid_t parent, const char* name, hid_t file_type, hid_t mem_type,
         std::vector<hsize_t> inner, hsize_t chunk_frames, bool compress)
      : mem_type_(mem_type), inner_(std::move(inner)) {
    std::vector<hsize_t> dims{0}, max{H5S_UNLIMITED}, chunk{chunk_frames};
    for (hsize_t d : inner_) {
      dims.push_back(d);
      max.push_back(d);
      chunk.push_back(d);
      per_frame_ *= d;
    }
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max.data()),
                 H5Sclose);
    Handle plist(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    H5Pset_obj_track_times(plist.get(), false);
    H5Pset_chunk(plist.get(), static_cast<int>(chunk.size()), chunk.data());
    if (compress) {
      H5Pset_shuffle(plist.get());
      H5Pset_deflate(plist.get(), 1);
    }
    set_ = Handle(
        H5Dcreate2(parent, name, file_type, space.get(), H5P_DEFAULT, plist.get(), H5P_DEFAULT),
        H5Dclose);
  }
  bool ok() const { return set_.ok(); }
  /// Appends `frames` frames of per_frame values each.
  bool append(const void* data, hsize_t frames) {
    if (frames == 0) return true;
    std::vector<hsize_t> dims{rows_ + frames}, start{rows_}, count{frames};
    for (hsize_t d : inner_) {
      dims.push_back(d);
      start.push_back(0);
      count.push_back(d);
    }
    if (H5Dset_extent(set_.get(), dims.data()) < 0) return false;
    Handle file_space(H5Dget_space(set_.get()), H5Sclose);
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                        nullptr);
    Handle mem_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                     H5Sclose);
    if (H5Dwrite(set_.get(), mem_type_, mem_space.get(), file_space.get(), H5P_DEFAULT, data) < 0)
      return false;
    rows_ += frames;
    return true;
  }
  hsize_t per_frame() const { return per_frame_; }

 private:
  Handle set_;
  hid_t mem_type_ = -1;
  std::vector<hsize_t> inner_;
  hsize_t per_frame_ = 1;
  hsize_t rows_ = 0;
};

// Creation properties with no modification times, so the same calls give the same bytes.
Handle untimed(hid_t cls) {
  Handle p(H5Pcreate(cls), H5Pclose);
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

Handle timeless_group(hid_t parent, const char* name) {
  Handle gcpl = untimed(H5P_GROUP_CREATE);
  return {H5Gcreate2(parent, name, H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose};
}

// One H5MD file being written: the file and its growing datasets.
struct H5mdFile {
  Handle file;
  Series step, time, position, velocity, e_step, e_time, e_value, h_value;
  hsize_t chunk_frames = 1;

  H5mdFile(const std::string& path, const TrajectoryMeta& meta) {
    file = Handle(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    if (!file.ok()) throw std::runtime_error("cannot write " + path + ": HDF5 cannot create it");
    const hid_t f = file.get();
    {
      Handle h5md = timeless_group(f, "h5md");
      const int version[2] = {1, 1};
      number_attribute(h5md.get(), "version", H5T_STD_I32LE, H5T_NATIVE_INT, version, 2);
      Handle author = timeless_group(h5md.get(), "author");
      const char* user = std::getenv("USER");
      string_attribute(author.get(), "name", user && *user ? user : "unknown");
      Handle creator = timeless_group(h5md.get(), "creator");
      string_attribute(creator.get(), "name", "floc");
      string_attribute(creator.get(), "version", meta.creator_version);
    }
    Handle particles = timeless_group(f, "particles");
    Handle flock = timeless_group(particles.get(), "flock");
    {
      Handle box = timeless_group(flock.get(), "box");
      const int dimension = 3;
      number_attribute(box.get(), "dimension", H5T_STD_I32LE, H5T_NATIVE_INT, &dimension, 1);
      Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type.get(), 9);
      const char boundary[3][9] = {"periodic", "periodic", "periodic"};
      const hsize_t three = 3;
      Handle space(H5Screate_simple(1, &three, nullptr), H5Sclose);
      Handle attr(
          H5Acreate2(box.get(), "boundary", type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
          H5Aclose);
      H5Awrite(attr.get(), type.get(), boundary);
      const double edges[3] = {meta.box, meta.box, meta.box};
      Handle dcpl = untimed(H5P_DATASET_CREATE);
      Handle edge_set(H5Dcreate2(box.get(), "edges", H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                                 dcpl.get(), H5P_DEFAULT),
                      H5Dclose);
      H5Dwrite(edge_set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, edges);
    }
    const auto n = static_cast<hsize_t>(meta.agents);
    // About 256 KiB of positions per chunk, at most 256 frames.
    chunk_frames = std::clamp<hsize_t>((1u << 15) / std::max<hsize_t>(1, 3 * n), 1, 256);
    Handle position_group = timeless_group(flock.get(), "position");
    Handle velocity_group = timeless_group(flock.get(), "velocity");
    const bool z = meta.compress;
    step = Series(position_group.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, 1024, z);
    time = Series(position_group.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, 1024, z);
    position = Series(position_group.get(), "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
                      chunk_frames, z);
    velocity = Series(velocity_group.get(), "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {n, 3},
                      chunk_frames, z);
    H5Lcreate_hard(position_group.get(), "step", velocity_group.get(), "step", H5P_DEFAULT,
                   H5P_DEFAULT);
    H5Lcreate_hard(position_group.get(), "time", velocity_group.get(), "time", H5P_DEFAULT,
                   H5P_DEFAULT);
    Handle observables = timeless_group(f, "observables");
    Handle eff = timeless_group(observables.get(), "efficiency");
    Handle head = timeless_group(observables.get(), "flock_heading");
    e_step = Series(eff.get(), "step", H5T_STD_I64LE, H5T_NATIVE_INT64, {}, 256, false);
    e_time = Series(eff.get(), "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, 256, false);
    e_value = Series(eff.get(), "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {}, 256, false);
    h_value = Series(head.get(), "value", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, {3}, 256, false);
    H5Lcreate_hard(eff.get(), "step", head.get(), "step", H5P_DEFAULT, H5P_DEFAULT);
    H5Lcreate_hard(eff.get(), "time", head.get(), "time", H5P_DEFAULT, H5P_DEFAULT);
    Handle parameters = timeless_group(f, "parameters");
    string_attribute(parameters.get(), "floc_scene", meta.scene_toml);
    number_attribute(parameters.get(), "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &meta.dt, 1);
    number_attribute(parameters.get(), "speed", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &meta.speed, 1);
    if (!position.ok() || !velocity.ok() || !e_value.ok())
      throw std::runtime_error("cannot write " + path + ": HDF5 cannot create the datasets");
  }

  // Closes every dataset, then the file; false if HDF5 could not write it all.
  bool close() {
    step = Series();
    time = Series();
    position = Series();
    velocity = Series();
    e_step = Series();
    e_time = Series();
    e_value = Series();
    h_value = Series();
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) return false;
    const herr_t closed = H5Fclose(file.get());
    file.release();
    return closed >= 0;
  }
};

void replay_segment(const std::string& path, TrajectoryWriter& out);

// Writes "<path>.part". A checkpoint closes it as segment "<path>.seg<K>" and starts the
// next; close() renames a lone file, or replays every segment, in order, into the final
// one: the same calls in the same order as without checkpoints, so the same bytes.
class H5mdWriter : public TrajectoryWriter {
 public:
  H5mdWriter(const std::string& path, const TrajectoryMeta& meta, const std::string* resume)
      : path_(path), meta_(meta) {
    quiet_hdf5();
    part_ = path + ".part";
    if (resume) {
      ByteReader r(*resume);
      segments_ = r.get<std::int64_t>();
      // What was written after the checkpoint goes: later segments and the open file.
      for (std::int64_t k = segments_;; ++k)
        if (std::remove(segment(k).c_str()) != 0) break;
      std::remove(path.c_str());  // a merged file of a crash before the job ended
    }
    file_ = std::make_unique<H5mdFile>(part_, meta_);
  }
  ~H5mdWriter() override {
    if (file_) file_->close();
  }
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;

  void write(std::int64_t step, double time, const Vec3Array& p, const Vec3Array& v,
             double) override {
    steps_.push_back(step);
    times_.push_back(time);
    for (std::size_t i = 0; i < p.x.size(); ++i) {
      positions_.insert(positions_.end(), {p.x[i], p.y[i], p.z[i]});
      velocities_.insert(velocities_.end(), {v.x[i], v.y[i], v.z[i]});
    }
    if (steps_.size() >= file_->chunk_frames) flush();
  }

  void write_efficiency(std::int64_t step, double time, double e, const double* heading) override {
    e_steps_.push_back(step);
    e_times_.push_back(time);
    e_values_.push_back(e);
    headings_.insert(headings_.end(), heading, heading + 3);
    if (e_steps_.size() >= 256) flush_efficiency();
  }

  std::string checkpoint() override {
    close_part();
    if (std::rename(part_.c_str(), segment(segments_).c_str()) != 0)
      throw std::runtime_error("cannot rename " + part_ + ": " + std::strerror(errno));
    ++segments_;
    sync_directory(std::filesystem::path(part_).parent_path().string());
    file_ = std::make_unique<H5mdFile>(part_, meta_);
    ByteWriter w;
    w.put<std::int64_t>(segments_);
    return w.take();
  }

  void close_incomplete() override { close_part(); }

  void close(const std::string& final_path) override {
    close_part();
    if (segments_ == 0) {
      if (std::rename(part_.c_str(), final_path.c_str()) != 0)
        throw std::runtime_error("cannot rename " + part_ + " to " + final_path + ": " +
                                 std::strerror(errno));
      return;
    }
    if (std::rename(part_.c_str(), segment(segments_).c_str()) != 0)
      throw std::runtime_error("cannot rename " + part_ + ": " + std::strerror(errno));
    const std::int64_t count = segments_ + 1;
    {
      H5mdWriter whole(path_, meta_, nullptr);
      for (std::int64_t k = 0; k < count; ++k) replay_segment(segment(k), whole);
      whole.close(final_path);
    }
    segments_ = count;  // kept until discard_segments(): a crash before the job ends resumes
  }

  void discard_segments() override {
    for (std::int64_t k = 0; k < segments_; ++k) std::remove(segment(k).c_str());
    segments_ = 0;
  }

 private:
  std::string segment(std::int64_t k) const { return path_ + ".seg" + std::to_string(k); }
  [[noreturn]] void fail(const char* what) const {
    throw std::runtime_error(std::string(what) + " " + part_ + " (HDF5 write failed: disk full?)");
  }
  void close_part() {
    if (!file_) return;
    flush();
    flush_efficiency();
    const bool ok = file_->close();
    file_.reset();
    if (!ok) fail("cannot write");
  }
  void flush() {
    const hsize_t k = steps_.size();
    if (k == 0) return;
    H5mdFile& f = *file_;
    if (!f.step.append(steps_.data(), k) || !f.time.append(times_.data(), k) ||
        !f.position.append(positions_.data(), k) || !f.velocity.append(velocities_.data(), k))
      fail("cannot write");
    steps_.clear();
    times_.clear();
    positions_.clear();
    velocities_.clear();
  }
  void flush_efficiency() {
    const hsize_t k = e_steps_.size();
    if (k == 0) return;
    H5mdFile& f = *file_;
    if (!f.e_step.append(e_steps_.data(), k) || !f.e_time.append(e_times_.data(), k) ||
        !f.e_value.append(e_values_.data(), k) || !f.h_value.append(headings_.data(), k))
      fail("cannot write");
    e_steps_.clear();
    e_times_.clear();
    e_values_.clear();
    headings_.clear();
  }

  std::string path_, part_;
  TrajectoryMeta meta_;
  std::unique_ptr<H5mdFile> file_;
  std::int64_t segments_ = 0;
  std::vector<std::int64_t> steps_, e_steps_;
  std::vector<double> times_, positions_, velocities_, e_times_, e_values_, headings_;
};

// ---------------------------------------------------------------------------------------

class H5mdReader : public TrajectoryReader {
 public:
  explicit H5mdReader(const std::string& path) : path_(path) {
    quiet_hdf5();
    file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (!file_.ok()) fail_open("not a readable HDF5 file (truncated or damaged?)");
    header_.format = "h5md";
    const hid_t f = file_.get();
    if (H5Lexists(f, "particles", H5P_DEFAULT) <= 0) fail_open("no /particles group (not H5MD)");
    std::string name = "flock";
    if (H5Lexists(f, "particles/flock", H5P_DEFAULT) <= 0) {
      Handle particles(H5Gopen2(f, "particles", H5P_DEFAULT), H5Gclose);
      H5G_info_t info{};
      H5Gget_info(particles.get(), &info);
      if (info.nlinks == 0) fail_open("/particles holds no particle group");
      char buf[256] = {};
      H5Lget_name_by_idx(particles.get(), ".", H5_INDEX_NAME, H5_ITER_INC, 0, buf, sizeof buf,
                         H5P_DEFAULT);
      name = buf;
    }
    const std::string g = "particles/" + name;
    read_box(g + "/box");
    open_element(g + "/position", position_, true);
    open_element(g + "/velocity", velocity_, false);
    if (velocity_.frames != position_.frames)
      fail_open(g + "/velocity has " + std::to_string(velocity_.frames) + " frames, position " +
                std::to_string(position_.frames));
    open_columns(g);
    header_.has_steps = true;
    if (H5Lexists(f, "parameters", H5P_DEFAULT) > 0) {
      Handle parameters(H5Gopen2(f, "parameters", H5P_DEFAULT), H5Gclose);
      header_.scene_toml = string_attr(parameters.get(), "floc_scene");
      header_.dt = double_attr(parameters.get(), "dt");
      header_.speed = double_attr(parameters.get(), "speed");
    }
    if (H5Lexists(f, "observables", H5P_DEFAULT) > 0 &&
        H5Lexists(f, "observables/efficiency", H5P_DEFAULT) > 0) {
      Handle t(H5Dopen2(f, "observables/efficiency/time", H5P_DEFAULT), H5Dclose);
      Handle v(H5Dopen2(f, "observables/efficiency/value", H5P_DEFAULT), H5Dclose);
      if (t.ok() && v.ok()) {
        const hsize_t n = length(v);
        if (n > 10000000)
          fail_open("observables/efficiency holds " + std::to_string(n) +
                    " points (floc reads at most 10^7)");
        const auto tt = read_vector<double>(t, H5T_NATIVE_DOUBLE, n, "efficiency time");
        const auto vv = read_vector<double>(v, H5T_NATIVE_DOUBLE, n, "efficiency value");
        for (hsize_t k = 0; k < n; ++k) header_.efficiency_log.emplace_back(tt[k], vv[k]);
      }
    }
  }

  const TrajectoryHeader& header() const override { return header_; }

  bool next(TrajectoryFrame& f) override {
    if (next_ >= position_.frames) return false;
    const auto k = static_cast<std::size_t>(next_);
    // Steps and times a block at a time: memory stays flat however many frames there are.
    if (next_ >= block_start_ + steps_.size()) {
      block_start_ = next_;
      const hsize_t count = std::min<hsize_t>(65536, position_.frames - next_);
      steps_.resize(static_cast<std::size_t>(count));
      times_.resize(static_cast<std::size_t>(count));
      read_rows(position_.step, H5T_NATIVE_INT64, block_start_, count, steps_.data(), "step");
      if (position_.time.ok()) {
        read_rows(position_.time, H5T_NATIVE_DOUBLE, block_start_, count, times_.data(), "time");
      } else {
        const double dt = header_.dt > 0 ? header_.dt : 1.0;
        for (std::size_t i = 0; i < steps_.size(); ++i)
          times_[i] = static_cast<double>(steps_[i]) * dt;
      }
    }
    const auto b = static_cast<std::size_t>(next_ - block_start_);
    const double time = times_[b];
    if (!std::isfinite(time)) fail_frame(k, "time is not a finite number");
    if (next_ > 0 && !(time > last_time_))
      fail_frame(k, "time " + std::to_string(time) + " is not after the previous frame's " +
                        std::to_string(last_time_) + " (times must increase)");
    last_time_ = time;
    read_frame(position_, "position", buffer_);
    f.position.resize(header_.agents);
    const double box = header_.box;
    for (std::size_t i = 0; i < static_cast<std::size_t>(header_.agents); ++i) {
      const double* r = &buffer_[3 * i];
      if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2]))
        fail_frame(k, "position of agent " + std::to_string(i) + " is not finite");
      f.position.x[i] = text::wrap_into(r[0], box);
      f.position.y[i] = text::wrap_into(r[1], box);
      f.position.z[i] = text::wrap_into(r[2], box);
    }
    read_frame(velocity_, "velocity", buffer_);
    f.velocity.resize(header_.agents);
    for (std::size_t i = 0; i < static_cast<std::size_t>(header_.agents); ++i) {
      const double* r = &buffer_[3 * i];
      if (!std::isfinite(r[0]) || !std::isfinite(r[1]) || !std::isfinite(r[2]))
        fail_frame(k, "velocity of agent " + std::to_string(i) + " is not finite");
      f.velocity.x[i] = r[0];
      f.velocity.y[i] = r[1];
      f.velocity.z[i] = r[2];
    }
    read_columns(k, f.columns);
    f.step = steps_[b];
    f.time = time;
    ++next_;
    return true;
  }

 private:
  struct Element {
    Handle value, step, time;
    hsize_t frames = 0;
  };
  // A per-agent column: a time series (value [frames, N] or [frames, N, 1]) or, when value
  // is not open, a fixed dataset's values.
  struct Column {
    Handle value;
    std::vector<double> fixed;
  };

  // The dimensions of a dataset of numbers (integer or floating point) of rank 1 to 3; empty
  // if it is not one.
  static std::vector<hsize_t> numeric_dims(hid_t set) {
    Handle type(H5Dget_type(set), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) return {};
    Handle space(H5Dget_space(set), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 3) return {};
    std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
    if (H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) return {};
    return dims;
  }

  // The per-agent scalar elements of the particle group `g`, in name order: time series
  // with as many frames as position, and fixed datasets of N values (see
  // TrajectoryHeader::columns). Anything else in the group is left out.
  void open_columns(const std::string& g) {
    Handle group(H5Gopen2(file_.get(), g.c_str(), H5P_DEFAULT), H5Gclose);
    H5G_info_t info{};
    if (!group.ok() || H5Gget_info(group.get(), &info) < 0) return;
    const auto n = static_cast<hsize_t>(header_.agents);
    const auto limit = static_cast<std::size_t>(trajectory_column_limit(header_.agents));
    const hsize_t links = std::min<hsize_t>(info.nlinks, 4096);
    for (hsize_t i = 0; i < links && columns_.size() < limit; ++i) {
      char buf[256] = {};
      const ssize_t size = H5Lget_name_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, buf,
                                              sizeof buf, H5P_DEFAULT);
      if (size < 1 || size >= static_cast<ssize_t>(sizeof buf)) continue;
      const std::string name(buf, static_cast<std::size_t>(size));
      if (name == "position" || name == "velocity" || name == "box" || name == "id" ||
          name == "image")
        continue;
      // Hard links only: an external link would open another file.
      H5L_info_t link{};
      if (H5Lget_info_by_idx(group.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, &link, H5P_DEFAULT) <
              0 ||
          link.type != H5L_TYPE_HARD)
        continue;
      Handle object(H5Oopen(group.get(), name.c_str(), H5P_DEFAULT), H5Oclose);
      if (!object.ok()) continue;
      Column c;
      const H5I_type_t kind = H5Iget_type(object.get());
      if (kind == H5I_GROUP) {
        if (H5Lexists(object.get(), "value", H5P_DEFAULT) <= 0 ||
            H5Lget_info(object.get(), "value", &link, H5P_DEFAULT) < 0 ||
            link.type != H5L_TYPE_HARD)
          continue;
        c.value = Handle(H5Dopen2(object.get(), "value", H5P_DEFAULT), H5Dclose);
        if (!c.value.ok()) continue;
        const auto dims = numeric_dims(c.value.get());
        if (dims.size() < 2 || dims[0] != position_.frames || dims[1] != n ||
            (dims.size() == 3 && dims[2] != 1))
          continue;
      } else if (kind == H5I_DATASET) {
        const auto dims = numeric_dims(object.get());
        if (dims.empty() || dims[0] != n || (dims.size() == 2 && dims[1] != 1) || dims.size() > 2)
          continue;
        c.fixed.resize(static_cast<std::size_t>(n));
        if (H5Dread(object.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                    c.fixed.data()) < 0)
          fail_open("cannot read " + g + "/" + name + " (truncated or damaged?)");
      } else {
        continue;
      }
      header_.columns.push_back(name);
      columns_.push_back(std::move(c));
    }
  }

  // Frame k of every column into `out` (column-major by column).
  void read_columns(std::size_t k, std::vector<double>& out) {
    const auto n = static_cast<hsize_t>(header_.agents);
    out.resize(static_cast<std::size_t>(n) * columns_.size());
    for (std::size_t j = 0; j < columns_.size(); ++j) {
      const Column& c = columns_[j];
      double* to = out.data() + j * static_cast<std::size_t>(n);
      if (!c.value.ok()) {
        std::copy(c.fixed.begin(), c.fixed.end(), to);
        continue;
      }
      Handle file_space(H5Dget_space(c.value.get()), H5Sclose);
      const hsize_t start[3] = {next_, 0, 0}, count[3] = {1, n, 1};
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
      Handle mem(H5Screate_simple(1, &n, nullptr), H5Sclose);
      if (H5Dread(c.value.get(), H5T_NATIVE_DOUBLE, mem.get(), file_space.get(), H5P_DEFAULT, to) <
          0)
        fail_frame(k, "cannot read the " + header_.columns[j] + " column (truncated or damaged?)");
    }
  }

  [[noreturn]] void fail_open(const std::string& what) const {
    throw TrajectoryError(path_ + ": " + what);
  }
  [[noreturn]] void fail_frame(std::size_t k, const std::string& what) const {
    throw TrajectoryError(path_ + ": frame " + std::to_string(k) + ": " + what);
  }

  static hsize_t length(const Handle& set) {
    Handle space(H5Dget_space(set.get()), H5Sclose);
    hsize_t dims[8] = {};
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 1 || rank > 8) return 0;
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    return dims[0];
  }

  template <class T>
  std::vector<T> read_vector(const Handle& set, hid_t mem_type, hsize_t n, const char* what) {
    if (length(set) < n) fail_open(std::string(what) + " has fewer entries than there are frames");
    std::vector<T> out(static_cast<std::size_t>(n));
    Handle file_space(H5Dget_space(set.get()), H5Sclose);
    const hsize_t start = 0;
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
    Handle mem(H5Screate_simple(1, &n, nullptr), H5Sclose);
    if (n > 0 &&
        H5Dread(set.get(), mem_type, mem.get(), file_space.get(), H5P_DEFAULT, out.data()) < 0)
      fail_open(std::string("cannot read ") + what + " (truncated or damaged?)");
    return out;
  }

  void read_rows(const Handle& set, hid_t mem_type, hsize_t start, hsize_t n, void* out,
                 const char* what) {
    Handle file_space(H5Dget_space(set.get()), H5Sclose);
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, &start, nullptr, &n, nullptr);
    Handle mem(H5Screate_simple(1, &n, nullptr), H5Sclose);
    if (H5Dread(set.get(), mem_type, mem.get(), file_space.get(), H5P_DEFAULT, out) < 0)
      fail_frame(static_cast<std::size_t>(start),
                 std::string("cannot read the ") + what + " (truncated or damaged?)");
  }

  // Elements of an attribute (1 for a scalar).
  static hssize_t points(hid_t attr) {
    Handle space(H5Aget_space(attr), H5Sclose);
    return H5Sget_simple_extent_npoints(space.get());
  }

  void read_box(const std::string& where) {
    const hid_t f = file_.get();
    if (H5Lexists(f, where.c_str(), H5P_DEFAULT) <= 0) fail_open("no box (" + where + ")");
    Handle box(H5Gopen2(f, where.c_str(), H5P_DEFAULT), H5Gclose);
    if (H5Aexists(box.get(), "dimension") > 0) {
      Handle a(H5Aopen(box.get(), "dimension", H5P_DEFAULT), H5Aclose);
      int d = 0;
      if (points(a.get()) != 1) fail_open(where + ": dimension is not one number");
      H5Aread(a.get(), H5T_NATIVE_INT, &d);
      if (d != 3) fail_open(where + ": dimension " + std::to_string(d) + " (floc needs 3)");
    }
    if (H5Aexists(box.get(), "boundary") > 0) {
      Handle a(H5Aopen(box.get(), "boundary", H5P_DEFAULT), H5Aclose);
      Handle type(H5Aget_type(a.get()), H5Tclose);
      if (points(a.get()) != 3 || H5Tget_class(type.get()) != H5T_STRING)
        fail_open(where + ": boundary is not 3 strings");
      bool periodic = true;
      if (H5Tis_variable_str(type.get()) > 0) {
        char* s[3] = {};
        Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mem.get(), H5T_VARIABLE);
        H5Aread(a.get(), mem.get(), s);
        for (char* p : s) {
          periodic = periodic && p && std::strcmp(p, "periodic") == 0;
          H5free_memory(p);
        }
      } else {
        const std::size_t size = H5Tget_size(type.get());
        if (size > 4096) fail_open(where + ": boundary is not 3 strings");
        std::vector<char> raw(3 * size + 1, 0);
        H5Aread(a.get(), type.get(), raw.data());
        for (int i = 0; i < 3; ++i)
          periodic = periodic &&
                     std::string(raw.data() + static_cast<std::size_t>(i) * size,
                                 strnlen(raw.data() + static_cast<std::size_t>(i) * size, size)) ==
                         "periodic";
      }
      if (!periodic) fail_open(where + ": boundary is not periodic in x, y and z");
    }
    const std::string edges = where + "/edges";
    H5O_info_t info{};
    if (H5Lexists(f, edges.c_str(), H5P_DEFAULT) <= 0) fail_open("no box edges (" + edges + ")");
    Handle set(H5Dopen2(f, edges.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.ok()) fail_open(edges + " is not a fixed dataset (floc needs a fixed box)");
    (void)info;
    double e[3] = {};
    if (length(set) != 3 ||
        H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, e) < 0)
      fail_open(edges + " is not 3 numbers");
    if (!(e[0] > 0) || !std::isfinite(e[0]) || e[1] != e[0] || e[2] != e[0])
      fail_open(edges + " is not a cube (floc films cubic periodic boxes)");
    header_.box = e[0];
  }

  void open_element(const std::string& where, Element& el, bool first) {
    const hid_t f = file_.get();
    if (H5Lexists(f, where.c_str(), H5P_DEFAULT) <= 0) fail_open("no " + where);
    el.value = Handle(H5Dopen2(f, (where + "/value").c_str(), H5P_DEFAULT), H5Dclose);
    el.step = Handle(H5Dopen2(f, (where + "/step").c_str(), H5P_DEFAULT), H5Dclose);
    if (H5Lexists(f, (where + "/time").c_str(), H5P_DEFAULT) > 0)
      el.time = Handle(H5Dopen2(f, (where + "/time").c_str(), H5P_DEFAULT), H5Dclose);
    if (!el.value.ok() || !el.step.ok()) fail_open(where + " needs value and step datasets");
    Handle space(H5Dget_space(el.value.get()), H5Sclose);
    hsize_t dims[3] = {};
    if (H5Sget_simple_extent_ndims(space.get()) != 3)
      fail_open(where + "/value is not [frames, N, 3]");
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    if (dims[2] != 3) fail_open(where + "/value is not [frames, N, 3]");
    if (dims[0] == 0) fail_open(where + " holds no frames");
    if (first) {
      if (dims[1] < 1 || dims[1] > 100000000) fail_open(where + "/value has a bad N");
      header_.agents = static_cast<int>(dims[1]);
    } else if (dims[1] != static_cast<hsize_t>(header_.agents)) {
      fail_open(where + " has " + std::to_string(dims[1]) + " agents, position " +
                std::to_string(header_.agents));
    }
    if (length(el.step) < dims[0])
      fail_open(where + "/step is shorter than value (fixed-interval steps are not supported)");
    el.frames = dims[0];
  }

  void read_frame(const Element& el, const char* what, std::vector<double>& out) {
    const auto n = static_cast<hsize_t>(header_.agents);
    out.resize(static_cast<std::size_t>(3 * n));
    Handle file_space(H5Dget_space(el.value.get()), H5Sclose);
    const hsize_t start[3] = {next_, 0, 0}, count[3] = {1, n, 3};
    H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    Handle mem(H5Screate_simple(3, count, nullptr), H5Sclose);
    if (H5Dread(el.value.get(), H5T_NATIVE_DOUBLE, mem.get(), file_space.get(), H5P_DEFAULT,
                out.data()) < 0)
      fail_frame(static_cast<std::size_t>(next_),
                 std::string("cannot read the ") + what + " (truncated or damaged?)");
  }

  std::string string_attr(hid_t where, const char* name) {
    if (H5Aexists(where, name) <= 0) return "";
    Handle a(H5Aopen(where, name, H5P_DEFAULT), H5Aclose);
    Handle type(H5Aget_type(a.get()), H5Tclose);
    if (H5Tget_class(type.get()) != H5T_STRING || points(a.get()) != 1) return "";
    if (H5Tis_variable_str(type.get()) > 0) {
      char* s = nullptr;
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), H5T_VARIABLE);
      H5Aread(a.get(), mem.get(), &s);
      std::string out = s ? s : "";
      H5free_memory(s);
      return out;
    }
    const std::size_t size = H5Tget_size(type.get());
    if (size > (std::size_t{1} << 26))
      fail_open(std::string("attribute ") + name + " is a string of " + std::to_string(size) +
                " bytes (floc reads at most 64 MiB)");
    std::vector<char> raw(size + 1, 0);
    H5Aread(a.get(), type.get(), raw.data());
    return std::string(raw.data(), strnlen(raw.data(), size));
  }
  double double_attr(hid_t where, const char* name) {
    if (H5Aexists(where, name) <= 0) return 0;
    Handle a(H5Aopen(where, name, H5P_DEFAULT), H5Aclose);
    if (points(a.get()) != 1) return 0;
    double v = 0;
    H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v);
    return std::isfinite(v) ? v : 0;
  }

  std::string path_;
  Handle file_;
  TrajectoryHeader header_;
  Element position_, velocity_;
  std::vector<Column> columns_;      // of header_.columns
  std::vector<std::int64_t> steps_;  // of frames block_start_ ..
  std::vector<double> times_;
  hsize_t block_start_ = 0;
  double last_time_ = 0;
  std::vector<double> buffer_;
  hsize_t next_ = 0;
};

// A segment's calls again: states and efficiency points by step, each point before the
// state of its step (the order the trajectory sink makes them in).
void replay_segment(const std::string& path, TrajectoryWriter& out) {
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.ok()) throw std::runtime_error("cannot read " + path + " (a trajectory segment)");
  auto open = [&](const char* name) {
    Handle d(H5Dopen2(file.get(), name, H5P_DEFAULT), H5Dclose);
    if (!d.ok()) throw std::runtime_error("cannot read " + path + ": no " + name);
    return d;
  };
  auto rows = [](const Handle& d) {
    Handle space(H5Dget_space(d.get()), H5Sclose);
    hsize_t dims[3] = {};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    return dims[0];
  };
  auto read_all = [&](const Handle& d, hid_t type, void* data) {
    if (H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      throw std::runtime_error("cannot read " + path);
  };
  Handle step = open("particles/flock/position/step"), time = open("particles/flock/position/time");
  Handle pos = open("particles/flock/position/value"), vel = open("particles/flock/velocity/value");
  Handle e_step = open("observables/efficiency/step"), e_time = open("observables/efficiency/time");
  Handle e_value = open("observables/efficiency/value");
  Handle heading = open("observables/flock_heading/value");
  const hsize_t frames = rows(step), points = rows(e_step);
  std::vector<std::int64_t> steps(frames), e_steps(points);
  std::vector<double> times(frames), e_times(points), e_values(points), headings(3 * points);
  if (frames) {
    read_all(step, H5T_NATIVE_INT64, steps.data());
    read_all(time, H5T_NATIVE_DOUBLE, times.data());
  }
  if (points) {
    read_all(e_step, H5T_NATIVE_INT64, e_steps.data());
    read_all(e_time, H5T_NATIVE_DOUBLE, e_times.data());
    read_all(e_value, H5T_NATIVE_DOUBLE, e_values.data());
    read_all(heading, H5T_NATIVE_DOUBLE, headings.data());
  }
  Handle space(H5Dget_space(pos.get()), H5Sclose);
  hsize_t dims[3] = {};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const hsize_t n = dims[1];
  std::vector<double> buffer(static_cast<std::size_t>(3 * n));
  Vec3Array p, v;
  p.resize(static_cast<int>(n));
  v.resize(static_cast<int>(n));
  auto read_frame = [&](const Handle& d, hsize_t k, Vec3Array& to) {
    Handle fs(H5Dget_space(d.get()), H5Sclose);
    const hsize_t start[3] = {k, 0, 0}, count[3] = {1, n, 3};
    H5Sselect_hyperslab(fs.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
    Handle ms(H5Screate_simple(3, count, nullptr), H5Sclose);
    if (H5Dread(d.get(), H5T_NATIVE_DOUBLE, ms.get(), fs.get(), H5P_DEFAULT, buffer.data()) < 0)
      throw std::runtime_error("cannot read " + path);
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      to.x[i] = buffer[3 * i];
      to.y[i] = buffer[3 * i + 1];
      to.z[i] = buffer[3 * i + 2];
    }
  };
  std::size_t j = 0;
  for (std::size_t i = 0; i <= steps.size(); ++i) {
    while (j < e_steps.size() && (i == steps.size() || e_steps[j] <= steps[i])) {
      out.write_efficiency(e_steps[j], e_times[j], e_values[j], &headings[3 * j]);
      ++j;
    }
    if (i == steps.size()) break;
    read_frame(pos, i, p);
    read_frame(vel, i, v);
    out.write(steps[i], times[i], p, v, 0);
  }
}

}  // namespace

std::unique_ptr<TrajectoryWriter> h5md_writer(const std::string& path, const TrajectoryMeta& meta,
                                              const std::string* resume) {
  return std::make_unique<H5mdWriter>(path, meta, resume);
}

std::unique_ptr<TrajectoryReader> open_h5md(const std::string& path) {
  return std::make_unique<H5mdReader>(path);
}

}  // namespace floc
