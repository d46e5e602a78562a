// The job: one source into its sinks and parts, with progress, stop signals, checkpoints and
// run.json (pipeline.h, run_job).

#include <omp.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

#include "io/checkpoint.h"
#include "pipeline/output.h"
#include "pipeline/pipeline.h"
#include "pipeline/progress.h"
#include "pipeline/run_info.h"
#include "pipeline/signals.h"
#include "sim/serialize.h"

namespace floc {

std::string output_dir(const Scene& scene, const JobOptions& options) {
  return options.out_dir.empty() ? "out/" + scene.name : options.out_dir;
}

int apply_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
  return omp_get_max_threads();
}

namespace {

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

const char* status_text(JobEnd end) {
  switch (end) {
    case JobEnd::kComplete:
      return "complete";
    case JobEnd::kInterrupted:
      return "interrupted";
    case JobEnd::kNonFinite:
      return "non-finite state";
    case JobEnd::kFailed:
      break;
  }
  return "failed";
}

}  // namespace

std::string job_checkpoint_section(const std::string& status, const std::string& job) {
  ByteWriter w;
  w.put_string(status);
  w.put_string(job);
  return w.take();
}

std::pair<std::string, std::string> read_job_checkpoint_section(const std::string& bytes) {
  ByteReader r(bytes);
  std::string status = r.get_string();
  std::string job = r.get_string();
  return {std::move(status), std::move(job)};
}

namespace {

std::string message_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    return e.what();
  } catch (...) {
    return "unknown error";
  }
}

using Clock = std::chrono::steady_clock;

class Job {
 public:
  Job(const std::string& command, Source& source, JobOutputs& outputs, const std::string& dir,
      const JobOptions& options, const JobCheckpoints& checkpoints)
      : command_(command),
        source_(source),
        dir_(dir),
        checkpoints_(checkpoints),
        checkpointing_(!checkpoints.path.empty() && source.can_checkpoint()),
        quiet_(options.quiet),
        progress_(command, options.quiet) {
    for (auto& s : outputs.sinks) {
      sinks_.push_back(s.get());
      parts_.push_back(s.get());
    }
    // After the sinks: finished once every sink has handed on what it had.
    for (auto& p : outputs.parts) parts_.push_back(p.get());
  }

  /// Starts the parts, goes on from the checkpoint being resumed, runs the source. Returns
  /// how it ended; an exception from any part is kept in error().
  JobEnd run();
  /// Finishes every part (even after an error, so each closes its files as incomplete), then
  /// for a complete job takes the last checkpoint and commits.
  JobEnd finish(JobEnd end);
  /// run.json's fields after the caller's, and the files written.
  void add_report(JobEnd end, RunFields& fields, std::vector<std::string>& files) const;
  const std::exception_ptr& error() const { return error_; }
  std::string message(JobEnd end) const {
    return error_ ? message_of(error_) : end != JobEnd::kComplete ? source_.end_message() : "";
  }
  double wall() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }
  /// Whether the job takes checkpoints (an interrupted one can then be resumed).
  bool checkpointed() const { return checkpointing_; }

 private:
  bool keep_going() const {
    if (stop_requested()) return false;
    return std::none_of(parts_.begin(), parts_.end(), [](JobPart* p) { return p->failed(); });
  }
  void on_progress(double fraction, double time);
  void safe_point();
  void write_checkpoint_now(const char* status);

  const std::string command_;
  Source& source_;
  const std::string dir_;
  const JobCheckpoints& checkpoints_;
  const bool checkpointing_;
  const bool quiet_;
  std::vector<Sink*> sinks_;
  std::vector<JobPart*> parts_;  // the sinks, then the other parts
  Progress progress_;
  Clock::time_point start_ = Clock::now();
  Clock::time_point last_checkpoint_ = Clock::now();
  int checkpoints_written_ = 0;
  double first_progress_time_ = -1, first_progress_wall_ = 0;
  std::exception_ptr error_;
};

void Job::on_progress(double fraction, double time) {
  std::string detail;
  for (JobPart* p : parts_)
    if (std::string d = p->progress_detail(); !d.empty()) detail += d + ", ";
  char t[64];
  std::snprintf(t, sizeof t, "t = %.6g s", time);
  // The rate in simulated seconds per second of wall clock, since the first report.
  if (first_progress_time_ < 0) {
    first_progress_time_ = time;
    first_progress_wall_ = wall();
  }
  progress_.update(fraction, detail + t,
                   (time - first_progress_time_) / std::max(wall() - first_progress_wall_, 1e-9),
                   "sim s/s");
}

// Checkpoints: the job, the source and every part, in one file written atomically.
void Job::write_checkpoint_now(const char* status) {
  CheckpointSections sections;
  sections["job"] = job_checkpoint_section(status, checkpoints_.job);
  sections["source"] = source_.save();
  // A complete job is not resumed (its checkpoint starts other runs): no part positions.
  if (std::string(status) != "complete")
    for (JobPart* p : parts_) sections["sink:" + p->name()] = p->save();
  // What the parts wrote (PNG frames, movie and trajectory segments) is on disk before the
  // checkpoint that points into it: a power cut cannot leave it pointing at nothing.
  sync_filesystem(dir_);
  write_checkpoint(checkpoints_.path, sections);
  ++checkpoints_written_;
}

void Job::safe_point() {
  if (!checkpointing_ || checkpoints_.minutes <= 0) return;
  if (std::chrono::duration<double>(Clock::now() - last_checkpoint_).count() <
      60 * checkpoints_.minutes)
    return;
  write_checkpoint_now("running");
  last_checkpoint_ = Clock::now();
}

JobEnd Job::run() {
  try {
    for (Sink* s : sinks_) s->start(source_.info());
    if (checkpoints_.resume) {
      const auto& saved = *checkpoints_.resume;
      source_.restore(saved.at("source"));
      for (JobPart* p : parts_) {
        const auto it = saved.find("sink:" + p->name());
        if (it == saved.end())
          throw CheckpointError(checkpoints_.path + ": no section for the " + p->name() +
                                " output (the checkpoint is of another job)");
        p->restore(it->second);
      }
      if (!quiet_) {  // where it picks up
        std::string where = source_.summary();
        for (JobPart* p : parts_)
          if (std::string d = p->progress_detail(); !d.empty()) where += ", " + d;
        std::cerr << "floc " << command_ << ": resuming " << dir_ << " from " << where << "\n";
      }
    }
    JobEnd end = source_.run(
        sinks_, [this] { return keep_going(); },
        [this](double fraction, double time) { on_progress(fraction, time); },
        [this] { safe_point(); });
    if (end == JobEnd::kInterrupted && !stop_requested()) end = JobEnd::kFailed;  // a part failed
    // One at a stop signal, to resume from (one at the end follows, once every file is
    // complete: a crash before it resumes from the last periodic one).
    if (checkpointing_ && end == JobEnd::kInterrupted) write_checkpoint_now("interrupted");
    return end;
  } catch (...) {
    error_ = std::current_exception();
    return JobEnd::kFailed;
  }
}

JobEnd Job::finish(JobEnd end) {
  progress_.done();
  for (JobPart* p : parts_) {
    try {
      p->finish(end);
    } catch (...) {
      if (!error_) error_ = std::current_exception();
      if (end == JobEnd::kComplete) end = JobEnd::kFailed;
    }
  }
  if (error_ || end != JobEnd::kComplete) return end;
  try {
    if (checkpointing_) write_checkpoint_now("complete");
    for (JobPart* p : parts_) p->commit();
  } catch (...) {
    error_ = std::current_exception();
    end = JobEnd::kFailed;
  }
  return end;
}

void Job::add_report(JobEnd end, RunFields& fields, std::vector<std::string>& files) const {
  fields.insert(fields.begin(), {{"command", command_},
                                 {"status", std::string(status_text(end))},
                                 {"message", message(end)},
                                 {"source", source_.info().description}});
  for (auto& f : source_.report()) fields.push_back(std::move(f));
  for (JobPart* p : parts_) {
    SinkReport r = p->report();
    for (auto& f : r.fields) fields.push_back(std::move(f));
    for (auto& f : r.files) files.push_back(std::move(f));
  }
  if (checkpointing_) {
    fields.push_back({"checkpoints_written", std::int64_t{checkpoints_written_}});
    if (checkpoints_written_ > 0) files.push_back(checkpoints_.path);
  }
  if (checkpoints_.resume) fields.push_back({"resumed", true});
  fields.push_back({"wall_seconds", wall()});
  fields.push_back({"peak_rss_mib", peak_rss_mib()});
}

}  // namespace

int run_job(const std::string& command, const Scene& scene, Source& source, JobOutputs& outputs,
            const std::string& dir, const JobOptions& options, RunFields fields,
            const JobCheckpoints& checkpoints) {
  Job job(command, source, outputs, dir, options, checkpoints);
  const JobEnd end = job.finish(job.run());
  std::vector<std::string> files;
  job.add_report(end, fields, files);
  try {
    write_file_atomic(dir + "/run.json", run_json(scene, fields));
  } catch (...) {
    // The directory is gone or unwritable: the first failure is the one to report.
    if (!job.error()) throw;
  }
  if (job.error()) std::rethrow_exception(job.error());  // the caller prints it, picks the code

  if (end != JobEnd::kComplete) {
    std::cerr << "floc " << command << ": " << job.message(end) << "; partial results in " << dir;
    if (end == JobEnd::kInterrupted && job.checkpointed())
      std::cerr << "; go on with: floc " << command << " --resume " << dir;
    std::cerr << "\n";
    return end == JobEnd::kInterrupted ? kExitInterrupted : kExitNonFinite;
  }
  if (!options.quiet)
    std::cerr << "floc " << command << ": " << source.summary() << ", "
              << format_duration(job.wall()) << "\n";
  for (const std::string& f : files) std::cout << f << "\n";
  std::cout << dir << "/run.json\n";
  return kExitOk;
}

}  // namespace floc
