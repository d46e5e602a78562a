#pragma once
// Runs the real floc binary and captures its exit code and output.

#include "record/ffmpeg_ptr.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

namespace floc::test {

struct Result {
  int code;
  std::string out;  // stdout and stderr together
};

/// floc with `env` (NAME=VALUE ...) in its environment.
inline Result floc_env(const std::string& env, const std::string& args) {
  const std::string cmd = "env " + env + " " + std::string(FLOC_EXE) + " " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), out};
}

inline Result floc(const std::string& args) {
  return floc_env("", args);
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A file's bytes ("" if it cannot be read), to compare outputs byte for byte.
inline std::string read_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh scratch directory under the build tree.
inline std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::path(FLOC_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir.parent_path());
  return dir;
}

/// floc ARGS in the background (stdout and stderr to `log`): once `ready` exists (waiting at
/// most a minute for it) and `after` more has passed, it gets `sig`. Returns its exit code,
/// 128 + the signal when the signal killed it. The runs this interrupts are long (they
/// would take minutes), so a busy machine only delays the signal.
inline int floc_interrupted(const std::string& args, const std::filesystem::path& ready,
                            int sig = SIGINT,
                            std::chrono::milliseconds after = std::chrono::milliseconds(300),
                            const std::filesystem::path& log = "/dev/null") {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd =
        "exec " + std::string(FLOC_EXE) + " " + args + " >" + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), nullptr);
    _exit(127);
  }
  for (int i = 0; i < 12000 && !std::filesystem::exists(ready); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  std::this_thread::sleep_for(after);
  kill(pid, sig);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

inline std::string scene_path(const std::string& name) {
  return std::string(FLOC_SOURCE_DIR) + "/scenes/" + name;
}

// Video packets in an MP4 (one per frame for H.264), or -1 if it does not open.
inline int movie_frames(const std::filesystem::path& p) {
  AVFormatContext* opened = nullptr;
  if (avformat_open_input(&opened, p.c_str(), nullptr, nullptr) < 0) return -1;
  const AvInputPtr f(opened);
  if (avformat_find_stream_info(f.get(), nullptr) < 0) return -1;
  const int video = av_find_best_stream(f.get(), AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  const AvPacketPtr pkt(av_packet_alloc());
  int frames = 0;
  while (av_read_frame(f.get(), pkt.get()) >= 0) {
    frames += pkt->stream_index == video;
    av_packet_unref(pkt.get());
  }
  return frames;
}

}  // namespace floc::test
