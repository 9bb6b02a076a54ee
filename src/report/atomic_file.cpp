#include "screwflow/report/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

#include "screwflow/case/case_io.hpp"
#include "screwflow/report/interrupt.hpp"
#include "sigpipe.hpp"

namespace screwflow {

namespace fs = std::filesystem;

namespace {

std::string os_message(int err) {
  return std::error_code(err, std::generic_category()).message();
}

std::runtime_error os_error(const std::string& what, const std::string& path, int err) {
  return std::runtime_error(what + " '" + path + "': " + os_message(err));
}

[[noreturn]] void bad_target(const std::string& path, const std::string& rule) {
  throw InputError(path, "", "", rule);
}

std::string parent_of(const std::string& p) {
  const fs::path parent = fs::path(p).parent_path();
  return parent.empty() ? std::string(".") : parent.string();
}

// Follows symbolic links of the last component (up to 40). Returns the final path and fills st
// (exists = false when it names nothing). Throws InputError for a loop or an unusable path.
std::string follow_links(const std::string& path, struct stat& st, bool& exists) {
  std::string p = path;
  for (int hops = 0; hops <= 40; ++hops) {
    if (::lstat(p.c_str(), &st) != 0) {
      const int e = errno;
      if (e == ENOENT) {
        exists = false;
        return p;
      }
      bad_target(path, "cannot be written: " + os_message(e));
    }
    if (!S_ISLNK(st.st_mode)) {
      exists = true;
      return p;
    }
    std::error_code ec;
    const fs::path to = fs::read_symlink(p, ec);
    if (ec) bad_target(path, "cannot be written: " + ec.message());
    p = to.is_absolute() ? to.string() : (fs::path(parent_of(p)) / to).string();
  }
  bad_target(path, "cannot be written: " + os_message(ELOOP));
}

void require_writable_directory(const std::string& path, const std::string& dir) {
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0) {
    const int e = errno;
    if (e == ENOENT) bad_target(path, "cannot be written: directory '" + dir + "' does not exist");
    bad_target(path, "cannot be written: directory '" + dir + "': " + os_message(e));
  }
  if (!S_ISDIR(st.st_mode)) bad_target(path, "cannot be written: '" + dir + "' is not a directory");
  if (::access(dir.c_str(), W_OK) != 0)
    bad_target(path, "cannot be written: directory '" + dir + "' is not writable");
}

// Writes all of content to fd; returns 0 or the errno of the failure.
int write_all(int fd, std::string_view content) {
  detail::SigpipeGuard guard;
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t n = ::write(fd, content.data() + done, content.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

// Hands produce() a sink that writes each chunk to fd; returns 0 or the errno of the first failure,
// at which produce() is stopped (the sink throws a private exception caught here). Any other
// exception of produce() propagates.
int write_chunks(int fd, const ChunkProducer& produce) {
  struct Failed {};
  int e = 0;
  try {
    produce([&](std::string_view chunk) {
      e = write_all(fd, chunk);
      if (e != 0) throw Failed{};
    });
  } catch (const Failed&) {
  }
  return e;
}

void write_through(const std::string& path, const std::string& resolved,
                   const ChunkProducer& produce) {
  const int fd = ::open(resolved.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw os_error("cannot write", path, errno);
  struct Closer {
    int fd;
    ~Closer() {
      if (fd >= 0) ::close(fd);
    }
  } closer{fd};
  const int e = write_chunks(fd, produce);
  closer.fd = -1;
  const int c = ::close(fd) == 0 ? 0 : errno;
  if (e != 0 || (c != 0 && c != EINTR)) throw os_error("cannot write", path, e != 0 ? e : c);
}

std::atomic<unsigned> g_counter{0};

std::string temporary_name(const std::string& dir, const std::string& base, const char* kind) {
  // Bounded, so that a long file name still leaves room for the suffix (NAME_MAX = 255).
  const std::string stem = base.size() > 120 ? base.substr(0, 120) : base;
  return (fs::path(dir) / ("." + stem + "." + kind + "." + std::to_string(::getpid()) + "." +
                           std::to_string(g_counter.fetch_add(1))))
      .string();
}

void fsync_directory(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);  // durability of the rename; a failure here is not a failed write
  ::close(fd);
}

}  // namespace

OutputTarget resolve_output_target(const std::string& path) {
  if (path.empty()) bad_target("(output)", "an output file name must not be empty");
  OutputTarget t;
  // /dev/stdout, /dev/fd/N and /proc/self/fd/N of a pipe or terminal are links to 'pipe:[N]' or a
  // device that only the kernel resolves: what the whole path names (stat follows the links) is
  // written through under the name given.
  struct stat whole {};
  if (::stat(path.c_str(), &whole) == 0 && (S_ISFIFO(whole.st_mode) || S_ISCHR(whole.st_mode))) {
    if (::access(path.c_str(), W_OK) != 0) bad_target(path, "cannot be written: not writable");
    t.path = path;
    t.kind = OutputKind::stream;
    return t;
  }
  struct stat st {};
  bool exists = false;
  t.path = follow_links(path, st, exists);
  if (!exists) {
    require_writable_directory(path, parent_of(t.path));
    return t;
  }
  if (S_ISREG(st.st_mode)) {
    require_writable_directory(path, parent_of(t.path));
    return t;
  }
  if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) {
    if (::access(t.path.c_str(), W_OK) != 0) bad_target(path, "cannot be written: not writable");
    t.kind = OutputKind::stream;
    return t;
  }
  if (S_ISDIR(st.st_mode)) bad_target(path, "is a directory (an output file cannot replace it)");
  if (S_ISSOCK(st.st_mode)) bad_target(path, "is a socket (output files are not sent to sockets)");
  if (S_ISBLK(st.st_mode))
    bad_target(path, "is a block device (output files are not written onto devices)");
  bad_target(path, "is not a regular file, FIFO or character device");
}

void write_file_atomic(const std::string& path, std::string_view content) {
  write_file_atomic(path, [content](const ChunkSink& sink) { sink(content); });
}

void write_file_atomic(const std::string& path, const ChunkProducer& produce) {
  const OutputTarget t = resolve_output_target(path);
  if (t.kind == OutputKind::stream) {
    write_through(path, t.path, produce);
    return;
  }
  const std::string dir = parent_of(t.path);
  const std::string tmp = temporary_name(dir, fs::path(t.path).filename().string(), "tmp");
  struct stat old {};
  const bool replacing = ::stat(t.path.c_str(), &old) == 0 && S_ISREG(old.st_mode);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throw os_error("cannot write", path, errno);
  detail::set_pending_temporary(tmp.c_str());
  struct Clear {
    ~Clear() { detail::set_pending_temporary(nullptr); }
  } clear;
  int e = 0;
  if (replacing) ::fchmod(fd, old.st_mode & 07777);  // keeps the target's permissions
  try {
    e = write_chunks(fd, produce);
  } catch (...) {  // the producer failed: no temporary left behind
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (e == 0 && ::fsync(fd) != 0) e = errno;
  if (::close(fd) != 0 && e == 0 && errno != EINTR) e = errno;
  if (e == 0 && std::rename(tmp.c_str(), t.path.c_str()) != 0) {
    e = errno;
    ::unlink(tmp.c_str());
    throw os_error("cannot rename into place", path, e);
  }
  if (e != 0) {
    ::unlink(tmp.c_str());
    throw os_error("cannot write", path, e);
  }
  fsync_directory(dir);
}

void ensure_writable_directory(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create directory '" + dir + "': " + ec.message());
  if (!std::filesystem::is_directory(dir))
    throw std::runtime_error("'" + dir + "' exists and is not a directory");
  if (::access(dir.c_str(), W_OK) != 0) throw os_error("cannot write into directory", dir, errno);
}

void remove_tree_quietly(const std::string& dir) noexcept {
  std::error_code ec;
  fs::remove_all(dir, ec);
}

namespace {
bool directory_is_empty(const std::string& dir) {
  std::error_code ec;
  return fs::directory_iterator(dir, ec) == fs::directory_iterator() && !ec;
}

int fsync_tree(const std::string& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const int fd = ::open(it->path().c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return errno;
    const int e = ::fsync(fd) == 0 ? 0 : errno;
    ::close(fd);
    if (e != 0) return e;
  }
  return ec ? ec.value() : 0;
}
}  // namespace

StagedDirectory::StagedDirectory(const std::string& target, const std::string& marker, bool replace)
    : marker_(marker), replace_(replace) {
  if (target.empty()) bad_target("(output)", "an output directory name must not be empty");
  struct stat st {};
  bool exists = false;
  target_ = follow_links(target, st, exists);
  // "dir/" names dir.
  while (target_.size() > 1 && target_.back() == '/') target_.pop_back();
  if (exists) {
    if (!S_ISDIR(st.st_mode)) bad_target(target, "exists and is not a directory");
    if (!directory_is_empty(target_)) {
      const bool earlier = !marker_.empty() && fs::exists(fs::path(target_) / marker_);
      if (!earlier)
        bad_target(target, "is not empty and holds no earlier result (" + marker_ +
                               "): choose a new or empty directory");
      if (!replace_)
        bad_target(target, "holds an earlier result (" + marker_ +
                               "): remove it, choose another directory, or replace it with "
                               "--force");
    }
  }
  const std::string parent = parent_of(target_);
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) bad_target(target, "cannot be created: " + ec.message());
  require_writable_directory(target, parent);
  staging_ = temporary_name(parent, fs::path(target_).filename().string(), "partial");
  if (::mkdir(staging_.c_str(), 0777) != 0) throw os_error("cannot create", staging_, errno);
  detail::set_pending_directory(staging_.c_str());
}

StagedDirectory::~StagedDirectory() {
  if (committed_) return;
  remove_tree_quietly(staging_);
  detail::set_pending_directory(nullptr);
}

void StagedDirectory::commit() {
  if (committed_) return;
  if (const int e = fsync_tree(staging_)) throw os_error("cannot write", target_, e);
  struct stat st {};
  const bool exists = ::stat(target_.c_str(), &st) == 0;
  if (!exists || directory_is_empty(target_)) {
    if (std::rename(staging_.c_str(), target_.c_str()) != 0)
      throw os_error("cannot rename into place", target_, errno);
  } else {
    if (!replace_) bad_target(target_, "was filled by someone else while this run wrote it");
    // Swap the new directory with the old one, then remove the old one (now at staging_).
    if (::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) != 0) {
      const int e = errno;
      if (e != EINVAL && e != ENOSYS) throw os_error("cannot replace", target_, e);
      // No atomic exchange on this file system: move the old one aside first.
      const std::string old =
          temporary_name(parent_of(target_), fs::path(target_).filename().string(), "old");
      if (std::rename(target_.c_str(), old.c_str()) != 0)
        throw os_error("cannot replace", target_, errno);
      if (std::rename(staging_.c_str(), target_.c_str()) != 0) {
        const int e2 = errno;
        std::rename(old.c_str(), target_.c_str());
        throw os_error("cannot rename into place", target_, e2);
      }
      remove_tree_quietly(old);
    } else {
      remove_tree_quietly(staging_);
    }
  }
  committed_ = true;
  detail::set_pending_directory(nullptr);
  fsync_directory(parent_of(target_));
}

}  // namespace screwflow
