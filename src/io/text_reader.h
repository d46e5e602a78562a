#pragma once
// What the text trajectory readers (extended XYZ, LAMMPS dumps) share: the file read line
// by line, the first frame read ahead (the header is known from it), the frame counter and
// the one-line errors that name the file, the frame and the line.

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>

#include "io/text_util.h"
#include "io/trajectory.h"

namespace floc {

class TextTrajectoryReader : public TrajectoryReader {
 public:
  const TrajectoryHeader& header() const override { return header_; }
  bool next(TrajectoryFrame& f) override {
    if (have_first_) {
      f = std::move(first_);
      have_first_ = false;
      return true;
    }
    return read_frame(f);
  }

 protected:
  /// Opens `path`; throws TrajectoryError if it cannot be read.
  explicit TextTrajectoryReader(const std::string& path) : path_(path), in_(path) {
    if (!in_.ok())
      throw TrajectoryError(path + ": cannot open trajectory: " + std::strerror(errno));
    std::error_code ec;
    file_bytes_ = std::filesystem::file_size(path, ec);
  }
  /// Reads the first frame ahead (the derived constructor calls it, once its own members
  /// exist); throws "FILE: frame 0: <none>" if the file holds none.
  void read_first(const char* none) {
    if (!read_frame(first_)) throw TrajectoryError(path_ + ": frame 0: " + none);
    have_first_ = true;
  }
  /// The next frame into `f`; false at the end of the file.
  virtual bool read_frame(TrajectoryFrame& f) = 0;
  [[noreturn]] void fail(const std::string& what) const {
    throw TrajectoryError(path_ + ": frame " + std::to_string(frame_) + " (line " +
                          std::to_string(in_.line()) + "): " + what);
  }

  std::string path_;
  text::LineReader in_;
  TrajectoryHeader header_;
  std::int64_t frame_ = -1;        // the frame being read
  double last_time_ = 0;           // the previous frame's time
  std::uintmax_t file_bytes_ = 0;  // bounds the atom count a frame may claim

 private:
  TrajectoryFrame first_;
  bool have_first_ = false;
};

}  // namespace floc
