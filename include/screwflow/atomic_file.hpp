#pragma once
// Writing output files so that a reader never sees half of one: the content goes to a temporary
// file in the same directory, is flushed, and is renamed over the target (rename(2) is atomic on
// POSIX).

#include <string>
#include <string_view>

namespace screwflow {

// Writes content to path atomically. Throws std::runtime_error naming the path and the OS error.
void write_file_atomic(const std::string& path, std::string_view content);

// Creates a directory (and parents) if missing; throws std::runtime_error if it cannot be created
// or is not writable.
void ensure_writable_directory(const std::string& dir);

}  // namespace screwflow
