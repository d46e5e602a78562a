#include "pipeline/recorder.h"

#include <array>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <future>
#include <mutex>
#include <optional>
#include <thread>
#include <variant>

#include "io/checkpoint.h"
#include "pipeline/bounded_queue.h"
#include "pipeline/run_info.h"
#include "record/mp4_encoder.h"
#include "record/png_writer.h"
#include "render/egl_context.h"
#include "render/gl_instances.h"
#include "render/overlay.h"
#include "render/renderer.h"
#include "render/theme.h"
#include "sim/serialize.h"

namespace floc {

namespace {

using Pixels = std::vector<std::uint8_t>;

// A checkpoint travelling down the stages behind the frames before it: the render stage
// passes it on once those frames are read back, the encode stage takes it once they are in
// the movie and the PNG files.
struct CheckpointMark {};
struct FrameToDraw {
  FrameData frame;
  RenderSettings settings;
};
using FrameMessage = std::variant<FrameToDraw, CheckpointMark>;
using PixelMessage = std::variant<Pixels, CheckpointMark>;

// Reuses frame buffers between the stages, so a long movie allocates only a handful.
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

// Remembers the first exception of any stage.
class FirstError {
 public:
  void set(std::exception_ptr e) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = e;
    any_ = true;
  }
  bool any() const { return any_; }
  std::exception_ptr get() {
    std::lock_guard lock(mutex_);
    return error_;
  }

 private:
  std::mutex mutex_;
  std::exception_ptr error_;
  std::atomic<bool> any_{false};
};

// The first and last frame side by side, as in Fig. 2's bottom row: with output.still_gap
// pixels of background between them, and with output.still_letters "(a)" and "(b)" in a
// strip of background above each, as a figure in a paper has them.
void write_still(const std::string& path, const Pixels& left, const Pixels& right, int width,
                 int height, const Scene& scene) {
  const int gap = scene.output.still_gap;
  const bool letters = scene.output.still_letters;
  const FrameColors colors = frame_colors(scene.render);
  const float font_px = std::round(1.25f * overlay_font_size(scene.render));
  const int strip = letters ? static_cast<int>(std::ceil(1.7f * font_px)) : 0;
  const int w = 2 * width + gap, h = height + strip;
  Pixels both(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 4);
  std::array<std::uint8_t, 4> fill{};
  for (std::size_t c = 0; c < 3; ++c)
    fill[c] = static_cast<std::uint8_t>(std::lround(255 * srgb_encode(colors.background[c])));
  fill[3] = 255;
  for (std::size_t p = 0; p < both.size(); p += 4) std::memcpy(&both[p], fill.data(), 4);
  const std::size_t row = static_cast<std::size_t>(width) * 4;
  const std::size_t out_row = static_cast<std::size_t>(w) * 4;
  for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y) {
    std::uint8_t* to = both.data() + (y + static_cast<std::size_t>(strip)) * out_row;
    std::memcpy(to, left.data() + y * row, row);
    std::memcpy(to + row + static_cast<std::size_t>(gap) * 4, right.data() + y * row, row);
  }
  if (letters) {
    const Font font(overlay_font_path(), font_px);
    const float margin = 0.022f * static_cast<float>(height);
    const float baseline = std::round(0.5f * (static_cast<float>(strip) + font.ascent()));
    const Rgb ink{colors.text[0], colors.text[1], colors.text[2]};
    draw_text_rgba(both, w, h, font, "(a)", margin, baseline, ink);
    draw_text_rgba(both, w, h, font, "(b)", static_cast<float>(width + gap) + margin, baseline,
                   ink);
  }
  write_png(path, w, h, both.data(), false);
}

std::string partial_name(const std::string& movie) {
  const std::string stem = movie.substr(0, movie.size() - 4);  // output.movie ends in .mp4
  return stem + ".partial.mp4";
}

}  // namespace

struct Recorder::Impl {
  const Scene& scene;
  bool quiet;
  std::string dir;
  int width, height;

  // Render stage, then the encode stage; a checkpoint follows the frames before it.
  BoundedQueue<FrameMessage> frames{3};
  BoundedQueue<PixelMessage> pixels{3};
  BufferPool pool;
  FirstError error;
  std::thread render_thread;
  std::string gl_vendor, gl_renderer, gl_version, egl_platform;
  int samples = 1;
  int rendered = 0;
  std::atomic<int> handed_in{0};

  // Encode stage. The movie is written in segments when checkpoints are taken: each
  // checkpoint closes one (<movie>.seg<K>) and starts the next; the end joins them.
  std::optional<Mp4Encoder> encoder;
  std::thread encode_thread;
  int encoded = 0;
  int segments = 0;
  Pixels first, last;
  // Set by save() before its marker goes in, taken by the encode stage at the marker; shared
  // so that save() can stop waiting when a stage failed while a stage may still hold it.
  std::shared_ptr<std::promise<std::string>> checkpoint_token;
  std::mutex token_mutex;
  // PNG stage: frames go to a pool of writers; `png_jobs` bounds the frames in flight.
  struct PngJob {
    int index;
    Pixels rgba;
  };
  BoundedQueue<PngJob> png_jobs{4};
  std::vector<std::thread> png_threads;
  std::atomic<int> pngs_written{0};
  std::mutex png_mutex;
  std::condition_variable png_done;

  std::string snapshot;    // open_snapshot(): the PNG every frame is written to
  std::string movie_file;  // what finish() left, for the report
  std::string encoder_name;
  bool finished = false;
  bool complete = false;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  int frames_at_start = 0;
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  Impl(const Scene& s, bool q)
      : scene(s), quiet(q), width(s.render.width), height(s.render.height) {}

  std::string movie_path() const { return dir + "/" + scene.output.movie; }
  std::string segment(int k) const { return movie_path() + ".seg" + std::to_string(k); }
  std::vector<std::string> segment_list(int count) const {
    std::vector<std::string> v;
    for (int k = 0; k < count; ++k) v.push_back(segment(k));
    return v;
  }

  Mp4Settings movie_settings() const {
    Mp4Settings ms;
    ms.width = width;
    ms.height = height;
    ms.fps = scene.frames.fps;
    ms.crf = scene.output.crf;
    ms.preset = scene.output.preset;
    ms.codec = scene.output.codec;
    return ms;
  }

  void render_loop(const std::string& device, std::promise<void>& ready) {
    std::optional<EglContext> context;
    std::optional<Renderer> renderer;
    try {
      context.emplace(device);
      samples = scene.frames.msaa > 0 ? scene.frames.msaa : context->software() ? 1 : 4;
      renderer.emplace(*context, width, height, samples);
      samples = renderer->samples();
      gl_vendor = context->vendor();
      gl_renderer = context->renderer();
      gl_version = context->gl_version();
      egl_platform = context->platform();
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    // Frame k-1 is read back while frame k is drawn.
    auto hand_over = [&] {
      Pixels p = pool.take();
      renderer->read_pixels(p);
      pixels.push(std::move(p));
    };
    try {
      while (auto message = frames.pop()) {
        if (std::holds_alternative<CheckpointMark>(*message)) {
          while (renderer->pending() > 0) hand_over();  // every frame before it goes on now
          pixels.push(CheckpointMark{});
          continue;
        }
        FrameToDraw& draw = std::get<FrameToDraw>(*message);
        if (renderer->pending() >= Renderer::kReadbackRing - 1) hand_over();
        draw.settings.samples = samples;
        renderer->render(draw.frame, draw.settings,
                         static_cast<double>(rendered) / scene.frames.fps);
        ++rendered;
      }
      while (renderer->pending() > 0) hand_over();
    } catch (...) {
      fail_stage(std::current_exception());
      frames.close();
    }
    pixels.close();
    renderer.reset();  // GL objects go on the context's thread
    context.reset();
  }

  void wait_for_pngs() {
    std::unique_lock lock(png_mutex);
    png_done.wait(lock, [&] { return pngs_written >= encoded || error.any(); });
    if (error.any()) throw std::runtime_error("a PNG frame could not be written");
  }
  // A failed stage: the error, then the waiters woken (under the mutex they wait with, so
  // none of them misses it).
  void fail_stage(std::exception_ptr e) {
    {
      std::lock_guard lock(png_mutex);
      error.set(e);
    }
    png_done.notify_all();
  }

  // At a checkpoint marker: every frame so far is in the movie segment and the PNG files.
  void checkpoint_here() {
    std::shared_ptr<std::promise<std::string>> token;
    {
      std::lock_guard lock(token_mutex);
      token = std::move(checkpoint_token);
    }
    if (!token) return;
    try {
      if (scene.output.png) wait_for_pngs();
      if (encoder && encoder->frames_written() > 0) {
        encoder->finish_as(segment(segments));
        ++segments;
        sync_directory(dir);
        encoder.emplace(movie_path(), movie_settings());
      }
      ByteWriter w;
      w.put<std::int32_t>(encoded);
      w.put<std::int32_t>(segments);
      w.put_vector(first);
      w.put_vector(last);
      token->set_value(w.take());
    } catch (...) {
      token->set_exception(std::current_exception());
      throw;
    }
  }

  void encode_loop() {
    // A test hook: FLOC_TEST_ENCODER_FAILS_AT=K makes the encoder fail at frame K, as a
    // failing encoder would (tests/app/render_command_test.cpp).
    const char* fail_env = std::getenv("FLOC_TEST_ENCODER_FAILS_AT");
    const long fail_at = fail_env != nullptr ? std::atol(fail_env) : -1;
    try {
      while (auto message = pixels.pop()) {
        if (std::holds_alternative<CheckpointMark>(*message)) {
          checkpoint_here();
          continue;
        }
        Pixels* p = &std::get<Pixels>(*message);
        if (encoder && encoded == fail_at)
          throw std::runtime_error("mp4 " + movie_path() + ": the encoder failed at frame " +
                                   std::to_string(encoded) + " (FLOC_TEST_ENCODER_FAILS_AT)");
        if (encoder) encoder->add_frame_rgba(p->data(), width * 4, false);
        if (!snapshot.empty()) write_png(snapshot, width, height, p->data(), false);
        if (scene.output.still) {
          if (encoded == 0) first = *p;
          if (scene.output.png)
            last = *p;
          else
            last.swap(*p);
        }
        if (scene.output.png) {
          if (!png_jobs.push(PngJob{encoded, std::move(*p)})) break;
        } else {
          pool.give(std::move(*p));
        }
        ++encoded;
      }
    } catch (...) {
      fail_stage(std::current_exception());
      frames.close();
      pixels.close();
    }
    png_jobs.close();
  }

  void png_loop() {
    try {
      while (auto job = png_jobs.pop()) {
        write_png(dir + "/frames/" + png_frame_name(job->index), width, height, job->rgba.data(),
                  false);
        pool.give(std::move(job->rgba));
        {
          std::lock_guard lock(png_mutex);
          ++pngs_written;
        }
        png_done.notify_all();
      }
    } catch (...) {
      fail_stage(std::current_exception());
      png_jobs.close();
      frames.close();
      pixels.close();
    }
  }

  void join() {
    frames.close();
    if (render_thread.joinable()) render_thread.join();
    pixels.close();
    if (encode_thread.joinable()) encode_thread.join();
    png_jobs.close();
    for (auto& t : png_threads)
      if (t.joinable()) t.join();
  }
};

Recorder::Recorder(const Scene& scene, const std::string& egl_device, bool quiet)
    : impl_(std::make_unique<Impl>(scene, quiet)) {
  std::promise<void> ready;
  std::future<void> done = ready.get_future();
  impl_->render_thread =
      std::thread([this, egl_device, &ready] { impl_->render_loop(egl_device, ready); });
  try {
    done.get();
  } catch (...) {
    impl_->render_thread.join();
    throw;
  }
}

Recorder::~Recorder() {
  impl_->join();  // the encoder's destructor removes an unfinished .part movie
}

std::string Recorder::gl_description() const {
  return impl_->gl_renderer + " (" + impl_->egl_platform + ", GL " + impl_->gl_version + ")";
}

void Recorder::open(const std::string& dir, const std::string* resume) {
  Impl& m = *impl_;
  m.dir = dir;
  const OutputSettings& out = m.scene.output;
  if (resume) {
    ByteReader r(*resume);
    m.encoded = r.get<std::int32_t>();
    m.segments = r.get<std::int32_t>();
    m.first = r.get_vector<std::uint8_t>();
    m.last = r.get_vector<std::uint8_t>();
    m.rendered = m.encoded;
    m.pngs_written = m.encoded;
    m.frames_at_start = m.encoded;
    // Segments after the checkpoint's, and movies made of the frames so far, go.
    if (!out.movie.empty()) {
      for (int k = m.segments;; ++k)
        if (std::remove(m.segment(k).c_str()) != 0) break;
      std::remove((dir + "/" + partial_name(out.movie)).c_str());
      std::remove(m.movie_path().c_str());
    }
    std::remove((dir + "/still.png").c_str());
    std::error_code ec;
    if (std::filesystem::is_directory(dir + "/frames", ec))
      for (const auto& e : std::filesystem::directory_iterator(dir + "/frames", ec))
        if (e.path().extension() == ".part") std::filesystem::remove(e.path(), ec);
  }
  if (out.png) {
    std::error_code ec;
    std::filesystem::create_directories(dir + "/frames", ec);
    if (ec) throw std::runtime_error("cannot create " + dir + "/frames: " + ec.message());
    set_png_compression_level(out.png_compression);
    const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned i = 0; i < std::min(cores, 8u); ++i)
      m.png_threads.emplace_back([&m] { m.png_loop(); });
  }
  if (!out.movie.empty()) {
    m.encoder.emplace(m.movie_path(), m.movie_settings());
    m.encoder_name = m.encoder->encoder_name();
  }
  m.t0 = std::chrono::steady_clock::now();
  m.encode_thread = std::thread([&m] { m.encode_loop(); });
}

void Recorder::open_snapshot(const std::string& path) {
  Impl& m = *impl_;
  m.snapshot = path;
  m.t0 = std::chrono::steady_clock::now();
  m.encode_thread = std::thread([&m] { m.encode_loop(); });
}

void Recorder::consume(FrameData&& frame, const RenderSettings& settings) {
  ++impl_->handed_in;
  // false once a stage failed: the frame is dropped
  impl_->frames.push(FrameToDraw{std::move(frame), settings});
}

int Recorder::frames_in() const {
  return impl_->handed_in;
}

bool Recorder::failed() const {
  return impl_->error.any();
}

std::string Recorder::save() {
  Impl& m = *impl_;
  auto token = std::make_shared<std::promise<std::string>>();
  std::future<std::string> done = token->get_future();
  {
    std::lock_guard lock(m.token_mutex);
    m.checkpoint_token = token;
  }
  if (!m.frames.push(CheckpointMark{})) {
    if (std::exception_ptr e = m.error.get()) std::rethrow_exception(e);
    throw std::runtime_error("the recorder stopped");
  }
  // The encode stage fulfils it at the marker, or a stage fails and it may never come.
  while (done.wait_for(std::chrono::milliseconds(20)) != std::future_status::ready)
    if (m.error.any()) std::rethrow_exception(m.error.get());
  return done.get();
}

void Recorder::finish(JobEnd end) {
  Impl& m = *impl_;
  m.join();
  m.finished = true;
  const OutputSettings& out = m.scene.output;
  // A failed stage (the encoder, a frame's render or PNG) ends the job like any incomplete
  // one: the frames encoded so far are kept as the partial movie, playable, when the encoder
  // can still finish it; then the error ends the job (run.json names the movie and the error).
  const std::exception_ptr failed = m.error.get();
  m.complete = !failed && end == JobEnd::kComplete;
  try {
    if (m.encoder) {
      const bool current = m.encoder->frames_written() > 0;
      const std::string movie = m.complete ? m.movie_path() : m.dir + "/" + partial_name(out.movie);
      if (m.segments == 0) {
        // No checkpoint cut the movie: it is finished in one piece.
        if (current) {
          m.encoder->finish_as(movie);
          m.movie_file = m.encoder->path();
        }
      } else {
        // Segments: the last one, then all of them joined (kept for a resume if incomplete).
        int count = m.segments;
        if (current) m.encoder->finish_as(m.segment(count++));
        m.encoder.reset();
        concat_mp4(m.segment_list(count), movie);
        m.movie_file = movie;
        m.segments = count;  // kept until commit(): a crash before the job ends resumes
      }
    }
  } catch (...) {
    if (!failed) throw;  // after a failed stage, its error is the one reported
  }
  if (failed) std::rethrow_exception(failed);
  if (m.complete && !out.movie.empty())
    std::remove((m.dir + "/" + partial_name(out.movie)).c_str());
  if (m.complete && out.still && m.encoded > 0)
    write_still(m.dir + "/still.png", m.first, m.last, m.width, m.height, m.scene);
}

void Recorder::commit() {
  Impl& m = *impl_;
  for (int k = 0; k < m.segments; ++k) std::remove(m.segment(k).c_str());
}

SinkReport Recorder::report() const {
  const Impl& m = *impl_;
  SinkReport r;
  const double seconds = m.seconds();
  r.fields = {
      {"gl_vendor", m.gl_vendor},
      {"gl_renderer", m.gl_renderer},
      {"gl_version", m.gl_version},
      {"egl_platform", m.egl_platform},
      {"msaa_samples", std::int64_t{m.samples}},
      {"encoder", m.encoder_name},
      {"movie", m.movie_file.empty() ? std::string()
                                     : std::filesystem::path(m.movie_file).filename().string()},
      {"frames", std::int64_t{m.encoded}},
      {"png_frames", std::int64_t{m.pngs_written.load()}},
      {"frames_per_second", (m.encoded - m.frames_at_start) / std::max(seconds, 1e-9)}};
  if (!m.movie_file.empty()) r.files.push_back(m.movie_file);
  if (m.scene.output.png) r.files.push_back(m.dir + "/frames/");
  if (m.complete && m.scene.output.still && m.encoded > 0) r.files.push_back(m.dir + "/still.png");
  return r;
}

}  // namespace floc
