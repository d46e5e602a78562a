// Tests src/record/mp4_encoder.cpp by decoding what it wrote with libavformat/libavcodec:
// codec, size, frame count, duration, pixel format, colours, faststart layout, and the
// .part/error behaviour around it.

#include "record/mp4_encoder.h"

#include <gtest/gtest.h>

#include "record/ffmpeg_ptr.h"
#include "test_scratch.h"

#include <array>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libswscale/swscale.h>
}

namespace floc {
namespace {

namespace fs = std::filesystem;
using Rgb = std::array<int, 3>;

// Colours of the two halves of the test movie; saturated enough that a wrong colour
// matrix (BT.601 vs BT.709) or range would move them well beyond the tolerance.
constexpr Rgb kLeft{220, 40, 40};
constexpr Rgb kRight{30, 60, 200};
// Per channel, after yuv420p and lossy coding of flat areas (seen: <= 2). A BT.601/BT.709
// mix-up moves the red by 15.
constexpr int kColourTolerance = 8;

fs::path scratch_dir() {
  return test::scratch_dir("record");
}

bool have_libx264() {
  return avcodec_find_encoder_by_name("libx264") != nullptr;
}

// RGBA image (height x width x 4), `first` on the left (or top) half, `second` on the other.
std::vector<std::uint8_t> two_colour_image(int width, int height, const Rgb& first,
                                           const Rgb& second, bool split_vertically) {
  std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const bool in_first = split_vertically ? x < width / 2 : y < height / 2;
      const Rgb& c = in_first ? first : second;
      std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(c[k]);
      p[3] = 255;
    }
  }
  return rgba;
}

// What a decoder sees in a movie file.
struct DecodedMovie {
  AVCodecID codec_id = AV_CODEC_ID_NONE;
  int width = 0, height = 0;
  AVPixelFormat pixel_format = AV_PIX_FMT_NONE;
  AVColorSpace colorspace = AVCOL_SPC_UNSPECIFIED;
  AVColorRange color_range = AVCOL_RANGE_UNSPECIFIED;
  int frames = 0;
  double container_duration_s = 0;           // of the file (mvhd / edit list)
  double stream_duration_s = 0;              // of the video track
  std::vector<std::uint8_t> last_frame_rgb;  // height x width x 3, BT.709 limited -> RGB
};

void ok(int result, const char* what) {
  if (result < 0) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(result, text, sizeof text);
    throw std::runtime_error(std::string(what) + ": " + text);
  }
}

DecodedMovie decode(const fs::path& path) {
  DecodedMovie movie;
  AVFormatContext* opened = nullptr;
  ok(avformat_open_input(&opened, path.c_str(), nullptr, nullptr), "avformat_open_input");
  const AvInputPtr format(opened);
  const AvPacketPtr packet(av_packet_alloc());
  const AvFramePtr frame(av_frame_alloc());
  ok(avformat_find_stream_info(format.get(), nullptr), "avformat_find_stream_info");
  const int index = av_find_best_stream(format.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  ok(index, "av_find_best_stream");
  const AVStream* stream = format->streams[index];
  movie.codec_id = stream->codecpar->codec_id;
  movie.container_duration_s = static_cast<double>(format->duration) / AV_TIME_BASE;
  movie.stream_duration_s = static_cast<double>(stream->duration) * av_q2d(stream->time_base);

  const AVCodec* decoder = avcodec_find_decoder(movie.codec_id);
  if (decoder == nullptr) throw std::runtime_error("no decoder");
  const AvCodecContextPtr codec(avcodec_alloc_context3(decoder));
  ok(avcodec_parameters_to_context(codec.get(), stream->codecpar), "parameters_to_context");
  ok(avcodec_open2(codec.get(), decoder, nullptr), "avcodec_open2");

  const auto drain = [&] {
    for (;;) {
      const int got = avcodec_receive_frame(codec.get(), frame.get());
      if (got == AVERROR(EAGAIN) || got == AVERROR_EOF) return;
      ok(got, "avcodec_receive_frame");
      ++movie.frames;
      movie.width = frame->width;
      movie.height = frame->height;
      movie.pixel_format = static_cast<AVPixelFormat>(frame->format);
      movie.colorspace = frame->colorspace;
      movie.color_range = frame->color_range;
      const SwsContextPtr to_rgb(sws_getContext(frame->width, frame->height, movie.pixel_format,
                                                frame->width, frame->height, AV_PIX_FMT_RGB24,
                                                SWS_BILINEAR, nullptr, nullptr, nullptr));
      if (to_rgb == nullptr) throw std::runtime_error("sws_getContext");
      const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
      sws_setColorspaceDetails(to_rgb.get(), bt709, 0, bt709, 1, 0, 1 << 16, 1 << 16);
      movie.last_frame_rgb.assign(static_cast<std::size_t>(frame->width) * frame->height * 3, 0);
      std::uint8_t* rgb[1] = {movie.last_frame_rgb.data()};
      const int rgb_stride[1] = {frame->width * 3};
      sws_scale(to_rgb.get(), frame->data, frame->linesize, 0, frame->height, rgb, rgb_stride);
      av_frame_unref(frame.get());
    }
  };
  while (av_read_frame(format.get(), packet.get()) >= 0) {
    if (packet->stream_index == index) {
      ok(avcodec_send_packet(codec.get(), packet.get()), "send_packet");
    }
    av_packet_unref(packet.get());
    drain();
  }
  ok(avcodec_send_packet(codec.get(), nullptr), "send_packet (flush)");
  drain();
  return movie;
}

Rgb pixel(const DecodedMovie& movie, int x, int y) {
  const std::uint8_t* p =
      &movie.last_frame_rgb[(static_cast<std::size_t>(y) * movie.width + x) * 3];
  return {p[0], p[1], p[2]};
}

void expect_colour_near(const Rgb& got, const Rgb& expected, const char* where) {
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(got[k], expected[k], kColourTolerance)
        << where << " channel " << k << ": got (" << got[0] << "," << got[1] << "," << got[2]
        << "), expected (" << expected[0] << "," << expected[1] << "," << expected[2] << ")";
  }
}

// Top-level MP4 boxes in file order ("ftyp", "moov", "mdat", ...).
std::vector<std::string> top_level_boxes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<std::string> boxes;
  const auto size = static_cast<std::uint64_t>(fs::file_size(path));
  std::uint64_t offset = 0;
  while (offset + 8 <= size) {
    in.seekg(static_cast<std::streamoff>(offset));
    unsigned char header[16] = {};
    in.read(reinterpret_cast<char*>(header), 8);
    std::uint64_t box_size = (std::uint64_t{header[0]} << 24) | (std::uint64_t{header[1]} << 16) |
                             (std::uint64_t{header[2]} << 8) | header[3];
    boxes.emplace_back(reinterpret_cast<const char*>(header + 4), 4);
    if (box_size == 1) {  // 64-bit size follows the type
      in.read(reinterpret_cast<char*>(header + 8), 8);
      box_size = 0;
      for (int i = 8; i < 16; ++i) box_size = (box_size << 8) | header[i];
    }
    if (box_size < 8) break;  // 0 = "to end of file"; anything else is corrupt
    offset += box_size;
  }
  return boxes;
}

std::ptrdiff_t position(const std::vector<std::string>& boxes, const std::string& type) {
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (boxes[i] == type) return static_cast<std::ptrdiff_t>(i);
  }
  return -1;
}

// Encodes `frames` frames of the left/right test image.
void encode_test_movie(const fs::path& path, const Mp4Settings& settings, int frames) {
  const auto rgba = two_colour_image(settings.width, settings.height, kLeft, kRight, true);
  Mp4Encoder encoder(path.string(), settings);
  for (int i = 0; i < frames; ++i) encoder.add_frame_rgba(rgba.data(), settings.width * 4, false);
  EXPECT_EQ(encoder.frames_written(), frames);
  encoder.finish();
}

class Mp4EncoderTest : public ::testing::Test {
 protected:
  void SetUp() override { set_ffmpeg_log_verbose(false); }
};

TEST_F(Mp4EncoderTest, H264RoundTripKeepsSizeFramesDurationAndColours) {
  if (!have_libx264()) GTEST_SKIP() << "this FFmpeg has no libx264";
  const fs::path path = scratch_dir() / "halves.mp4";
  Mp4Settings settings;
  settings.width = 320;
  settings.height = 240;
  settings.fps = 12;
  encode_test_movie(path, settings, 24);

  const DecodedMovie movie = decode(path);
  EXPECT_EQ(movie.codec_id, AV_CODEC_ID_H264);
  EXPECT_EQ(movie.width, 320);
  EXPECT_EQ(movie.height, 240);
  EXPECT_EQ(movie.pixel_format, AV_PIX_FMT_YUV420P);
  EXPECT_EQ(movie.colorspace, AVCOL_SPC_BT709);
  EXPECT_EQ(movie.color_range, AVCOL_RANGE_MPEG);
  EXPECT_EQ(movie.frames, 24);
  EXPECT_NEAR(movie.container_duration_s, 2.0, 1.0 / 12);
  EXPECT_NEAR(movie.stream_duration_s, 2.0, 1.0 / 12);
  expect_colour_near(pixel(movie, 80, 120), kLeft, "left centre");
  expect_colour_near(pixel(movie, 240, 120), kRight, "right centre");
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST_F(Mp4EncoderTest, IndexComesBeforeMediaData) {
  if (!have_libx264()) GTEST_SKIP() << "this FFmpeg has no libx264";
  const fs::path path = scratch_dir() / "faststart.mp4";
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  encode_test_movie(path, settings, 10);

  const auto boxes = top_level_boxes(path);
  const auto moov = position(boxes, "moov"), mdat = position(boxes, "mdat");
  ASSERT_GE(moov, 0);
  ASSERT_GE(mdat, 0);
  EXPECT_LT(moov, mdat) << "moov after mdat: faststart was not applied";
}

TEST_F(Mp4EncoderTest, FlipRowsTurnsBottomUpInputUpright) {
  if (!have_libx264()) GTEST_SKIP() << "this FFmpeg has no libx264";
  const fs::path path = scratch_dir() / "flipped.mp4";
  Mp4Settings settings;
  settings.width = 128;
  settings.height = 96;
  settings.preset = "veryfast";
  // Rows bottom-up: the first rows in memory (kLeft) are the bottom of the picture.
  const auto rgba = two_colour_image(128, 96, kLeft, kRight, /*split_vertically=*/false);
  {
    Mp4Encoder encoder(path.string(), settings);
    for (int i = 0; i < 5; ++i) encoder.add_frame_rgba(rgba.data(), 128 * 4, true);
    encoder.finish();
  }
  const DecodedMovie movie = decode(path);
  ASSERT_EQ(movie.frames, 5);
  expect_colour_near(pixel(movie, 64, 24), kRight, "top");
  expect_colour_near(pixel(movie, 64, 72), kLeft, "bottom");
}

TEST_F(Mp4EncoderTest, BuiltInMpeg4EncoderWritesAPlayableMovie) {
  const fs::path path = scratch_dir() / "mpeg4.mp4";
  Mp4Settings settings;
  settings.width = 320;
  settings.height = 240;
  settings.fps = 12;
  settings.codec = "mpeg4";
  {
    const auto rgba = two_colour_image(320, 240, kLeft, kRight, true);
    Mp4Encoder encoder(path.string(), settings);
    EXPECT_EQ(encoder.encoder_name(), "mpeg4");
    for (int i = 0; i < 24; ++i) encoder.add_frame_rgba(rgba.data(), 320 * 4, false);
    encoder.finish();
  }
  const DecodedMovie movie = decode(path);
  EXPECT_EQ(movie.codec_id, AV_CODEC_ID_MPEG4);
  EXPECT_EQ(movie.width, 320);
  EXPECT_EQ(movie.height, 240);
  EXPECT_EQ(movie.pixel_format, AV_PIX_FMT_YUV420P);
  EXPECT_EQ(movie.frames, 24);
  EXPECT_NEAR(movie.container_duration_s, 2.0, 1.0 / 12);
  expect_colour_near(pixel(movie, 80, 120), kLeft, "left centre");
  expect_colour_near(pixel(movie, 240, 120), kRight, "right centre");
  const auto boxes = top_level_boxes(path);
  EXPECT_LT(position(boxes, "moov"), position(boxes, "mdat"));
}

TEST_F(Mp4EncoderTest, AutoPrefersLibx264) {
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  Mp4Encoder encoder((scratch_dir() / "auto.mp4").string(), settings);
  EXPECT_EQ(encoder.encoder_name(), have_libx264() ? "libx264" : "mpeg4 (fallback: no libx264)");
}

TEST_F(Mp4EncoderTest, YuvFramesAreEncodedAsGiven) {
  const fs::path path = scratch_dir() / "grey.mp4";
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  // Y = 126, neutral chroma: mid grey, (126 - 16) * 255 / 219 = 128 in full-range RGB.
  std::vector<std::uint8_t> y(64 * 48, 126), uv(32 * 24, 128);
  {
    Mp4Encoder encoder(path.string(), settings);
    for (int i = 0; i < 3; ++i)
      encoder.add_frame_yuv420p(y.data(), 64, uv.data(), 32, uv.data(), 32);
    encoder.finish();
  }
  const DecodedMovie movie = decode(path);
  EXPECT_EQ(movie.frames, 3);
  expect_colour_near(pixel(movie, 32, 24), Rgb{128, 128, 128}, "centre");
}

TEST_F(Mp4EncoderTest, UnfinishedMovieLeavesNoFile) {
  const fs::path path = scratch_dir() / "interrupted.mp4";
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  const auto rgba = two_colour_image(64, 48, kLeft, kRight, true);
  {
    Mp4Encoder encoder(path.string(), settings);
    for (int i = 0; i < 5; ++i) encoder.add_frame_rgba(rgba.data(), 64 * 4, false);
    // While encoding, only the .part file exists.
    EXPECT_TRUE(fs::exists(path.string() + ".part"));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
}

TEST_F(Mp4EncoderTest, UnwritablePathThrowsNamingIt) {
  const std::string path = (scratch_dir() / "no_such_dir" / "movie.mp4").string();
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  try {
    Mp4Encoder encoder(path, settings);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("mp4 " + path + ": ", 0), 0u) << message;
    EXPECT_NE(message.find("No such file or directory"), std::string::npos) << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(Mp4EncoderTest, OddSizeThrowsSayingGotAndExpected) {
  const std::string path = (scratch_dir() / "odd.mp4").string();
  Mp4Settings settings;
  settings.width = 321;
  settings.height = 240;
  try {
    Mp4Encoder encoder(path, settings);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("got 321x240"), std::string::npos) << message;
    EXPECT_NE(message.find("even"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(path + ".part"));
}

TEST_F(Mp4EncoderTest, BadSettingsThrow) {
  const std::string path = (scratch_dir() / "bad.mp4").string();
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  Mp4Settings bad_codec = settings;
  bad_codec.codec = "h265";
  EXPECT_THROW(Mp4Encoder(path, bad_codec), std::runtime_error);
  Mp4Settings bad_fps = settings;
  bad_fps.fps = 0;
  EXPECT_THROW(Mp4Encoder(path, bad_fps), std::runtime_error);
  Mp4Settings bad_crf = settings;
  bad_crf.crf = 52;
  EXPECT_THROW(Mp4Encoder(path, bad_crf), std::runtime_error);
  if (have_libx264()) {
    Mp4Settings bad_preset = settings;
    bad_preset.preset = "fastest";
    try {
      Mp4Encoder encoder(path, bad_preset);
      FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("\"fastest\""), std::string::npos) << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(path + ".part"));
}

TEST_F(Mp4EncoderTest, MisuseThrows) {
  const std::string path = (scratch_dir() / "misuse.mp4").string();
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  const auto rgba = two_colour_image(64, 48, kLeft, kRight, true);
  Mp4Encoder encoder(path, settings);
  EXPECT_THROW(encoder.finish(), std::runtime_error);  // no frames yet
  EXPECT_THROW(encoder.add_frame_rgba(rgba.data(), 63 * 4, false), std::runtime_error);
  EXPECT_THROW(encoder.add_frame_rgba(nullptr, 64 * 4, false), std::runtime_error);
  encoder.add_frame_rgba(rgba.data(), 64 * 4, false);
  encoder.finish();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_THROW(encoder.add_frame_rgba(rgba.data(), 64 * 4, false), std::runtime_error);
}

TEST_F(Mp4EncoderTest, MovedEncoderFinishesTheSameMovie) {
  const fs::path path = scratch_dir() / "moved.mp4";
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  const auto rgba = two_colour_image(64, 48, kLeft, kRight, true);
  Mp4Encoder first(path.string(), settings);
  first.add_frame_rgba(rgba.data(), 64 * 4, false);
  Mp4Encoder second = std::move(first);
  second.add_frame_rgba(rgba.data(), 64 * 4, false);
  EXPECT_EQ(second.frames_written(), 2);
  second.finish();
  EXPECT_EQ(decode(path).frames, 2);
}

TEST_F(Mp4EncoderTest, PathWithColonIsAPlainFile) {
  // Relative, so FFmpeg would read "run" as a protocol name without the "file:" prefix.
  const fs::path dir = scratch_dir();
  const fs::path previous = fs::current_path();
  fs::current_path(dir);
  Mp4Settings settings;
  settings.width = 64;
  settings.height = 48;
  settings.codec = "auto";
  const auto rgba = two_colour_image(64, 48, kLeft, kRight, true);
  try {
    Mp4Encoder encoder("run:1.mp4", settings);
    encoder.add_frame_rgba(rgba.data(), 64 * 4, false);
    encoder.finish();
  } catch (...) {
    fs::current_path(previous);
    throw;
  }
  fs::current_path(previous);
  EXPECT_TRUE(fs::exists(dir / "run:1.mp4"));
}

}  // namespace
}  // namespace floc
