#pragma once
// The one codec of screwflow dem checkpoints: a byte writer and a bounds-checked reader for the
// run's header and the system's state, and the file framing with its integrity check.
//
// File layout (host byte order, as written):
//   magic "SFDEMCK1" (8 bytes) | version u32 | payload length u64 | payload | CRC-32 u32
// The CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial value and final xor 0xFFFFFFFF,
// the same value as zlib's crc32()) covers every byte before it. A file that is not a regular file,
// has another magic, version or length, or whose CRC-32 differs is bad input naming the file
// (InputError), before anything of it is used.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "screwflow/report/atomic_file.hpp"

namespace screwflow::dem {

// CRC-32 of n bytes, continuing from crc (0 to start).
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0);

// Writes values as their bytes. Three modes: into memory (the default; bytes()), counting only
// (counter(): size() without storing), or streamed (streamed(sink): handed to sink in chunks of up
// to kChunk bytes, large arrays directly, with the CRC-32 of everything kept; flush() hands over
// the rest). Streaming lets a checkpoint of a large system be written without a copy of it.
class ByteWriter {
 public:
  using Sink = ChunkSink;  // the atomic writer's (screwflow/report/atomic_file.hpp)
  static constexpr std::size_t kChunk = std::size_t{1} << 20;

  ByteWriter() = default;
  // Move-only: a streamed writer points at its sink.
  ByteWriter(const ByteWriter&) = delete;
  ByteWriter& operator=(const ByteWriter&) = delete;
  ByteWriter(ByteWriter&&) = default;
  ByteWriter& operator=(ByteWriter&&) = default;
  static ByteWriter counter() {
    ByteWriter w;
    w.mode_ = Mode::count;
    return w;
  }
  static ByteWriter streamed(const Sink& sink) {
    ByteWriter w;
    w.mode_ = Mode::stream;
    w.sink_ = &sink;
    return w;
  }

  template <class T>
  void put(const T& v) {
    append(&v, sizeof(T));
  }
  template <class T>
  void put_vec(const T* data, std::size_t n) {
    put(static_cast<std::uint64_t>(n));
    append(data, n * sizeof(T));
  }
  template <class T>
  void put_vec(const std::vector<T>& v) {
    put_vec(v.data(), v.size());
  }
  void put_bytes(const void* data, std::size_t n) { append(data, n); }

  const std::vector<unsigned char>& bytes() const { return out_; }
  std::uint64_t size() const { return size_; }
  // Streamed mode: the CRC-32 of every byte handed over so far (call flush() first).
  std::uint32_t crc() const { return crc_; }
  void flush() {
    if (mode_ != Mode::stream || out_.empty()) return;
    hand_over(out_.data(), out_.size());
    out_.clear();
  }

 private:
  enum class Mode { memory, count, stream };
  void append(const void* data, std::size_t n) {
    size_ += n;
    if (n == 0 || mode_ == Mode::count) return;
    if (mode_ == Mode::stream && out_.size() + n > kChunk) {
      flush();
      if (n >= kChunk) {  // a large array: straight through, no copy
        hand_over(data, n);
        return;
      }
    }
    const std::size_t o = out_.size();
    out_.resize(o + n);
    std::memcpy(out_.data() + o, data, n);
  }
  void hand_over(const void* data, std::size_t n) {
    crc_ = crc32(data, n, crc_);
    (*sink_)(std::string_view(static_cast<const char*>(data), n));
  }
  Mode mode_ = Mode::memory;
  const Sink* sink_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint32_t crc_ = 0;
  std::vector<unsigned char> out_;
};

// Reads what a ByteWriter wrote. Every shortfall or inconsistency throws InputError naming source
// (the checkpoint file).
class ByteReader {
 public:
  ByteReader(const unsigned char* data, std::size_t n, std::string source)
      : p_(data), end_(data + n), source_(std::move(source)) {}
  template <class T>
  void get(T& v) {
    need(sizeof(T));
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
  }
  template <class T>
  void get_vec(std::vector<T>& v) {
    std::uint64_t n = 0;
    get(n);
    if (n > remaining() / sizeof(T)) fail("is truncated");
    v.resize(static_cast<std::size_t>(n));
    if (n > 0) std::memcpy(v.data(), p_, static_cast<std::size_t>(n) * sizeof(T));
    p_ += static_cast<std::size_t>(n) * sizeof(T);
  }
  // A vector of exactly n elements (the size is stored; another size is an inconsistency).
  template <class T>
  void get_vec(std::vector<T>& v, std::size_t n, const char* what) {
    get_vec(v);
    if (v.size() != n) fail(std::string("holds another size of ") + what);
  }
  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  void expect_end() const {
    if (p_ != end_) fail("has unexpected bytes after the state");
  }
  [[noreturn]] void fail(const std::string& what) const;

 private:
  void need(std::size_t n) const {
    if (remaining() < n) fail("is truncated");
  }
  const unsigned char* p_;
  const unsigned char* end_;
  std::string source_;
};

// Frames a payload (magic, version, length, CRC-32) and writes it to path atomically. The payload
// is what write_payload puts into the writer it is given; it is called twice, once to count the
// bytes and once to stream them to the file, and must put the same bytes both times (checked), so
// that no copy of the payload is held in memory. Throws std::runtime_error naming the path when it
// cannot be written (nothing is left behind), std::logic_error if the two passes put different
// numbers of bytes, and whatever write_payload throws.
void write_checkpoint_file(const std::string& path,
                           const std::function<void(ByteWriter&)>& write_payload);
// The same for a payload already in memory.
void write_checkpoint_file(const std::string& path, const std::vector<unsigned char>& payload);

// Reads path, checks the framing and the CRC-32 and returns the payload. Throws InputError naming
// the file when it is missing, not a regular file, larger than max_bytes, of another format or
// version, truncated or corrupt; std::runtime_error when an existing file cannot be read.
std::vector<unsigned char> read_checkpoint_file(const std::string& path, std::size_t max_bytes);

}  // namespace screwflow::dem
