#pragma once
// The efficiency log, the first of the sinks: efficiency.tsv, "t E dir_x dir_y dir_z" at the
// log-spaced times (a live source) or at every stored state (a file), written as
// efficiency.tsv.part and renamed only when the job is complete.

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "app/pipeline.h"

namespace floc {

/// efficiency.tsv: "t E dir_x dir_y dir_z", one line per logged time.
class EfficiencyLog {
 public:
  /// Opens DIR/efficiency.tsv.part and writes the header; `resume`: opens the existing one
  /// to go on (see truncate_to). Throws OutputError.
  explicit EfficiencyLog(const std::string& dir, bool resume = false);
  ~EfficiencyLog();
  EfficiencyLog(const EfficiencyLog&) = delete;
  EfficiencyLog& operator=(const EfficiencyLog&) = delete;

  /// Appends (and flushes, so a run can be followed with tail -f) one line.
  void write(double t, const Efficiency& e);
  /// Closes the file; a complete log is renamed to efficiency.tsv, an incomplete one keeps
  /// its ".part". Throws OutputError.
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

/// The sink around EfficiencyLog: log-spaced steps (run.log_per_decade) of a live source.
class EfficiencySink : public Sink {
 public:
  EfficiencySink(const Scene& scene, const std::string& dir, bool resume);
  void start(const SourceInfo& info) override;
  std::int64_t next_step(std::int64_t step) const override;
  void observe(const Snapshot& state) override;
  void finish(JobEnd end) override;
  SinkReport report() const override;
  std::string name() const override { return "efficiency"; }
  std::string save() override;
  void restore(const std::string& saved) override;

 private:
  const Scene& scene_;
  EfficiencyLog log_;
  bool live_ = true;
  bool complete_ = false;
  std::vector<std::int64_t> steps_;
  std::size_t next_ = 0;
};

}  // namespace floc
