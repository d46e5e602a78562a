#include "pipeline/log_sinks.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "analysis/structure.h"
#include "io/checkpoint.h"
#include "pipeline/output.h"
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
  steps_ = StepSchedule(log_steps(dt, total, scene_.run.log_per_decade));
}

std::int64_t LogSink::next_step(std::int64_t step) const {
  return steps_.next(step);
}

void LogSink::observe(const Snapshot& s) {
  if (!info_.live || steps_.take(s.step)) log_.write(line(s));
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

}  // namespace floc
