// Reading input files with limits: regular files only (a FIFO, a device such as /dev/zero or a
// directory is refused), below a size limit (include/screwflow/case/case_io.hpp).

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <string>
#include <string_view>
#include <system_error>

#include "screwflow/case/case_io.hpp"

namespace screwflow {

namespace {

std::string os_message(int err) {
  return std::error_code(err, std::generic_category()).message();
}

std::string size_text(std::size_t bytes) {
  if (bytes % (std::size_t{1} << 30) == 0) return std::to_string(bytes >> 30) + " GiB";
  if (bytes % (std::size_t{1} << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

[[noreturn]] void refuse(const std::string& path, const std::string& what, const std::string& why) {
  throw InputError(path, "", "", "cannot read " + what + ": " + why);
}

std::string too_large(const std::string& what, std::size_t max_bytes) {
  return "larger than the limit of " + size_text(max_bytes) + " for a " + what;
}

// Opens path for reading without blocking (a FIFO would wait for a writer) and checks the kind
// and size of what it names.
int open_checked(const std::string& path, std::size_t max_bytes, const std::string& what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT) refuse(path, what, "no such file");
    refuse(path, what, os_message(e));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    refuse(path, what, os_message(e));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    refuse(path, what,
           S_ISDIR(st.st_mode)                          ? "it is a directory"
           : S_ISFIFO(st.st_mode)                       ? "it is a FIFO, not a regular file"
           : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "it is a device, not a regular file"
                                                        : "it is not a regular file");
  }
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    ::close(fd);
    refuse(path, what, too_large(what, max_bytes));
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

std::string read_limited(int fd, const std::string& path, std::size_t max_bytes,
                         const std::string& what) {
  std::string s;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      refuse(path, what, os_message(errno));
    }
    if (n == 0) break;
    if (s.size() + static_cast<std::size_t>(n) > max_bytes)
      refuse(path, what, too_large(what, max_bytes));
    s.append(buf, static_cast<std::size_t>(n));
  }
  return s;
}

}  // namespace

std::string read_input_file(const std::string& path, std::size_t max_bytes,
                            const std::string& what) {
  if (path == "-") return read_limited(STDIN_FILENO, kStdinSource, max_bytes, what);
  if (path.empty()) refuse("(empty file name)", what, "no file named");
  const int fd = open_checked(path, max_bytes, what);
  struct Close {
    int fd;
    ~Close() { ::close(fd); }
  } close{fd};
  return read_limited(fd, path, max_bytes, what);
}

void check_input_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  if (path.empty()) refuse("(empty file name)", what, "no file named");
  ::close(open_checked(path, max_bytes, what));
}

// Counts the dots of each run of key text outside strings and comments: a run ends at '=', a
// bracket, a brace, a comma or a line end, so a value's numbers (one dot each) never add up.
void check_toml_nesting(std::string_view text, const std::string& source) {
  std::size_t dots = 0, line = 1, start = 0;  // start: where the run of key text began
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char ch = text[i];
    if (ch == '\n') {
      ++line;
      dots = 0;
      start = i + 1;
    } else if (ch == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (ch == '"' || ch == '\'') {
      const bool basic = ch == '"';
      const bool multi = i + 2 < n && text[i + 1] == ch && text[i + 2] == ch;
      std::size_t j = i + (multi ? 3 : 1);
      for (; j < n; ++j) {
        if (basic && text[j] == '\\') {
          if (j + 1 < n && text[j + 1] == '\n') ++line;
          ++j;
        } else if (text[j] == '\n') {
          ++line;
          if (!multi) break;  // an unclosed string: the parser reports it
        } else if (text[j] == ch &&
                   (!multi || (j + 2 < n && text[j + 1] == ch && text[j + 2] == ch))) {
          if (multi) j += 2;
          break;
        }
      }
      if (j < n && text[j] == '\n') {
        dots = 0;
        start = j + 1;
      }
      i = j;
    } else if (ch == '.') {
      if (++dots >= kMaxTomlKeyParts) {
        // The key's first 40 characters (of printable ASCII; the rest would be a long line).
        std::string key;
        for (std::size_t k = start; k < n && key.size() < 40; ++k) {
          const unsigned char c = static_cast<unsigned char>(text[k]);
          if (c == '\n' || c == '=') break;
          if (c == ' ' && key.empty()) continue;
          key += c >= 0x20 && c < 0x7f ? static_cast<char>(c) : '?';
        }
        throw InputError(source, key + "...", "(a key)",
                         "malformed TOML at line " + std::to_string(line) +
                             ": a key or table name of more than " +
                             std::to_string(kMaxTomlKeyParts) + " dotted parts");
      }
    } else if (ch == '=' || ch == '[' || ch == ']' || ch == '{' || ch == '}' || ch == ',') {
      dots = 0;
      start = i + 1;
    }
  }
}

}  // namespace screwflow
