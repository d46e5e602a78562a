#pragma once
// The GL renderer: FrameData + RenderSettings -> one RGBA frame, off screen, with the
// pixels read back asynchronously so the CPU never waits for the frame it just submitted.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "render/egl_context.h"
#include "render/frame_data.h"
#include "render/render_settings.h"

namespace floc {

/// Draws frames into a multisampled framebuffer object of the EglContext and reads them back
/// through a ring of pixel buffer objects (on software GL, straight into memory of the ring
/// slot, which is no slower there and saves a copy): render(k) queues frame k's readback, and
/// read_pixels() then hands out the oldest queued frame, so frame k-1's pixels are copied
/// while frame k is drawn.
///
/// Pixels are 8-bit RGBA, sRGB-encoded (the colours in RenderSettings, heading_color() and
/// the overlay are linear and encoded per vertex; blending happens in display space, as in
/// most plotting tools), alpha 255, rows TOP-DOWN (the projection is flipped on the GPU, so
/// no copy is needed): pass flip_rows = false to write_png / Mp4Encoder.
///
/// Threading: every call, the destructor included, must come from the thread on which the
/// EglContext is current, and the context must outlive the renderer.
class Renderer {
 public:
  /// Frames whose readback can be queued at once; render() with this many queued throws.
  static constexpr int kReadbackRing = 3;

  /// Allocates targets of `width` x `height` with `msaa_samples` samples (clamped to what the
  /// GL supports; 1 = no MSAA) and loads the shaders from shader_directory(). Throws
  /// std::runtime_error naming a missing shader file or the GL info log.
  Renderer(EglContext& context, int width, int height, int msaa_samples = 4);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Draws `frame` as `settings` say at `movie_time` (seconds of movie, for the camera
  /// orbit) and queues its readback. settings.width/height/samples are read every frame:
  /// if they differ from the current targets, the targets are reallocated (queued frames
  /// keep their own size). Throws std::invalid_argument if `frame`'s arrays disagree with
  /// its sizes, std::logic_error if kReadbackRing frames are queued.
  void render(const FrameData& frame, const RenderSettings& settings, double movie_time);

  /// Takes the oldest queued frame's pixels into `rgba` (resized to width x height x 4),
  /// waiting for the GL if it is not done yet; false if none is queued. The frame's size
  /// goes to `width` and `height` if given. On software GL the pixels are swapped in and
  /// `rgba`'s previous storage is kept for a later frame: hand in a spare buffer of the
  /// frame size (a pool's) to avoid allocating.
  bool read_pixels(std::vector<std::uint8_t>& rgba, int* width = nullptr, int* height = nullptr);
  /// True if read_pixels() would not wait: the oldest queued frame's copy is known complete
  /// (a hint for a live view; conservative, false if none is queued).
  bool pixels_ready();
  /// Reads every queued frame, oldest first, appending them to `frames` (the end of a run).
  void finish(std::vector<std::vector<std::uint8_t>>& frames);
  /// Number of frames rendered whose pixels were not read yet.
  int pending() const;

  /// Current target size and the MSAA samples actually used.
  int width() const;
  int height() const;
  int samples() const;
  /// GL vendor and renderer strings of the context, for run.json.
  const std::string& vendor() const;
  const std::string& renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace floc
