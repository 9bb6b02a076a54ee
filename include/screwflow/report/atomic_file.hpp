#pragma once
// Writing output files so that a reader never sees half of one: the content goes to a temporary
// file in the same directory, is flushed, and is renamed over the target (rename(2) is atomic on
// POSIX).
//
// What an output path may name (the same rule for every --out, --csv, --plot, --script):
// - nothing yet, or a regular file: written atomically (temporary file beside it, renamed over it;
//   an existing file keeps its permission bits);
// - a symbolic link: followed (up to 40 links); the file it points to is written atomically beside
//   it, the link stays a link;
// - a FIFO or a character device (a pipe, /dev/null, a terminal): written through, like stdout;
// - a directory, a socket or a block device: refused (InputError, exit status 2).
// A write that fails (disk full, I/O error) throws std::runtime_error naming the path and the OS
// error (exit status 1) and leaves no temporary file and no partial target.

#include <functional>
#include <string>
#include <string_view>

namespace screwflow {

enum class OutputKind {
  regular,  // absent or a regular file: written atomically
  stream,   // FIFO or character device: written through
};

struct OutputTarget {
  std::string path;  // after following symbolic links
  OutputKind kind = OutputKind::regular;
};

// Follows symbolic links and classifies the target. Throws InputError (screwflow/case/case_io.hpp) for
// a directory, socket or block device, a symlink loop, an over-long path, a missing or unwritable
// directory.
OutputTarget resolve_output_target(const std::string& path);

// Writes content to path as the rule above says. Throws InputError for a target that may not be
// written, std::runtime_error naming the path and the OS error if writing fails.
void write_file_atomic(const std::string& path, std::string_view content);

// The same for content made in pieces (too large to hold twice in memory): produce(sink) calls
// sink(chunk) for each piece in order. If produce throws, nothing is written (no temporary file, no
// partial target; a FIFO has received what came before) and the exception propagates.
using ChunkSink = std::function<void(std::string_view)>;
using ChunkProducer = std::function<void(const ChunkSink&)>;
void write_file_atomic(const std::string& path, const ChunkProducer& produce);

// Creates a directory (and parents) if missing; throws std::runtime_error if it cannot be created
// or is not writable.
void ensure_writable_directory(const std::string& dir);

// A result directory that appears whole or not at all. Files are written into a hidden sibling
// directory (staging(), "<parent>/.<name>.partial.<pid>"); commit() renames it to the target. The
// destructor (and SIGINT/SIGTERM, see interrupt.hpp) removes the staging directory if commit() was
// not reached, so an interrupted or failed run leaves nothing. The target must not exist or be an
// empty directory; with replace = true a non-empty directory that holds marker (a file name, e.g.
// "summary.json": the result of an earlier run) is replaced as a whole, atomically
// (renameat2(RENAME_EXCHANGE), then the old one is removed). Anything else throws InputError
// (exit 2) from the constructor, before any work is done.
class StagedDirectory {
 public:
  StagedDirectory(const std::string& target, const std::string& marker, bool replace);
  ~StagedDirectory();
  StagedDirectory(const StagedDirectory&) = delete;
  StagedDirectory& operator=(const StagedDirectory&) = delete;

  const std::string& staging() const { return staging_; }
  const std::string& target() const { return target_; }
  // fsyncs the staged files and renames the directory into place. Throws std::runtime_error.
  void commit();

 private:
  std::string target_, staging_, marker_;
  bool replace_ = false, committed_ = false;
};

// Removes a directory tree; never throws (for clean-up).
void remove_tree_quietly(const std::string& dir) noexcept;

}  // namespace screwflow
