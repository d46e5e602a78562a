#pragma once
// The logs among the sinks: efficiency.tsv ("t E dir_x dir_y dir_z") and, with
// output.structure, structure.tsv, at the log-spaced times (a live source) or at every stored
// state (a file), written as NAME.part and renamed only when the job is complete.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "pipeline/pipeline.h"

namespace floc {

/// A table written as it grows: DIR/NAME.part, renamed to DIR/NAME when the job is complete.
class TsvLog {
 public:
  /// Opens DIR/NAME.part and writes `header` (a line); `resume`: opens the existing one to go
  /// on (see truncate_to). Throws OutputError.
  TsvLog(const std::string& dir, const std::string& name, const std::string& header,
         bool resume = false);
  ~TsvLog();
  TsvLog(const TsvLog&) = delete;
  TsvLog& operator=(const TsvLog&) = delete;

  /// Appends (and flushes, so a run can be followed with tail -f) one line.
  void write(const std::string& line);
  /// Closes the file; a complete log is renamed to NAME, an incomplete one keeps its ".part".
  /// Throws OutputError.
  void close(bool complete);
  const std::string& path() const { return path_; }
  /// Makes the lines so far durable; returns the file's length.
  long sync();
  /// Cuts the file back to `length` bytes (a checkpoint's) and appends from there.
  void truncate_to(long length);

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
};

/// A sink that writes one line per log-spaced step (run.log_per_decade) of a live source, or
/// per stored state of a file; it goes on from a checkpoint where the log stood then.
class LogSink : public Sink {
 public:
  LogSink(const Scene& scene, const std::string& dir, const std::string& name,
          const std::string& header, bool resume);
  void start(const SourceInfo& info) override;
  std::int64_t next_step(std::int64_t step) const override;
  void observe(const Snapshot& state) override;
  void finish(JobEnd end) override;
  SinkReport report() const override;
  std::string save() override;
  void restore(const std::string& saved) override;

 protected:
  /// The line of one logged state (without the newline).
  virtual std::string line(const Snapshot& state) = 0;
  const Scene& scene_;
  SourceInfo info_;
  bool complete_ = false;

 private:
  TsvLog log_;
  StepSchedule steps_;
};

/// efficiency.tsv: "t E dir_x dir_y dir_z".
class EfficiencySink : public LogSink {
 public:
  EfficiencySink(const Scene& scene, const std::string& dir, bool resume);
  std::string name() const override { return "efficiency"; }

 private:
  std::string line(const Snapshot& state) override;
};

/// output.structure: structure.tsv (the flock's order, shape, spacing and bond order at each
/// logged time, experiment/structure.h) and, at the end, gr.tsv (g(r) of the last state).
class StructureSink : public LogSink {
 public:
  StructureSink(const Scene& scene, const std::string& dir, bool resume);
  std::string name() const override { return "structure"; }
  void observe(const Snapshot& state) override;
  void finish(JobEnd end) override;
  SinkReport report() const override;

 private:
  std::string line(const Snapshot& state) override;
  std::string dir_;
  Vec3Array last_;
  bool have_last_ = false;
};

}  // namespace floc
