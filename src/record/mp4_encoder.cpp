#include "record/mp4_encoder.h"

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/opt.h>
}

#include "record/ffmpeg_ptr.h"
#include "record/yuv.h"

namespace floc {
namespace {

// av_err2str is a C compound literal, not valid C++.
std::string av_error_text(int errnum) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  if (av_strerror(errnum, text, sizeof text) < 0) {
    std::snprintf(text, sizeof text, "FFmpeg error %d", errnum);
  }
  return text;
}

std::string size_text(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

// Quality of FFmpeg's mpeg4 encoder (fixed quantiser, 2 = best .. 31) for a libx264 CRF:
// not equivalent, but keeps "lower is better" and makes the default crf 20 look good.
int mpeg4_quantiser_for_crf(int crf) {
  return std::clamp(crf / 5, 2, 31);
}

/// The "<movie>.part" file a movie is written to: once armed, removed when this goes unless
/// kept, since without its trailer it is not a playable movie. Declare it before the muxer that
/// writes it, so that the muxer has closed the file by then.
class PartFile {
 public:
  explicit PartFile(std::string path) : path_(std::move(path)) {}
  ~PartFile() {
    if (armed_ && !kept_) std::remove(path_.c_str());
  }
  PartFile(const PartFile&) = delete;
  PartFile& operator=(const PartFile&) = delete;

  const std::string& path() const { return path_; }
  /// From now on a failure removes the file.
  void arm() { armed_ = true; }
  /// The file became the finished movie: leave it.
  void keep() { kept_ = true; }

 private:
  std::string path_;
  bool armed_ = false, kept_ = false;
};

}  // namespace

// The FFmpeg objects go in the reverse order of their declaration: packet, frame, encoder,
// then the muxer (closing the file), then the .part file unless the movie was finished.
struct Mp4Encoder::Impl {
  std::string path;  // final movie
  PartFile part;     // where it is written until finish()
  Mp4Settings settings;
  std::string encoder_label;
  AvOutputPtr format;
  AvCodecContextPtr codec;
  AVStream* stream = nullptr;  // owned by `format`
  AvFramePtr frame;            // reused for every input frame: no per-frame allocation
  AvPacketPtr packet;
  int frames = 0;
  bool finished = false;
  bool failed = false;  // an earlier call threw: the stream is unusable

  Impl(const std::string& movie_path, const Mp4Settings& movie_settings)
      : path(movie_path), part(movie_path + ".part"), settings(movie_settings) {}

  std::runtime_error error(const std::string& what) const {
    return std::runtime_error("mp4 " + path + ": " + what);
  }
  std::runtime_error av_error(const std::string& what, int errnum) const {
    return error(what + ": " + av_error_text(errnum));
  }
  void check(int result, const char* what) const {
    if (result < 0) throw av_error(what, result);
  }

  void validate() const {
    const Mp4Settings& s = settings;
    if (s.width <= 0 || s.height <= 0 || s.width % 2 != 0 || s.height % 2 != 0) {
      throw error("bad frame size: got " + size_text(s.width, s.height) +
                  ", expected positive even width and height (yuv420p halves both)");
    }
    if (s.fps <= 0 || s.fps > 1000) {
      throw error("bad fps: got " + std::to_string(s.fps) + ", expected 1 .. 1000");
    }
    if (s.crf < 0 || s.crf > 51) {
      throw error("bad crf: got " + std::to_string(s.crf) + ", expected 0 .. 51");
    }
    if (s.threads < 0) {
      throw error("bad threads: got " + std::to_string(s.threads) + ", expected >= 0");
    }
  }

  const AVCodec* find_encoder() {
    const std::string& name = settings.codec;
    if (name == "libx264" || name == "auto") {
      if (const AVCodec* x264 = avcodec_find_encoder_by_name("libx264")) {
        encoder_label = "libx264";
        return x264;
      }
      if (name == "libx264") {
        throw error(
            "encoder libx264 not found in this FFmpeg build (Debian's libavcodec59 has it; "
            "reinstall libavcodec59 or libavcodec-extra59), or use output.codec = \"auto\"");
      }
    } else if (name != "mpeg4") {
      throw error("unknown codec \"" + name + "\", expected \"libx264\", \"mpeg4\" or \"auto\"");
    }
    const AVCodec* mpeg4 = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    if (mpeg4 == nullptr) throw error("built-in encoder mpeg4 not found in this FFmpeg build");
    encoder_label = name == "auto" ? "mpeg4 (fallback: no libx264)" : "mpeg4";
    return mpeg4;
  }

  void open() {
    validate();
    const AVCodec* encoder = find_encoder();
    // "file:" keeps FFmpeg from reading a protocol into paths such as "run:1.mp4"; the
    // mp4 muxer is named because the ".part" suffix says nothing about the format.
    const std::string url = "file:" + part.path();
    AVFormatContext* muxer = nullptr;
    const int allocated = avformat_alloc_output_context2(&muxer, nullptr, "mp4", url.c_str());
    format.reset(muxer);
    check(allocated, "cannot create mp4 muxer");
    stream = avformat_new_stream(format.get(), nullptr);
    if (stream == nullptr) throw error("cannot create video stream (out of memory)");

    codec.reset(avcodec_alloc_context3(encoder));
    if (codec == nullptr) throw error("cannot allocate encoder context (out of memory)");
    codec->width = settings.width;
    codec->height = settings.height;
    codec->pix_fmt = AV_PIX_FMT_YUV420P;
    codec->time_base = AVRational{1, settings.fps};
    codec->framerate = AVRational{settings.fps, 1};
    codec->sample_aspect_ratio = AVRational{1, 1};
    // Tagged in the bitstream (H.264 VUI) so that players convert back with BT.709.
    codec->color_range = AVCOL_RANGE_MPEG;
    codec->colorspace = AVCOL_SPC_BT709;
    codec->color_primaries = AVCOL_PRI_BT709;
    codec->color_trc = AVCOL_TRC_BT709;
    codec->thread_count = settings.threads;
    // mp4 keeps SPS/PPS in the avcC box, not in the stream: browsers need them there.
    if ((format->oformat->flags & AVFMT_GLOBALHEADER) != 0) {
      codec->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    }

    if (encoder->id == AV_CODEC_ID_H264) {
      check(av_opt_set(codec->priv_data, "preset", settings.preset.c_str(), 0),
            ("cannot set libx264 preset \"" + settings.preset + "\"").c_str());
      if (!settings.tune.empty()) {
        check(av_opt_set(codec->priv_data, "tune", settings.tune.c_str(), 0),
              ("cannot set libx264 tune \"" + settings.tune + "\"").c_str());
      }
      check(av_opt_set_double(codec->priv_data, "crf", settings.crf, 0), "cannot set libx264 crf");
    } else {
      // mpeg4 has neither CRF nor presets: a fixed quantiser is its constant-quality mode.
      codec->flags |= AV_CODEC_FLAG_QSCALE;
      codec->global_quality = FF_QP2LAMBDA * mpeg4_quantiser_for_crf(settings.crf);
    }
    // libx264 validates preset and tune only here, so name them in the message.
    const int opened = avcodec_open2(codec.get(), encoder, nullptr);
    if (opened < 0) {
      std::string what = "cannot open encoder " + encoder_label;
      if (encoder->id == AV_CODEC_ID_H264) {
        what += " (preset \"" + settings.preset + "\", tune \"" + settings.tune + "\", crf " +
                std::to_string(settings.crf) + ")";
      }
      throw av_error(what, opened);
    }

    check(avcodec_parameters_from_context(stream->codecpar, codec.get()),
          "cannot copy encoder parameters to the stream");
    stream->time_base = codec->time_base;  // a hint: the muxer may choose another
    stream->avg_frame_rate = codec->framerate;

    const int io = avio_open(&format->pb, url.c_str(), AVIO_FLAG_WRITE);
    if (io < 0) throw av_error("cannot open " + part.path() + " for writing", io);
    part.arm();  // opened: from now on ours to remove

    // faststart moves the index (moov) before the media data when the trailer is written,
    // so that a browser can start playing before it has the whole file.
    AvOptions options;
    check(av_dict_set(options.slot(), "movflags", "+faststart", 0), "cannot set movflags");
    check(avformat_write_header(format.get(), options.slot()), "cannot write the mp4 header");
    if (options.count() > 0) throw error("mp4 muxer did not accept movflags=+faststart");

    frame.reset(av_frame_alloc());
    packet.reset(av_packet_alloc());
    if (frame == nullptr || packet == nullptr) throw error("cannot allocate frame (out of memory)");
    frame->format = AV_PIX_FMT_YUV420P;
    frame->width = settings.width;
    frame->height = settings.height;
    frame->color_range = codec->color_range;
    frame->colorspace = codec->colorspace;
    frame->color_primaries = codec->color_primaries;
    frame->color_trc = codec->color_trc;
    check(av_frame_get_buffer(frame.get(), 0), "cannot allocate frame buffer");
  }

  void check_accepting() const {
    if (failed) throw error("cannot add a frame: an earlier call failed");
    if (finished) throw error("cannot add a frame after finish()");
  }

  // Sends `input` (nullptr: flush) and writes every packet the encoder has ready.
  void encode(const AVFrame* input) {
    check(avcodec_send_frame(codec.get(), input), "cannot send frame to the encoder");
    for (;;) {
      const int received = avcodec_receive_packet(codec.get(), packet.get());
      if (received == AVERROR(EAGAIN) || received == AVERROR_EOF) return;
      check(received, "cannot receive packet from the encoder");
      // Constant frame rate: each packet lasts one frame. Without this the last frame
      // would have no duration and the movie would be one frame short.
      packet->duration = 1;
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);
      packet->stream_index = stream->index;
      // Takes over the packet's data and leaves `packet` blank for reuse.
      check(av_interleaved_write_frame(format.get(), packet.get()), "cannot write packet");
    }
  }

  void encode_current_frame() {
    frame->pts = frames;
    encode(frame.get());
    ++frames;
  }
};

Mp4Encoder::Mp4Encoder(const std::string& path, const Mp4Settings& settings)
    : impl_(std::make_unique<Impl>(path, settings)) {
  impl_->open();  // on a throw, ~Impl releases what was opened and removes the .part file
}

Mp4Encoder::~Mp4Encoder() = default;
Mp4Encoder::Mp4Encoder(Mp4Encoder&&) noexcept = default;
Mp4Encoder& Mp4Encoder::operator=(Mp4Encoder&&) noexcept = default;

void Mp4Encoder::add_frame_rgba(const std::uint8_t* rgba, int stride_bytes, bool flip_rows) {
  Impl& m = *impl_;
  m.check_accepting();
  const int width = m.settings.width, height = m.settings.height;
  if (rgba == nullptr) throw m.error("add_frame_rgba: no pixel data (null pointer)");
  if (stride_bytes < width * 4) {
    throw m.error("add_frame_rgba: bad stride: got " + std::to_string(stride_bytes) +
                  " bytes, expected at least " + std::to_string(width * 4) + " (width x 4)");
  }
  m.failed = true;  // until this frame is through
  // Normally a no-op: the encoder has released the buffer by the time it returns.
  m.check(av_frame_make_writable(m.frame.get()), "cannot make the frame writable");
  // Bottom-up rows are read from the last row upwards with a negative stride: no copy.
  const std::uint8_t* first_row =
      flip_rows ? rgba + static_cast<std::ptrdiff_t>(height - 1) * stride_bytes : rgba;
  rgba_to_yuv420(first_row, flip_rows ? -stride_bytes : stride_bytes, width, height,
                 {m.frame->data[0], m.frame->data[1], m.frame->data[2], m.frame->linesize[0],
                  m.frame->linesize[1], m.frame->linesize[2]});
  m.encode_current_frame();
  m.failed = false;
}

void Mp4Encoder::add_frame_yuv420p(const std::uint8_t* y, int y_stride, const std::uint8_t* u,
                                   int u_stride, const std::uint8_t* v, int v_stride) {
  Impl& m = *impl_;
  m.check_accepting();
  const int width = m.settings.width, height = m.settings.height;
  if (y == nullptr || u == nullptr || v == nullptr) {
    throw m.error("add_frame_yuv420p: no pixel data (null pointer)");
  }
  if (y_stride < width || u_stride < width / 2 || v_stride < width / 2) {
    throw m.error("add_frame_yuv420p: bad strides: got " + std::to_string(y_stride) + ", " +
                  std::to_string(u_stride) + ", " + std::to_string(v_stride) +
                  ", expected at least " + std::to_string(width) + ", " +
                  std::to_string(width / 2) + ", " + std::to_string(width / 2));
  }
  m.failed = true;
  m.check(av_frame_make_writable(m.frame.get()), "cannot make the frame writable");
  av_image_copy_plane(m.frame->data[0], m.frame->linesize[0], y, y_stride, width, height);
  av_image_copy_plane(m.frame->data[1], m.frame->linesize[1], u, u_stride, width / 2, height / 2);
  av_image_copy_plane(m.frame->data[2], m.frame->linesize[2], v, v_stride, width / 2, height / 2);
  m.encode_current_frame();
  m.failed = false;
}

void Mp4Encoder::finish() {
  finish_as(impl_->path);
}

void Mp4Encoder::finish_as(const std::string& final_path) {
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.failed) throw m.error("cannot finish: an earlier call failed");
  if (m.frames == 0) throw m.error("cannot finish: no frames were added");
  m.failed = true;
  m.encode(nullptr);  // drain the frames the encoder still holds (lookahead, B-frames)
  m.check(av_write_trailer(m.format.get()), "cannot write the mp4 index (trailer)");
  // Closing flushes the last buffered bytes: a full disk shows up here.
  m.check(avio_closep(&m.format->pb), ("cannot close " + m.part.path()).c_str());
  if (std::rename(m.part.path().c_str(), final_path.c_str()) != 0) {
    throw m.error("cannot rename " + m.part.path() + " to " + final_path + ": " +
                  std::strerror(errno));
  }
  m.part.keep();
  m.path = final_path;
  m.finished = true;
  m.failed = false;
}

std::string Mp4Encoder::encoder_name() const {
  return impl_->encoder_label;
}

int Mp4Encoder::frames_written() const {
  return impl_->frames;
}

const std::string& Mp4Encoder::path() const {
  return impl_->path;
}

void set_ffmpeg_log_verbose(bool verbose) {
  av_log_set_level(verbose ? AV_LOG_INFO : AV_LOG_WARNING);
}

}  // namespace floc

namespace floc {

void concat_mp4(const std::vector<std::string>& parts, const std::string& path) {
  auto fail = [&](const std::string& what, int code = 0) {
    std::string m = "mp4 " + path + ": " + what;
    if (code < 0) {
      char buf[AV_ERROR_MAX_STRING_SIZE] = {};
      av_strerror(code, buf, sizeof buf);
      m += std::string(": ") + buf;
    }
    return std::runtime_error(m);
  };
  if (parts.empty()) throw fail("no parts to join");
  // Whatever fails, no .part file is left behind. Declared before the muxer, which has closed
  // the file by the time this goes.
  PartFile part_file(path + ".part");
  part_file.arm();
  const std::string& part_path = part_file.path();
  AvOutputPtr out;
  AVStream* out_stream = nullptr;
  const AvPacketPtr packet(av_packet_alloc());
  std::vector<std::uint8_t> extradata;
  std::int64_t offset = 0;  // in the output stream's time base
  for (const std::string& part : parts) {
    AVFormatContext* opened = nullptr;
    int r = avformat_open_input(&opened, ("file:" + part).c_str(), nullptr, nullptr);
    const AvInputPtr in(opened);  // null if it failed
    if (r < 0) throw fail("cannot open " + part, r);
    if ((r = avformat_find_stream_info(in.get(), nullptr)) < 0) {
      throw fail("cannot read " + part, r);
    }
    const int video = av_find_best_stream(in.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
    if (video < 0) throw fail(part + " has no video stream");
    AVStream* in_stream = in->streams[video];
    const AVCodecParameters* par = in_stream->codecpar;
    const std::vector<std::uint8_t> extra(par->extradata, par->extradata + par->extradata_size);
    if (!out) {
      AVFormatContext* muxer = nullptr;
      r = avformat_alloc_output_context2(&muxer, nullptr, "mp4", ("file:" + part_path).c_str());
      out.reset(muxer);
      if (r < 0) throw fail("cannot create mp4 muxer", r);
      out_stream = avformat_new_stream(out.get(), nullptr);
      if (!out_stream) throw fail("cannot create video stream (out of memory)");
      if ((r = avcodec_parameters_copy(out_stream->codecpar, par)) < 0) {
        throw fail("cannot copy codec parameters", r);
      }
      out_stream->codecpar->codec_tag = 0;
      out_stream->time_base = in_stream->time_base;
      out_stream->avg_frame_rate = in_stream->avg_frame_rate;
      if ((r = avio_open(&out->pb, ("file:" + part_path).c_str(), AVIO_FLAG_WRITE)) < 0) {
        throw fail("cannot open " + part_path + " for writing", r);
      }
      AvOptions options;
      av_dict_set(options.slot(), "movflags", "+faststart", 0);
      if ((r = avformat_write_header(out.get(), options.slot())) < 0) {
        throw fail("cannot write the mp4 header", r);
      }
      extradata = extra;
    } else if (extra != extradata || par->width != out_stream->codecpar->width ||
               par->height != out_stream->codecpar->height) {
      throw fail(part + " was encoded with other parameters than " + parts.front());
    }
    std::int64_t end = offset;
    while ((r = av_read_frame(in.get(), packet.get())) >= 0) {
      if (packet->stream_index != video) {
        av_packet_unref(packet.get());
        continue;
      }
      av_packet_rescale_ts(packet.get(), in_stream->time_base, out_stream->time_base);
      if (packet->pts != AV_NOPTS_VALUE) {
        packet->pts += offset;
        end = std::max(end, packet->pts + packet->duration);
      }
      if (packet->dts != AV_NOPTS_VALUE) packet->dts += offset;
      packet->stream_index = out_stream->index;
      packet->pos = -1;
      if ((r = av_interleaved_write_frame(out.get(), packet.get())) < 0) {
        throw fail("cannot write packet", r);
      }
    }
    if (r != AVERROR_EOF) throw fail("cannot read " + part, r);
    offset = end;
  }
  int r = av_write_trailer(out.get());
  if (r < 0) throw fail("cannot write the mp4 index (trailer)", r);
  // Closing flushes the last buffered bytes: a full disk shows up here.
  if ((r = avio_closep(&out->pb)) < 0) throw fail("cannot close " + part_path, r);
  if (std::rename(part_path.c_str(), path.c_str()) != 0) {
    const int e = errno;
    throw fail("cannot rename " + part_path + ": " + std::strerror(e));
  }
  part_file.keep();
}

}  // namespace floc
