#pragma once
// Owning pointers for FFmpeg's objects: each frees its object with FFmpeg's own function when
// it goes, so no FFmpeg object is freed by hand. For floc_record's sources and the tests that
// read movies back; they link FFmpeg themselves (floc_record's public headers stay free of it).

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/dict.h>
#include <libavutil/frame.h>
#include <libswscale/swscale.h>
}

#include <memory>

namespace floc {

namespace ffmpeg_free {
/// An opened input (avformat_open_input): closes its file and frees it.
struct Input {
  void operator()(AVFormatContext* format) const noexcept { avformat_close_input(&format); }
};
/// An output (avformat_alloc_output_context2): closes the file its AVIOContext writes, if one
/// was opened (avio_open into `pb`), then frees the muxer.
struct Output {
  void operator()(AVFormatContext* format) const noexcept {
    avio_closep(&format->pb);
    avformat_free_context(format);
  }
};
struct CodecContext {
  void operator()(AVCodecContext* codec) const noexcept { avcodec_free_context(&codec); }
};
struct Frame {
  void operator()(AVFrame* frame) const noexcept { av_frame_free(&frame); }
};
struct Packet {
  void operator()(AVPacket* packet) const noexcept { av_packet_free(&packet); }
};
struct Scaler {
  void operator()(SwsContext* scaler) const noexcept { sws_freeContext(scaler); }
};
}  // namespace ffmpeg_free

/// A demuxer opened on a file: `AVFormatContext* raw = nullptr; avformat_open_input(&raw, ...);
/// AvInputPtr input(raw);` (avformat_open_input leaves `raw` null when it fails).
using AvInputPtr = std::unique_ptr<AVFormatContext, ffmpeg_free::Input>;
/// A muxer and the file it writes (its `pb`).
using AvOutputPtr = std::unique_ptr<AVFormatContext, ffmpeg_free::Output>;
using AvCodecContextPtr = std::unique_ptr<AVCodecContext, ffmpeg_free::CodecContext>;
using AvFramePtr = std::unique_ptr<AVFrame, ffmpeg_free::Frame>;
using AvPacketPtr = std::unique_ptr<AVPacket, ffmpeg_free::Packet>;
using SwsContextPtr = std::unique_ptr<SwsContext, ffmpeg_free::Scaler>;

/// An AVDictionary of options, freed with it. FFmpeg's calls take and may replace the
/// dictionary through `slot()`.
class AvOptions {
 public:
  AvOptions() = default;
  ~AvOptions() { av_dict_free(&dictionary_); }
  AvOptions(const AvOptions&) = delete;
  AvOptions& operator=(const AvOptions&) = delete;

  AVDictionary** slot() noexcept { return &dictionary_; }
  /// Entries left (after avformat_write_header: the options nobody took).
  int count() const noexcept { return av_dict_count(dictionary_); }

 private:
  AVDictionary* dictionary_ = nullptr;
};

}  // namespace floc
