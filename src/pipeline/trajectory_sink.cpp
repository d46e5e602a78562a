#include "pipeline/trajectory_sink.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <mutex>
#include <thread>

#include "io/trajectory.h"
#include "pipeline/bounded_queue.h"
#include "pipeline/frame_sink.h"
#include "pipeline/run_info.h"
#include "sim/serialize.h"

namespace floc {

struct TrajectorySink::Impl {
  const Scene& scene;
  std::string path;
  std::unique_ptr<TrajectoryWriter> writer;
  bool live = true;
  double dt = 0;
  StepSchedule steps;    // live: the steps to write
  StepSchedule logs;     // live: the efficiency series
  double next_time = 0;  // file sources with a period
  struct Item {
    int kind;  // kState, kEfficiency (a point of the efficiency series) or kCheckpoint
    std::int64_t step;
    double time;
    Vec3Array position, velocity;
    Efficiency efficiency;
    // kCheckpoint: the writer's position (shared: save() may stop waiting when the writer fails)
    std::shared_ptr<std::promise<std::string>> token;
  };
  static constexpr int kState = 0, kEfficiency = 1, kCheckpoint = 2;
  // Items go over in batches (one wake-up of the writer per kBatch states), and batches
  // come back to be reused, so the simulation thread neither allocates nor wakes it often.
  using Batch = std::vector<Item>;
  static constexpr std::size_t kBatch = 32;
  BoundedQueue<Batch> queue{4};
  Batch filling;
  std::size_t filled = 0;  // items of `filling` in use (the rest are kept for their storage)
  std::mutex spare_mutex;
  std::vector<Batch> spare;
  std::thread thread;
  std::mutex error_mutex;
  std::exception_ptr error;
  std::atomic<bool> failed{false};
  long written = 0;
  bool complete = false;

  Impl(const Scene& s) : scene(s) {}

  Item& next_item() {
    if (filled == filling.size()) filling.emplace_back();
    return filling[filled++];
  }
  // Hands the filled items to the writer thread; false if it has stopped.
  bool send() {
    if (filled == 0) return true;
    filling.resize(filled);
    Batch full;
    {
      std::lock_guard lock(spare_mutex);
      if (!spare.empty()) {
        full = std::move(spare.back());
        spare.pop_back();
      }
    }
    std::swap(full, filling);
    filled = 0;
    return queue.push(std::move(full));
  }
  void add_state(const Snapshot& s) {
    Item& it = next_item();
    it.kind = kState;
    it.step = s.step;
    it.time = s.time;
    it.position.x.assign(s.position->x.begin(), s.position->x.end());
    it.position.y.assign(s.position->y.begin(), s.position->y.end());
    it.position.z.assign(s.position->z.begin(), s.position->z.end());
    it.velocity.x.assign(s.velocity->x.begin(), s.velocity->x.end());
    it.velocity.y.assign(s.velocity->y.begin(), s.velocity->y.end());
    it.velocity.z.assign(s.velocity->z.begin(), s.velocity->z.end());
    it.efficiency = s.efficiency;
    if (filled >= kBatch) send();
  }
  void add_efficiency(const Snapshot& s) {
    Item& it = next_item();
    it.kind = kEfficiency;
    it.step = s.step;
    it.time = s.time;
    it.efficiency = s.efficiency;
  }

  void loop() {
    try {
      while (auto batch = queue.pop()) {
        for (Item& item : *batch) write(item);
        std::lock_guard lock(spare_mutex);
        spare.push_back(std::move(*batch));
      }
    } catch (...) {
      std::lock_guard lock(error_mutex);
      error = std::current_exception();
      failed = true;
      queue.close();
    }
  }

  void write(Item& item) {
    if (item.kind == kState) {
      writer->write(item.step, item.time, item.position, item.velocity, item.efficiency.value);
      ++written;
    } else if (item.kind == kEfficiency) {
      writer->write_efficiency(item.step, item.time, item.efficiency.value,
                               item.efficiency.heading.data());
    } else {  // kCheckpoint: every item before it is written
      try {
        ByteWriter w;
        w.put<std::int64_t>(written);
        w.put_string(writer->checkpoint());
        item.token->set_value(w.take());
      } catch (...) {
        item.token->set_exception(std::current_exception());
        throw;
      }
    }
  }
};

TrajectorySink::TrajectorySink(const Scene& scene, const std::string& dir, const SourceInfo& source,
                               const std::string* resume)
    : impl_(std::make_unique<Impl>(scene)) {
  Impl& m = *impl_;
  m.path = dir + "/" + scene.output.trajectory;
  TrajectoryMeta meta;
  meta.agents = source.agents;
  meta.box = source.box;
  meta.dt = source.dt;
  meta.speed = source.speed;
  meta.scene_toml = resolved_toml(scene);
  meta.compress = scene.output.trajectory_compression;
  meta.creator_version = std::string(floc_version()) + " (" + floc_git_revision() + ")";
  if (resume) {
    ByteReader r(*resume);
    m.written = static_cast<long>(r.get<std::int64_t>());
    const std::string token = r.get_string();
    m.writer = open_trajectory_writer(m.path, meta, &token);
  } else {
    m.writer = open_trajectory_writer(m.path, meta);
  }
  m.thread = std::thread([&m] { m.loop(); });
}

TrajectorySink::~TrajectorySink() {
  impl_->queue.close();
  if (impl_->thread.joinable()) impl_->thread.join();
}

void TrajectorySink::start(const SourceInfo& info) {
  Impl& m = *impl_;
  m.live = info.live;
  m.dt = info.dt;
  const double every = m.scene.output.trajectory_every;
  if (!m.live) return;
  const auto total = static_cast<std::int64_t>(std::llround(m.scene.run.duration / m.dt));
  if (every > 0) {
    const auto period = std::max<std::int64_t>(1, std::llround(every / m.dt));
    std::vector<std::int64_t> steps;
    for (std::int64_t s = 0; s <= total; s += period) steps.push_back(s);
    steps.push_back(total);
    m.steps = StepSchedule(std::move(steps));
  } else {
    m.steps = StepSchedule(render_steps(m.scene, m.dt));
  }
  m.logs = StepSchedule(log_steps(m.dt, total, m.scene.run.log_per_decade));
}

std::int64_t TrajectorySink::next_step(std::int64_t step) const {
  return std::min(impl_->steps.next(step), impl_->logs.next(step));
}

void TrajectorySink::observe(const Snapshot& s) {
  Impl& m = *impl_;
  bool write = false;
  if (m.live) {
    write = m.steps.take(s.step);
    if (m.logs.take(s.step)) m.add_efficiency(s);
  } else {
    const double every = m.scene.output.trajectory_every;
    if (every <= 0 || s.time >= m.next_time) {
      write = true;
      if (every > 0) m.next_time = (std::floor(s.time / every) + 1) * every;
    }
  }
  if (write) m.add_state(s);
}

void TrajectorySink::finish(JobEnd end) {
  Impl& m = *impl_;
  m.send();
  m.queue.close();
  if (m.thread.joinable()) m.thread.join();
  {
    std::lock_guard lock(m.error_mutex);
    if (m.error) std::rethrow_exception(m.error);
  }
  m.complete = end == JobEnd::kComplete;
  // An incomplete trajectory stays "<file>.part": readable, but not taken for a whole run.
  if (m.complete)
    m.writer->close(m.path);
  else
    m.writer->close_incomplete();
}

SinkReport TrajectorySink::report() const {
  const Impl& m = *impl_;
  return {{{"trajectory_states", static_cast<std::int64_t>(m.written)}},
          {m.complete ? m.path : m.path + ".part"}};
}

std::string TrajectorySink::save() {
  // Through the queue, so the writer thread has written every state before it.
  auto token = std::make_shared<std::promise<std::string>>();
  std::future<std::string> done = token->get_future();
  Impl::Item& item = impl_->next_item();
  item.kind = Impl::kCheckpoint;
  item.token = token;
  if (!impl_->send()) {
    std::lock_guard lock(impl_->error_mutex);
    if (impl_->error) std::rethrow_exception(impl_->error);
    throw std::runtime_error("trajectory writer stopped");
  }
  // The writer fulfils it after every earlier item, or fails and never does.
  while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready) {
    if (impl_->failed) {
      std::lock_guard lock(impl_->error_mutex);
      std::rethrow_exception(impl_->error);
    }
  }
  return done.get();
}

void TrajectorySink::commit() {
  impl_->writer->discard_segments();
}

bool TrajectorySink::failed() const {
  return impl_->failed;
}

}  // namespace floc
