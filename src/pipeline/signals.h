#pragma once
// SIGINT/SIGTERM: ask the running job to stop cleanly at the next check.

namespace floc {

/// Installs the handlers (idempotent), and ignores SIGXFSZ (writes past a file-size limit
/// then fail with EFBIG, reported like any write error).
void install_stop_handlers();
/// True once SIGINT or SIGTERM arrived. A second signal exits at once (128 + signal).
bool stop_requested();

}  // namespace floc
