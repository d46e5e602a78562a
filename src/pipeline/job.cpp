#include "pipeline/job.h"

#include <omp.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>

#include "analysis/structure.h"
#include "io/checkpoint.h"
#include "pipeline/output.h"
#include "pipeline/progress.h"
#include "pipeline/run_info.h"
#include "pipeline/signals.h"
#include "sim/serialize.h"

namespace floc {

TsvLog::TsvLog(const std::string& dir, const std::string& name, const std::string& header,
               bool resume)
    : path_(dir + "/" + name) {
  file_ = std::fopen((path_ + ".part").c_str(), resume ? "r+" : "w");
  if (!file_) throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
  if (!resume) std::fprintf(file_, "%s\n", header.c_str());
}

long TsvLog::sync() {
  if (std::fflush(file_) != 0)
    throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
  sync_file(fileno(file_), path_ + ".part");
  return std::ftell(file_);
}

void TsvLog::truncate_to(long length) {
  std::fflush(file_);
  if (::ftruncate(fileno(file_), length) != 0 || std::fseek(file_, 0, SEEK_END) != 0)
    throw std::runtime_error("cannot resume " + path_ + ".part: " + std::strerror(errno));
}

TsvLog::~TsvLog() {
  if (file_) std::fclose(file_);
}

void TsvLog::write(const std::string& line) {
  std::fputs(line.c_str(), file_);
  std::fputc('\n', file_);
  if (std::fflush(file_) != 0)
    throw std::runtime_error("cannot write " + path_ + ".part: " + std::strerror(errno));
}

void TsvLog::close(bool complete) {
  if (!file_) return;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  if (complete && std::rename((path_ + ".part").c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
}

LogSink::LogSink(const Scene& scene, const std::string& dir, const std::string& name,
                 const std::string& header, bool resume)
    : scene_(scene), log_(dir, name, header, resume) {}

std::string LogSink::save() {
  ByteWriter w;
  w.put<std::int64_t>(log_.sync());
  return w.take();
}

void LogSink::restore(const std::string& saved) {
  ByteReader r(saved);
  log_.truncate_to(static_cast<long>(r.get<std::int64_t>()));
}

void LogSink::start(const SourceInfo& info) {
  info_ = info;
  if (!info.live) return;
  const double dt = info.dt;
  const auto total = static_cast<std::int64_t>(std::llround(scene_.run.duration / dt));
  steps_ = log_steps(dt, total, scene_.run.log_per_decade);
}

std::int64_t LogSink::next_step(std::int64_t step) const {
  const auto it =
      std::lower_bound(steps_.begin() + static_cast<std::ptrdiff_t>(next_), steps_.end(), step);
  return it == steps_.end() ? kNoStep : *it;
}

void LogSink::observe(const Snapshot& s) {
  if (!info_.live) {
    log_.write(line(s));
    return;
  }
  while (next_ < steps_.size() && steps_[next_] < s.step) ++next_;
  if (next_ < steps_.size() && steps_[next_] == s.step) {
    log_.write(line(s));
    ++next_;
  }
}

void LogSink::finish(JobEnd end) {
  complete_ = end == JobEnd::kComplete;
  log_.close(complete_);  // an incomplete run keeps NAME.part
}

SinkReport LogSink::report() const {
  return {{}, {complete_ ? log_.path() : log_.path() + ".part"}};
}

EfficiencySink::EfficiencySink(const Scene& scene, const std::string& dir, bool resume)
    : LogSink(scene, dir, "efficiency.tsv", "t\tE\tdir_x\tdir_y\tdir_z", resume) {}

std::string EfficiencySink::line(const Snapshot& s) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.10g\t%.17g\t%.17g\t%.17g\t%.17g", s.time, s.efficiency.value,
                s.efficiency.heading[0], s.efficiency.heading[1], s.efficiency.heading[2]);
  return buf;
}

StructureSink::StructureSink(const Scene& scene, const std::string& dir, bool resume)
    : LogSink(scene, dir, "structure.tsv",
              "t\tE\tq_1\tq_2\tq_3\tpolar\tnematic\tradius_1\tradius_2\tradius_3\taxis_angle"
              "\tnn_mean\tnn_std\tq4\tq6",
              resume),
      dir_(dir) {}

std::string StructureSink::line(const Snapshot& s) {
  const StructureSample q = structure_of(*s.position, *s.velocity, scene_.sim.model.box);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%.10g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.6g\t%.9g\t%.9g"
                "\t%.9g\t%.9g",
                s.time, s.efficiency.value, q.q_eigen[0], q.q_eigen[1], q.q_eigen[2], q.polar,
                q.nematic, q.radii[0], q.radii[1], q.radii[2], q.axis_angle, q.nn_mean, q.nn_std,
                q.q4, q.q6);
  return buf;
}

void StructureSink::observe(const Snapshot& s) {
  LogSink::observe(s);
  last_ = *s.position;  // the newest state, for g(r) at the end
  have_last_ = true;
}

void StructureSink::finish(JobEnd end) {
  LogSink::finish(end);
  if (!complete_ || !have_last_) return;
  const double box = scene_.sim.model.box;
  // Shells of 1/50 of the mean spacing, out to half the cube.
  const double spacing = box / std::cbrt(static_cast<double>(last_.x.size()));
  const RadialDistribution g = radial_distribution(last_, box, spacing / 50, box / 2);
  std::string text = "r\tg\n";
  char buf[64];
  for (std::size_t k = 0; k < g.r.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.9g\t%.9g\n", g.r[k], g.g[k]);
    text += buf;
  }
  write_file_atomic(dir_ + "/gr.tsv", text);
}

SinkReport StructureSink::report() const {
  SinkReport r = LogSink::report();
  if (complete_ && have_last_) r.files.push_back(dir_ + "/gr.tsv");
  return r;
}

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

int run_job(const std::string& command, const Scene& scene, Source& source,
            std::vector<std::unique_ptr<Sink>>& sinks, const std::string& dir,
            const JobOptions& options, std::vector<std::pair<std::string, std::string>> fields,
            const JobCheckpoints& checkpoints) {
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };
  std::vector<Sink*> list;
  for (auto& s : sinks) list.push_back(s.get());
  Progress progress(command, options.quiet);
  auto keep_going = [&] {
    if (stop_requested()) return false;
    return std::none_of(list.begin(), list.end(), [](Sink* s) { return s->failed(); });
  };
  double first_progress_time = -1, first_progress_wall = 0;
  auto on_progress = [&](double fraction, double time) {
    std::string detail;
    for (Sink* s : list)
      if (std::string d = s->progress_detail(); !d.empty()) detail += d + ", ";
    char t[64];
    std::snprintf(t, sizeof t, "t = %.6g s", time);
    // The rate in simulated seconds per second of wall clock, since the first report.
    if (first_progress_time < 0) {
      first_progress_time = time;
      first_progress_wall = wall();
    }
    progress.update(fraction, detail + t,
                    (time - first_progress_time) / std::max(wall() - first_progress_wall, 1e-9),
                    "sim s/s");
  };

  // Checkpoints: the job, the source and every sink, in one file written atomically.
  const bool checkpointing = !checkpoints.path.empty() && source.can_checkpoint();
  int checkpoints_written = 0;
  auto write_checkpoint_now = [&](const char* status) {
    CheckpointSections sections;
    ByteWriter job;
    job.put_string(status);
    job.put_string(checkpoints.job);
    sections["job"] = job.take();
    sections["source"] = source.save();
    // A complete job is not resumed (its checkpoint starts other runs): no sink positions.
    if (std::string(status) != "complete")
      for (Sink* s : list) sections["sink:" + s->name()] = s->save();
    // What the sinks wrote (PNG frames, movie and trajectory segments) is on disk before the
    // checkpoint that points into it: a power cut cannot leave it pointing at nothing.
    sync_filesystem(dir);
    write_checkpoint(checkpoints.path, sections);
    ++checkpoints_written;
  };
  auto last_checkpoint = std::chrono::steady_clock::now();
  auto safe_point = [&] {
    if (!checkpointing || checkpoints.minutes <= 0) return;
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last_checkpoint).count() < 60 * checkpoints.minutes)
      return;
    write_checkpoint_now("running");
    last_checkpoint = std::chrono::steady_clock::now();
  };

  JobEnd end = JobEnd::kFailed;
  std::exception_ptr error;
  try {
    for (Sink* s : list) s->start(source.info());
    if (checkpoints.resume) {
      const auto& saved = *checkpoints.resume;
      source.restore(saved.at("source"));
      for (Sink* s : list) {
        const auto it = saved.find("sink:" + s->name());
        if (it == saved.end())
          throw CheckpointError(checkpoints.path + ": no section for the " + s->name() +
                                " output (the checkpoint is of another job)");
        s->restore(it->second);
      }
    }
    end = source.run(list, keep_going, on_progress, safe_point);
    if (end == JobEnd::kInterrupted && !stop_requested()) end = JobEnd::kFailed;  // a sink failed
    // One at a stop signal, to resume from (one at the end follows, once every file is
    // complete: a crash before it resumes from the last periodic one).
    if (checkpointing && end == JobEnd::kInterrupted) write_checkpoint_now("interrupted");
  } catch (...) {
    error = std::current_exception();
    end = JobEnd::kFailed;
  }
  progress.done();
  // Every sink is finished, even after an error, so each closes its files as incomplete.
  for (Sink* s : list) {
    try {
      s->finish(end);
    } catch (...) {
      if (!error) error = std::current_exception();
      if (end == JobEnd::kComplete) end = JobEnd::kFailed;
    }
  }
  if (!error && end == JobEnd::kComplete) {
    try {
      if (checkpointing) write_checkpoint_now("complete");
      for (Sink* s : list) s->commit();
    } catch (...) {
      error = std::current_exception();
      end = JobEnd::kFailed;
    }
  }
  std::string message;
  if (error) {
    try {
      std::rethrow_exception(error);
    } catch (const std::exception& e) {
      message = e.what();
    }
  } else if (end != JobEnd::kComplete) {
    message = source.end_message();
  }

  fields.insert(fields.begin(), {{"command", json_string(command)},
                                 {"status", json_string(status_text(end))},
                                 {"message", json_string(message)},
                                 {"source", json_string(source.info().description)}});
  for (auto& f : source.report()) fields.push_back(std::move(f));
  std::vector<std::string> files;
  for (Sink* s : list) {
    SinkReport r = s->report();
    for (auto& f : r.fields) fields.push_back(std::move(f));
    for (auto& f : r.files) files.push_back(std::move(f));
  }
  if (checkpointing) {
    fields.push_back({"checkpoints_written", std::to_string(checkpoints_written)});
    if (checkpoints_written > 0) files.push_back(checkpoints.path);
  }
  if (checkpoints.resume) fields.push_back({"resumed", "true"});
  fields.push_back({"wall_seconds", json_number(wall())});
  fields.push_back({"peak_rss_mib", json_number(peak_rss_mib())});
  try {
    write_file_atomic(dir + "/run.json", run_json(scene, fields));
  } catch (...) {
    // The directory is gone or unwritable: the first failure is the one to report.
    if (!error) throw;
  }
  if (error) std::rethrow_exception(error);  // the caller prints it and picks the exit code

  if (end != JobEnd::kComplete) {
    std::cerr << "floc " << command << ": " << message << "; partial results in " << dir << "\n";
    return end == JobEnd::kInterrupted ? kExitInterrupted : kExitNonFinite;
  }
  if (!options.quiet)
    std::cerr << "floc " << command << ": " << source.summary() << ", " << format_duration(wall())
              << "\n";
  for (const std::string& f : files) std::cout << f << "\n";
  std::cout << dir << "/run.json\n";
  return kExitOk;
}

}  // namespace floc
