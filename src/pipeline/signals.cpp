#include "pipeline/signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

namespace floc {

namespace {
// Lock-free, so safe in a handler, and read by every thread of the job.
std::atomic<int> g_stop{0};
static_assert(std::atomic<int>::is_always_lock_free);
extern "C" void on_stop_signal(int signal) {
  // The first signal asks the job to stop cleanly (finish the movie, checkpoint, run.json);
  // a second one, while that is under way, exits at once.
  if (g_stop) {
    static const char kMessage[] = "floc: second signal: exiting at once\n";
    const ssize_t ignored = ::write(STDERR_FILENO, kMessage, sizeof kMessage - 1);
    (void)ignored;
    ::_exit(128 + signal);
  }
  g_stop = 1;
}
}  // namespace

void install_stop_handlers() {
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  // A file-size limit (ulimit -f) would kill the process mid-write; ignored, the write
  // fails with EFBIG instead and the job stops with an error naming the file.
  std::signal(SIGXFSZ, SIG_IGN);
}

bool stop_requested() {
  return g_stop != 0;
}

}  // namespace floc
