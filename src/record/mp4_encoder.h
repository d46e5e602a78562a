#pragma once
// MP4 movies from RGBA frames: libswscale converts to yuv420p (BT.709, limited range),
// libavcodec encodes (H.264 through libx264, or a built-in fallback), libavformat muxes
// into an .mp4 with the index at the front (faststart), so it plays in a browser while it
// downloads. The file is written as "<path>.part" and renamed by finish(), so an
// interrupted run leaves nothing that looks complete. FFmpeg stays out of this header.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace floc {

/// How a movie is encoded. Validated by the Mp4Encoder constructor.
struct Mp4Settings {
  int width = 0;   ///< frame width in pixels; even (yuv420p halves it for chroma)
  int height = 0;  ///< frame height in pixels; even
  int fps = 30;    ///< frames per second of the movie (time base 1/fps)
  /// libx264 constant rate factor, 0 .. 51; lower is better. 0 is lossless, which needs a
  /// profile browsers do not play. For mpeg4 it sets a fixed quantiser, max(2, crf / 5).
  int crf = 20;
  /// libx264 speed/size trade-off: ultrafast .. placebo. At 1080p "medium" costs about
  /// 55-65 ms of CPU per frame (under 30 fps on two cores with nothing else running);
  /// "veryfast" about half that at a similar size, so live pipelines should pick it.
  std::string preset = "medium";
  /// "libx264" (H.264; throws if this FFmpeg lacks it), "mpeg4" (FFmpeg's built-in MPEG-4
  /// Part 2 encoder: always present, but most browsers do not play it) or "auto"
  /// (libx264 if present, else mpeg4).
  std::string codec = "libx264";
  int threads = 0;   ///< encoder threads; 0 lets the encoder choose (libx264: about 1.5 x cores)
  std::string tune;  ///< optional libx264 tune, e.g. "animation"; empty for none
};

/// Writes one MP4 movie, frame by frame. Not thread-safe: call from one thread.
/// Every failure throws std::runtime_error "mp4 <path>: <what failed>[: <FFmpeg reason>]".
class Mp4Encoder {
 public:
  /// Validates `settings`, opens the encoder and "<path>.part" and writes the header.
  Mp4Encoder(const std::string& path, const Mp4Settings& settings);
  /// Without a successful finish(), closes and removes "<path>.part": no movie appears.
  ~Mp4Encoder();
  /// Moves the open movie; the moved-from encoder may only be destroyed or assigned to.
  Mp4Encoder(Mp4Encoder&&) noexcept;
  Mp4Encoder& operator=(Mp4Encoder&&) noexcept;
  Mp4Encoder(const Mp4Encoder&) = delete;
  Mp4Encoder& operator=(const Mp4Encoder&) = delete;

  /// Appends one frame of straight RGBA (height rows of `stride_bytes` bytes, width x 4
  /// used); alpha is ignored. `flip_rows`: rows are bottom-up, as glReadPixels returns them.
  void add_frame_rgba(const std::uint8_t* rgba, int stride_bytes, bool flip_rows);
  /// Appends one frame already in yuv420p (BT.709, limited range): a width x height Y plane
  /// and (width/2) x (height/2) U and V planes, each with its own row stride in bytes.
  void add_frame_yuv420p(const std::uint8_t* y, int y_stride, const std::uint8_t* u, int u_stride,
                         const std::uint8_t* v, int v_stride);
  /// Flushes the encoder, writes the index and renames "<path>.part" to `path`.
  /// No frames may be added afterwards.
  void finish();
  /// finish() under another name (an interrupted movie's frames so far, playable).
  void finish_as(const std::string& final_path);

  /// Name of the encoder in use, e.g. "libx264", or "mpeg4 (fallback: no libx264)".
  std::string encoder_name() const;
  /// Frames accepted so far by add_frame_*.
  int frames_written() const;
  /// Final path of the movie (without ".part").
  const std::string& path() const;

 private:
  struct Impl;  // FFmpeg state, in mp4_encoder.cpp
  std::unique_ptr<Impl> impl_;
};

/// Sets FFmpeg's process-wide log level: verbose shows libx264's info lines (settings and
/// statistics); otherwise only warnings and errors are printed. FFmpeg's default is verbose.
void set_ffmpeg_log_verbose(bool verbose);

}  // namespace floc

namespace floc {

/// Joins MP4 movies made by Mp4Encoder with the same settings (one per checkpoint interval)
/// into one at `path`, without re-encoding: packets are copied with their times shifted by
/// the frames before them; the index goes to the front (faststart). Written as
/// "<path>.part" and renamed. Throws std::runtime_error "mp4 <path>: ..." if a part cannot
/// be read or its codec parameters differ from the first's.
void concat_mp4(const std::vector<std::string>& parts, const std::string& path);

}  // namespace floc
