#include "screwflow/atomic_file.hpp"

#include "screwflow/interrupt.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace screwflow {

namespace {
std::runtime_error os_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}
}  // namespace

void write_file_atomic(const std::string& path, std::string_view content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  detail::set_pending_temporary(tmp.c_str());
  struct Clear {
    ~Clear() { detail::set_pending_temporary(nullptr); }
  } clear;
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw os_error("cannot write", path);
  const bool ok = std::fwrite(content.data(), 1, content.size(), f) == content.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int saved = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    errno = saved;
    throw os_error("cannot write", path);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    std::remove(tmp.c_str());
    errno = e;
    throw os_error("cannot rename into place", path);
  }
}

void ensure_writable_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + dir + "': " + ec.message());
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error("'" + dir + "' exists and is not a directory");
  if (::access(dir.c_str(), W_OK) != 0) throw os_error("cannot write into directory", dir);
}

}  // namespace screwflow
