#pragma once
// Checkpoint files: named sections of bytes (the job, the source's state, each sink's
// position), with a checksum, written atomically (a temporary file, fsync, rename, fsync of
// the directory) so that a crash at any moment leaves the previous checkpoint intact.

#include <map>
#include <stdexcept>
#include <string>

#include "util/one_line.h"

namespace floc {

/// A checkpoint that cannot be read; what() is one line naming the file.
class CheckpointError : public std::runtime_error {
 public:
  explicit CheckpointError(const std::string& what) : std::runtime_error(one_line(what)) {}
};

using CheckpointSections = std::map<std::string, std::string>;

/// Writes `sections` to `path` atomically. Throws std::runtime_error naming the file.
void write_checkpoint(const std::string& path, const CheckpointSections& sections);

/// Reads a checkpoint written by write_checkpoint. Throws CheckpointError.
CheckpointSections read_checkpoint(const std::string& path);

/// fsync() of an open file descriptor's data, and of a directory entry; throw on failure.
void sync_file(int fd, const std::string& name);
void sync_directory(const std::string& dir);
/// Makes every file written on the filesystem of `dir` durable (syncfs): before a
/// checkpoint that points into them.
void sync_filesystem(const std::string& dir);

}  // namespace floc
