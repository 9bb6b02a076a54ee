// The checkpoint codec: CRC-32 against its published check values, framing round trip (of bytes
// and of a system's state several chunks long), and every damaged file refused as bad input naming
// it.

#include <catch2/catch.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/dem_cases.hpp"
#include "dem/system.hpp"
#include "dem/test_system.hpp"
#include "dem/version.hpp"
#include "scratch.hpp"
#include "screwflow/case/case_io.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

using ScratchDir = screwflow::testing::TempDir;

std::vector<unsigned char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<unsigned char>((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
}

void put_bytes(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

std::string refusal(const std::string& path) {
  try {
    read_checkpoint_file(path, 1 << 20);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("CRC-32 gives the published check values", "[dem][checkpoint]") {
  // The CRC-32 catalogue's check value (IEEE 802.3, as zlib's crc32): "123456789" -> cbf43926.
  const std::string digits = "123456789";
  CHECK(crc32(digits.data(), digits.size()) == 0xCBF43926u);
  CHECK(crc32("", 0) == 0u);
  // Values of another implementation (zlib.crc32 in Python 3).
  const std::vector<unsigned char> zeros(32, 0);
  CHECK(crc32(zeros.data(), zeros.size()) == 0x190A55ADu);
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  CHECK(crc32(fox.data(), fox.size()) == 0x414FA339u);
  // Continuing from a partial CRC equals the CRC of the whole.
  const std::uint32_t head = crc32(digits.data(), 4);
  CHECK(crc32(digits.data() + 4, digits.size() - 4, head) == 0xCBF43926u);
}

TEST_CASE("A checkpoint file reads back what was written, and a damaged one is refused",
          "[dem][checkpoint]") {
  ScratchDir dir("checkpoint_codec");
  const std::string path = (dir.path / "checkpoint.bin").string();
  ByteWriter w;
  w.put(std::int64_t{42});
  w.put_vec(std::vector<double>{1.5, -2.25, 3.0});
  write_checkpoint_file(path, w.bytes());
  const std::vector<unsigned char> payload = read_checkpoint_file(path, 1 << 20);
  ByteReader r(payload.data(), payload.size(), path);
  std::int64_t i = 0;
  std::vector<double> v;
  r.get(i);
  r.get_vec(v);
  r.expect_end();
  CHECK(i == 42);
  CHECK(v == std::vector<double>{1.5, -2.25, 3.0});
  // Reading past the end is a truncated checkpoint, naming the file.
  double extra = 0;
  CHECK_THROWS_WITH(r.get(extra), Catch::Contains(path) && Catch::Contains("truncated"));

  const std::vector<unsigned char> good = file_bytes(path);
  SECTION("every single flipped byte is detected") {
    for (std::size_t k = 0; k < good.size(); ++k) {
      std::vector<unsigned char> bad = good;
      bad[k] ^= 0x10;
      put_bytes(path, bad);
      INFO("byte " << k);
      CHECK(refusal(path).find(path) != std::string::npos);
    }
  }
  SECTION("every truncation is detected") {
    for (std::size_t n = 0; n < good.size(); ++n) {
      put_bytes(path, std::vector<unsigned char>(good.begin(), good.begin() + n));
      INFO(n << " bytes");
      CHECK(refusal(path).find(path) != std::string::npos);
    }
  }
  SECTION("a flipped payload byte is reported as corrupt") {
    std::vector<unsigned char> bad = good;
    bad[good.size() - 8] ^= 1;
    put_bytes(path, bad);
    CHECK(refusal(path).find("corrupt") != std::string::npos);
  }
  SECTION("a missing file, a directory and a FIFO are refused without reading them") {
    CHECK(refusal((dir.path / "none.bin").string()).find("does not exist") != std::string::npos);
    CHECK(refusal(dir.path.string()).find("not a regular file") != std::string::npos);
    const std::string fifo = (dir.path / "fifo").string();
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    CHECK(refusal(fifo).find("not a regular file") != std::string::npos);
  }
  SECTION("a file larger than the bound is refused") {
    CHECK_THROWS_AS(read_checkpoint_file(path, good.size() - 1), InputError);
  }
}

TEST_CASE("A streamed checkpoint is the documented frame, whole or not at all",
          "[dem][checkpoint]") {
  ScratchDir dir("checkpoint_stream");
  const std::string path = (dir.path / "checkpoint.bin").string();
  // More than two of the writer's chunks, with an array larger than a chunk and small values
  // around it, so that buffered and direct hand-overs both occur.
  std::vector<double> big(3 * ByteWriter::kChunk / sizeof(double) / 2 + 7);
  for (std::size_t k = 0; k < big.size(); ++k) big[k] = 0.25 * static_cast<double>(k) - 3.0;
  const std::vector<std::int32_t> small{1, -2, 3};
  auto payload = [&](ByteWriter& w) {
    w.put(std::int64_t{7});
    w.put_vec(small);
    w.put_vec(big);
    w.put(2.5);
  };
  write_checkpoint_file(path, payload);

  // The frame by hand: magic, version, payload length, payload, CRC-32 of all before it.
  ByteWriter mem;
  payload(mem);
  const std::vector<unsigned char>& body = mem.bytes();
  std::vector<unsigned char> expected = {'S', 'F', 'D', 'E', 'M', 'C', 'K', '1'};
  auto append = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    expected.insert(expected.end(), b, b + n);
  };
  const std::uint32_t version = kCheckpointVersion;
  const std::uint64_t length = body.size();
  append(&version, sizeof version);
  append(&length, sizeof length);
  append(body.data(), body.size());
  const std::uint32_t crc = crc32(expected.data(), expected.size());
  append(&crc, sizeof crc);
  CHECK(file_bytes(path) == expected);
  CHECK(read_checkpoint_file(path, expected.size()) == body);

  SECTION("a payload that changes between its two passes is refused and the old file kept") {
    int calls = 0;
    CHECK_THROWS_AS(write_checkpoint_file(path,
                                          [&](ByteWriter& w) {
                                            w.put(std::int64_t{1});
                                            if (++calls > 1) w.put(std::int64_t{2});
                                          }),
                    std::logic_error);
    CHECK(file_bytes(path) == expected);
  }
  SECTION("a payload that throws leaves no file and no temporary") {
    const std::string other = (dir.path / "other.bin").string();
    int calls = 0;
    CHECK_THROWS_AS(write_checkpoint_file(other,
                                          [&](ByteWriter& w) {
                                            w.put_vec(big);
                                            if (++calls > 1) throw std::runtime_error("stop");
                                          }),
                    std::runtime_error);
    std::size_t entries = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir.path)) {
      INFO(e.path().string());
      CHECK(e.path().filename() == "checkpoint.bin");
      ++entries;
    }
    CHECK(entries == 1);
  }
}

TEST_CASE("A checkpoint write that fails stops the payload at the first failed chunk",
          "[dem][checkpoint]") {
  // /dev/full is a character device (written through) whose every write fails with ENOSPC.
  if (::access("/dev/full", W_OK) != 0) {
    WARN("/dev/full is not writable here; not tested");
    return;
  }
  const std::vector<double> big(ByteWriter::kChunk / sizeof(double) + 1, 1.0);
  int started = 0, finished = 0;
  CHECK_THROWS_WITH(write_checkpoint_file("/dev/full",
                                          [&](ByteWriter& w) {
                                            ++started;
                                            w.put_vec(big);  // over a chunk: handed over at once
                                            w.put_vec(big);
                                            ++finished;
                                          }),
                    Catch::Contains("/dev/full"));
  CHECK(started == 2);   // the counting pass and the streamed one
  CHECK(finished == 1);  // the streamed pass stopped at its first array
}

TEST_CASE("A system's state of several writer chunks round-trips through a checkpoint file",
          "[dem][checkpoint]") {
  // A conveyor of some ten thousand particles (D_b 16 d_p, p/D 4), turned a few steps: its state
  // is streamed to the file in several chunks and read back in one piece; restored into another
  // system it is the same to the bit and goes on the same way.
  ScratchDir dir("checkpoint_system");
  const std::string path = (dir.path / "checkpoint.bin").string();
  testing::SmallConveyor sc;
  sc.barrel_diameter_m = 0.016;
  sc.shaft_diameter_m = 0.0055;
  sc.pitch_ratio = 4.0;
  sc.speed_rad_s = 60.0;
  const testing::TestSetup s = testing::make_test_setup(sc, "checkpoint_system.toml", 1);
  System a = testing::make_test_system(s, 0.01);
  a.set_rotating(true);
  for (int q = 0; q < 10; ++q) a.step(false);
  ByteWriter count = ByteWriter::counter();
  a.save(count);
  INFO(a.size() << " particles, " << count.size() << " bytes of state");
  REQUIRE(count.size() > 3 * ByteWriter::kChunk);
  write_checkpoint_file(path, [&](ByteWriter& w) { a.save(w); });
  const std::vector<unsigned char> payload = read_checkpoint_file(path, std::size_t{1} << 30);
  CHECK(payload.size() == count.size());
  System b = testing::make_test_system(s, 0.0);  // another start, replaced by the restore
  REQUIRE(b.state_hash() != a.state_hash());
  ByteReader r(payload.data(), payload.size(), path);
  b.restore(r);
  r.expect_end();
  CHECK(b.state_hash() == a.state_hash());
  CHECK(b.steps() == a.steps());
  CHECK(b.rotation_steps() == a.rotation_steps());
  const std::uint64_t restored = a.state_hash();
  for (int q = 0; q < 10; ++q) {
    a.step(false);
    b.step(false);
  }
  CHECK(a.state_hash() != restored);  // the particles moved on
  CHECK(b.state_hash() == a.state_hash());
}
