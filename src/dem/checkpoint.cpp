// Checkpoint framing, CRC-32 and the reader's errors (see checkpoint.hpp).

#include "checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "screwflow/case/case_io.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "version.hpp"

namespace screwflow::dem {

namespace {

constexpr char kMagic[8] = {'S', 'F', 'D', 'E', 'M', 'C', 'K', '1'};
constexpr std::size_t kPrefix = 8 + sizeof(std::uint32_t) + sizeof(std::uint64_t);
constexpr std::size_t kTrailer = sizeof(std::uint32_t);

// The byte-wise table of the reflected CRC-32 polynomial 0xEDB88320: entry b is the CRC register
// after shifting the byte b through eight rounds of "shift right, xor the polynomial if bit 0 was
// set".
std::array<std::uint32_t, 256> make_table() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t c = b;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[b] = c;
  }
  return t;
}

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

[[noreturn]] void bad(const std::string& path, const std::string& rule) {
  throw InputError(path, "", "", rule);
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) {
  static const std::array<std::uint32_t, 256> table = make_table();
  const auto* b = static_cast<const unsigned char*>(data);
  std::uint32_t c = crc ^ 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) c = table[(c ^ b[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void ByteReader::fail(const std::string& what) const {
  bad(source_, "checkpoint " + what);
}

void write_checkpoint_file(const std::string& path,
                           const std::function<void(ByteWriter&)>& write_payload) {
  ByteWriter count = ByteWriter::counter();
  write_payload(count);
  const std::uint64_t length = count.size();
  write_file_atomic(path, [&](const ChunkSink& sink) {
    ByteWriter w = ByteWriter::streamed(sink);
    w.put(kMagic);
    w.put(kCheckpointVersion);
    w.put(length);
    write_payload(w);
    if (w.size() != kPrefix + length)
      throw std::logic_error("checkpoint payload of " + std::to_string(w.size() - kPrefix) +
                             " bytes, counted " + std::to_string(length));
    w.flush();
    const std::uint32_t crc = w.crc();
    sink(std::string_view(reinterpret_cast<const char*>(&crc), sizeof crc));
  });
}

void write_checkpoint_file(const std::string& path, const std::vector<unsigned char>& payload) {
  write_checkpoint_file(path, [&](ByteWriter& w) { w.put_bytes(payload.data(), payload.size()); });
}

std::vector<unsigned char> read_checkpoint_file(const std::string& path, std::size_t max_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT || e == ENOTDIR) bad(path, "no checkpoint there (the file does not exist)");
    throw std::runtime_error("cannot read '" + path + "': " + std::strerror(e));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0)
    throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) bad(path, "is not a regular file, so not a screwflow dem checkpoint");
  const auto size = static_cast<std::size_t>(st.st_size);
  if (size > max_bytes)
    bad(path, "checkpoint of " + std::to_string(size) + " bytes is larger than this case's " +
                  std::to_string(max_bytes) + " bytes at most");
  // Up to n bytes into p, fewer only at the end of the file.
  auto read_into = [&](unsigned char* p, std::size_t n) {
    std::size_t got = 0;
    while (got < n) {
      const ssize_t k = ::read(fd, p + got, n - got);
      if (k < 0 && errno == EINTR) continue;
      if (k < 0) throw std::runtime_error("cannot read '" + path + "': " + std::strerror(errno));
      if (k == 0) break;
      got += static_cast<std::size_t>(k);
    }
    return got;
  };

  // The frame's prefix, then the payload straight into the buffer returned (no copy, no move),
  // then the CRC-32.
  unsigned char head[kPrefix];
  const std::size_t got_head = read_into(head, std::min(size, kPrefix));
  if (got_head < 8 || std::memcmp(head, kMagic, 8) != 0)
    bad(path, "is not a screwflow dem checkpoint");
  if (got_head < kPrefix || size < kPrefix + kTrailer)
    bad(path, "checkpoint is truncated (" + std::to_string(size) + " bytes)");
  std::uint32_t version = 0;
  std::uint64_t length = 0;
  std::memcpy(&version, head + 8, sizeof version);
  std::memcpy(&length, head + 8 + sizeof version, sizeof length);
  if (version != kCheckpointVersion)
    throw InputError(path, "checkpoint version", std::to_string(version),
                     "was written by another version of screwflow dem (" +
                         std::to_string(kCheckpointVersion) + " expected)");
  auto short_file = [&](std::size_t got) {
    bad(path, "checkpoint is truncated or corrupt (" + std::to_string(got) + " bytes; its header " +
                  "promises " + std::to_string(length) + " bytes of state, the file holds " +
                  std::to_string(got - kPrefix - std::min(got - kPrefix, kTrailer)) + ")");
  };
  if (length != size - kPrefix - kTrailer) short_file(size);
  std::vector<unsigned char> payload(static_cast<std::size_t>(length));
  const std::size_t got_payload = read_into(payload.data(), payload.size());
  unsigned char tail[kTrailer];
  const std::size_t got_tail = got_payload < payload.size() ? 0 : read_into(tail, kTrailer);
  if (got_payload < payload.size() || got_tail < kTrailer)
    short_file(kPrefix + got_payload + got_tail);  // the file shrank while being read
  std::uint32_t stored = 0;
  std::memcpy(&stored, tail, sizeof stored);
  const std::uint32_t computed = crc32(payload.data(), payload.size(), crc32(head, kPrefix));
  if (stored != computed)
    bad(path,
        "checkpoint is corrupt (CRC-32 " + hex32(computed) + ", " + hex32(stored) + " stored)");
  return payload;
}

}  // namespace screwflow::dem
