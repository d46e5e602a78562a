#pragma once
// Output directories and files that are never half-written.

#include <stdexcept>
#include <string>

namespace floc {

/// Thrown for output directories that cannot be used (exit 2, bad input); what() is one
/// line naming the path. Failures while writing are std::runtime_error (exit 1).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Creates `dir` (and parents) when missing. An existing non-empty `dir` is refused unless
/// `force`. Checks the directory is writable. Throws OutputError.
void prepare_output_dir(const std::string& dir, bool force);

/// Writes `text` to `path` through `path.part` and a rename. Throws std::runtime_error (a
/// write failure is the environment's: exit 1).
void write_file_atomic(const std::string& path, const std::string& text);

/// Writes `text` to `path` readable and writable by this user only (mode 0600, whatever the
/// umask), atomically: into a new file beside it (mkstemp: O_EXCL, so nothing planted there
/// is followed), flushed to disk, then renamed onto `path` (a symlink at `path` is replaced,
/// its target untouched). For secrets: floc serve's --url-file holds the token. Throws
/// std::runtime_error naming the path.
void write_private_file_atomic(const std::string& path, const std::string& text);

}  // namespace floc
