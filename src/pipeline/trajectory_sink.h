#pragma once
// The trajectory writer sink: output.trajectory (H5MD .h5 or extended XYZ .xyz) at
// output.trajectory_every: a period of simulated time, or "render", the very states this
// scene's frames, trails and plot are made of (so `floc render --from` re-renders the movie
// frame for frame). The file is formatted and written on a thread of its own, behind a
// bounded queue, so the simulation only copies the state.

#include <memory>
#include <string>

#include "pipeline/pipeline.h"

namespace floc {

class TrajectorySink : public Sink {
 public:
  /// Opens DIR/output.trajectory (as a ".part" file until the job is complete). `resume`:
  /// the position a checkpoint saved, to go on from it.
  TrajectorySink(const Scene& scene, const std::string& dir, const SourceInfo& source,
                 const std::string* resume = nullptr);
  ~TrajectorySink() override;

  void start(const SourceInfo& info) override;
  std::int64_t next_step(std::int64_t step) const override;
  void observe(const Snapshot& state) override;
  void finish(JobEnd end) override;
  SinkReport report() const override;
  bool failed() const override;
  std::string name() const override { return "trajectory"; }
  std::string save() override;
  void commit() override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
