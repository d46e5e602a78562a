// What the recorder's stages cost at 1920x1080 for the paper's N = 200 system, 0.4 s
// trails sampled 48 times, overlay on, 300 frames:
//   1. simulation + trail sampling alone (LiveSource -> FrameSink),
//   2. render + readback alone (EGL, llvmpipe here),
//   3. libx264 alone encoding those same frames with the scene's settings.
// Frames are 1/30 s of simulated time apart (a real-time movie). Compare with the same job
// end to end, `scripts/bench-render` (run.json: frames_per_second), where the pipeline
// overlaps the three stages.
//   build/release/bench/render_bench [frames] [key=value ...]   (scene overrides, as --set)
// FLOC_BENCH_FROM=FILE frames that trajectory instead of simulating (as `render --from`):
// its states spread over `frames` frames, the scene its own (keys as --set on top).

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/file_source.h"
#include "pipeline/frame_sink.h"
#include "pipeline/live_source.h"
#include "record/mp4_encoder.h"
#include "render/egl_context.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the whole process (all threads: llvmpipe's and x264's workers included).
double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  const int frames = argc > 1 ? std::atoi(argv[1]) : 300;
  std::vector<std::string> sets = {
      "render.width=1920", "render.height=1080", "render.frames=" + std::to_string(frames),
      // a real-time movie: one frame per 1/30 s
      "render.schedule=linear", "render.start=0.4",
      "render.end=" + std::to_string(0.4 + frames / 30.0),
      "run.duration=" + std::to_string(0.4 + frames / 30.0), "overlay.time_axis=linear"};
  for (int i = 2; i < argc; ++i) sets.emplace_back(argv[i]);  // further key=value overrides
  const char* from = std::getenv("FLOC_BENCH_FROM");
  std::unique_ptr<floc::FileSource> file;
  floc::Scene scene;
  if (from != nullptr) {
    file = std::make_unique<floc::FileSource>(from, 0.0);
    std::erase_if(sets, [](const std::string& s) {
      return s.rfind("run.duration=", 0) == 0 || s.rfind("render.start=", 0) == 0 ||
             s.rfind("render.end=", 0) == 0;
    });
    scene = file->scene_toml().empty()
                ? floc::load_scene(std::string(FLOC_SOURCE_DIR) + "/scenes/fig2.toml", sets)
                : floc::load_scene_onto(file->scene_toml(), from, "", sets);
    scene.run.duration = file->info().end_time;
    file->fit_scene(scene);
  } else {
    scene = floc::load_scene(std::string(FLOC_SOURCE_DIR) + "/scenes/fig2.toml", sets);
  }
  scene.render.overlay.plot_t_max = scene.run.duration;
  struct Collect : floc::FrameConsumer {
    std::vector<floc::FrameData> frames;
    void consume(floc::FrameData&& f, const floc::RenderSettings&) override {
      frames.push_back(std::move(f));
    }
  } collect;
  const floc::SceneTimeline timeline(scene, scene.sim.integrator.dt);
  std::unique_ptr<floc::Simulation> sim;
  std::unique_ptr<floc::Source> source;
  if (file) {
    source = std::move(file);
  } else {
    sim = std::make_unique<floc::Simulation>(scene.sim);
    source = std::make_unique<floc::LiveSource>(*sim, scene, timeline, true);
  }
  floc::FrameSink frame_sink(scene, timeline, collect);
  std::vector<floc::Sink*> sinks{&frame_sink};

  auto t0 = std::chrono::steady_clock::now();
  frame_sink.start(source->info());
  source->run(
      sinks, [] { return true; }, [](double, double) {}, [] {});
  frame_sink.finish(floc::JobEnd::kComplete);
  std::vector<floc::FrameData> data = std::move(collect.frames);
  const double sim_s = seconds_since(t0);
  const int frames_made = static_cast<int>(data.size());
  if (frames_made < frames) {
    std::fprintf(stderr, "render_bench: the source made %d frames of %d\n", frames_made, frames);
    return 1;
  }

  floc::EglContext context;
  scene.render.samples = scene.frames.msaa > 0 ? scene.frames.msaa : context.software() ? 1 : 4;
  floc::Renderer renderer(context, scene.render.width, scene.render.height, scene.render.samples);
  // Every frame is kept for the encoder pass; the buffers are allocated (and touched)
  // before the clock starts, as the app's buffer pool reuses them.
  // FLOC_BENCH_RENDER_ONLY=1: render into four reused buffers and skip the encoder (for
  // profiling the renderer alone).
  const bool render_only = std::getenv("FLOC_BENCH_RENDER_ONLY") != nullptr;
  const std::size_t kept = render_only ? 4 : static_cast<std::size_t>(frames);
  std::vector<std::vector<std::uint8_t>> pixels(
      kept, std::vector<std::uint8_t>(static_cast<std::size_t>(scene.render.width) *
                                          static_cast<std::size_t>(scene.render.height) * 4,
                                      1));
  std::size_t taken = 0;
  double c0 = cpu_seconds();
  t0 = std::chrono::steady_clock::now();
  // FLOC_BENCH_REPEAT=K renders the frames K times (for profiles of the renderer alone).
  const char* repeat_env = std::getenv("FLOC_BENCH_REPEAT");
  const int repeat = repeat_env ? std::max(1, std::atoi(repeat_env)) : 1;
  for (int k = 0; k < frames * repeat; ++k) {
    if (renderer.pending() >= floc::Renderer::kReadbackRing - 1)
      renderer.read_pixels(pixels[taken++ % kept]);
    renderer.render(data[static_cast<std::size_t>(k % frames)], scene.render, k / 30.0);
  }
  while (renderer.pending() > 0) renderer.read_pixels(pixels[taken++ % kept]);
  const double render_s = seconds_since(t0);
  const double render_cpu = cpu_seconds() - c0;

  if (render_only) {
    std::printf("%s %.2f s for %d frames\n", from ? "file + frame builder:" : "simulation:", sim_s,
                frames);
    std::printf("render + readback:     %8.1f frames/s  (%.1f ms CPU per frame)\n",
                frames * repeat / render_s, 1e3 * render_cpu / (frames * repeat));
    return 0;
  }
  floc::set_ffmpeg_log_verbose(false);
  floc::Mp4Settings ms;
  ms.width = scene.render.width;
  ms.height = scene.render.height;
  ms.fps = scene.frames.fps;
  ms.crf = scene.output.crf;
  ms.preset = scene.output.preset;
  ms.codec = scene.output.codec;
  c0 = cpu_seconds();
  t0 = std::chrono::steady_clock::now();
  {
    floc::Mp4Encoder encoder("/tmp/floc_render_bench.mp4", ms);
    for (const auto& p : pixels) encoder.add_frame_rgba(p.data(), ms.width * 4, false);
    encoder.finish();
  }
  const double encode_s = seconds_since(t0);
  const double encode_cpu = cpu_seconds() - c0;
  std::printf("renderer: %s, %d MSAA samples\n", context.renderer().c_str(), renderer.samples());
  std::printf("frames: %d at %dx%d, preset %s crf %d\n", frames, ms.width, ms.height,
              ms.preset.c_str(), ms.crf);
  std::printf(
      from ? "file + frame builder: %8.1f frames/s\n" : "simulation + sampling: %8.1f frames/s\n",
      frames / sim_s);
  std::printf("render + readback:     %8.1f frames/s  (%.1f ms CPU per frame)\n", frames / render_s,
              1e3 * render_cpu / frames);
  std::printf("libx264 alone:         %8.1f frames/s  (%.1f ms CPU per frame)\n", frames / encode_s,
              1e3 * encode_cpu / frames);
  return 0;
}
