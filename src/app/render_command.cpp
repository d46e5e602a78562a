#include "app/render_command.h"

#include <sys/resource.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include "app/bounded_queue.h"
#include "app/frame_source.h"
#include "app/job.h"
#include "app/output.h"
#include "app/progress.h"
#include "app/run_info.h"
#include "app/signals.h"
#include "record/mp4_encoder.h"
#include "record/png_writer.h"
#include "render/egl_context.h"
#include "render/renderer.h"

namespace floc {

namespace {

using Pixels = std::vector<std::uint8_t>;

// Reuses frame buffers between the render and encode threads, so a long movie allocates
// only a handful of them.
class BufferPool {
 public:
  Pixels take() {
    std::lock_guard lock(mutex_);
    if (free_.empty()) return {};
    Pixels p = std::move(free_.back());
    free_.pop_back();
    return p;
  }
  void give(Pixels p) {
    std::lock_guard lock(mutex_);
    free_.push_back(std::move(p));
  }

 private:
  std::mutex mutex_;
  std::vector<Pixels> free_;
};

// Remembers the first exception of any pipeline thread.
class FirstError {
 public:
  void set(std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e;
  }
  bool any() {
    std::lock_guard lock(mutex_);
    return error_ != nullptr;
  }
  void rethrow() {
    std::lock_guard lock(mutex_);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
};

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

// The first and last frame side by side, as in Fig. 2's bottom row.
void write_still(const std::string& path, const Pixels& left, const Pixels& right, int width,
                 int height) {
  Pixels both(static_cast<std::size_t>(width) * 2 * static_cast<std::size_t>(height) * 4);
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
    std::memcpy(both.data() + y * 2 * row, left.data() + y * row, row);
    std::memcpy(both.data() + y * 2 * row + row, right.data() + y * row, row);
  }
  write_png(path, width * 2, height, both.data(), false);
}

}  // namespace

int render_command(const Scene& scene_in, const RenderOptions& options) {
  const JobOptions& job = options.job;
  Scene scene = scene_in;
  RenderSettings& settings = scene.render;
  if (settings.overlay.plot_t_max <= 0) settings.overlay.plot_t_max = scene.run.duration;
  const int threads = apply_threads(job.threads);
  install_stop_handlers();
  set_ffmpeg_log_verbose(false);  // libx264's statistics are noise on a terminal
  const auto wall_start = std::chrono::steady_clock::now();
  auto wall = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  };

  // Everything that can fail on bad input or a missing GL happens before any file exists.
  Simulation sim(scene.sim);
  EglContext context(options.egl_device);
  settings.samples = scene.frames.msaa > 0 ? scene.frames.msaa : context.software() ? 1 : 4;
  Renderer renderer(context, settings.width, settings.height, settings.samples);
  if (!job.quiet)
    std::cerr << "floc render: " << context.renderer() << " (" << context.platform() << ", GL "
              << context.gl_version() << ")\n";
  const std::string dir = output_dir(scene, job);
  prepare_output_dir(dir, job.force);
  const OutputSettings& out = scene.output;
  if (out.png) std::filesystem::create_directories(dir + "/frames");
  std::optional<Mp4Encoder> encoder;
  if (!out.movie.empty()) {
    Mp4Settings ms;
    ms.width = settings.width;
    ms.height = settings.height;
    ms.fps = scene.frames.fps;
    ms.crf = out.crf;
    ms.preset = out.preset;
    ms.codec = out.codec;
    encoder.emplace(dir + "/" + out.movie, ms);
  }

  std::int64_t eq_steps = 0;
  StepStatus status = equilibrate_with_progress(sim, job.quiet, eq_steps);
  EfficiencyLog tsv(dir);

  FrameSource source(sim, scene, tsv);
  const int total_frames = source.frame_count();
  BoundedQueue<FrameData> frames(3);
  BoundedQueue<Pixels> pixels(3);
  BufferPool pool;
  FirstError error;
  std::atomic<bool> stop{false};
  const double render_start = wall();

  // Simulation thread: steps and samples, hands out FrameData (waits when rendering lags).
  std::thread sim_thread([&] {
    try {
      apply_threads(job.threads);  // OpenMP's thread count is per thread
      FrameData frame;
      while (!stop && !stop_requested() && source.next(frame)) {
        if (!frames.push(std::move(frame))) break;
        frame = FrameData{};
      }
      if (!stop && !stop_requested() && source.status().ok)
        source.finish([&] { return !stop && !stop_requested(); });
    } catch (...) {
      error.set(std::current_exception());
      stop = true;
      pixels.close();
    }
    frames.close();
  });

  // Encode thread: pixels -> MP4 and PNG files.
  Pixels first, last;
  int encoded = 0;
  const int width = settings.width, height = settings.height;
  std::thread encode_thread([&] {
    try {
      while (auto p = pixels.pop()) {
        if (encoder) encoder->add_frame_rgba(p->data(), width * 4, false);
        if (out.png)
          write_png(dir + "/frames/" + png_frame_name(encoded), width, height, p->data(), false);
        if (out.still) {
          if (encoded == 0) first = *p;
          last.swap(*p);  // keeps the newest frame without copying it; the older one is reused
        }
        ++encoded;
        pool.give(std::move(*p));
      }
    } catch (...) {
      error.set(std::current_exception());
      stop = true;
      frames.close();
      pixels.close();
    }
  });

  // Render (this thread owns the GL context): FrameData -> pixels, reading frame k-1 back
  // while frame k is drawn.
  Progress progress("render", job.quiet);
  int rendered = 0;
  auto hand_over = [&] {
    Pixels p = pool.take();
    renderer.read_pixels(p);
    pixels.push(std::move(p));
  };
  try {
    while (auto frame = frames.pop()) {
      if (renderer.pending() >= Renderer::kReadbackRing - 1) hand_over();
      renderer.render(*frame, settings, static_cast<double>(rendered) / scene.frames.fps);
      ++rendered;
      const double elapsed = wall() - render_start;
      // Simulated time, not frames, measures progress: late log-spaced frames cost more.
      progress.update(frame->time / std::max(scene.run.duration, 1e-300),
                      "frame " + std::to_string(rendered) + "/" + std::to_string(total_frames) +
                          ", t = " + std::to_string(frame->time) + " s",
                      rendered / std::max(elapsed, 1e-9), "frames/s");
    }
    while (renderer.pending() > 0) hand_over();
  } catch (...) {
    error.set(std::current_exception());
    stop = true;
    frames.close();
  }
  pixels.close();
  sim_thread.join();
  encode_thread.join();
  progress.done();
  error.rethrow();  // the encoder's destructor removes the unfinished movie

  status = source.status();
  const bool complete = status.ok && !stop_requested() && encoded == total_frames;
  if (complete) {
    if (encoder) encoder->finish();
    if (out.still && encoded > 0) write_still(dir + "/still.png", first, last, width, height);
  } else {
    encoder.reset();  // removes the .part movie: nothing half-written looks complete
    if (!status.stopped && status.ok) {
      status.ok = false;
      status.stopped = true;
      status.time = sim.time();
      status.step = sim.step();
    }
  }
  tsv.close(complete);  // an incomplete run keeps efficiency.tsv.part
  const double seconds = wall() - render_start;
  write_file_atomic(
      dir + "/run.json",
      run_json(scene, {{"command", json_string("render")},
                       {"status", json_string(complete         ? "complete"
                                              : status.stopped ? "interrupted"
                                                               : "non-finite state")},
                       {"message", json_string(complete ? "" : status.message())},
                       {"threads", std::to_string(threads)},
                       {"gl_vendor", json_string(context.vendor())},
                       {"gl_renderer", json_string(context.renderer())},
                       {"gl_version", json_string(context.gl_version())},
                       {"egl_platform", json_string(context.platform())},
                       {"msaa_samples", std::to_string(renderer.samples())},
                       {"encoder", json_string(encoder ? encoder->encoder_name() : "")},
                       {"frames", std::to_string(encoded)},
                       {"frames_per_second", json_number(encoded / std::max(seconds, 1e-9))},
                       {"equilibration_steps", std::to_string(eq_steps)},
                       {"steps", std::to_string(sim.step())},
                       {"simulated_time", json_number(sim.time())},
                       {"final_efficiency", json_number(sim.efficiency().value)},
                       {"wall_seconds", json_number(wall())},
                       {"peak_rss_mib", json_number(peak_rss_mib())}}));
  if (!complete) {
    std::cerr << "floc render: " << status.message() << "; partial results in " << dir << "\n";
    return status.stopped ? kExitInterrupted : kExitNonFinite;
  }
  if (!job.quiet)
    std::cerr << "floc render: " << encoded << " frames in " << format_duration(seconds) << " ("
              << encoded / std::max(seconds, 1e-9) << " frames/s), t = " << sim.time()
              << " s, E = " << sim.efficiency().value << "\n";
  if (encoder) std::cout << dir << "/" << out.movie << "\n";
  if (out.png) std::cout << dir << "/frames/\n";
  if (out.still) std::cout << dir << "/still.png\n";
  std::cout << dir << "/efficiency.tsv\n" << dir << "/run.json\n";
  return kExitOk;
}

}  // namespace floc
