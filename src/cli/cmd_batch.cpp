// screwflow batch CASE.toml --table T: every row of a run table solved (on OpenMP threads) and
// streamed as JSON Lines, in row order, so that a killed batch keeps every finished row.

#include <fcntl.h>
#include <omp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "batch_table.hpp"
#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/model/solve.hpp"
#include "screwflow/report/interrupt.hpp"

namespace screwflow::cli {

namespace {

constexpr std::size_t kMaxTableBytes = std::size_t{64} << 20;  // 64 MiB

struct BatchArgs {
  CaseArgs c;
  std::string table;
  std::string out;
  std::string shard = "0/1";
  bool resume = false;
  bool force = false;
  bool timings = false;
  bool quiet = false;
  std::string command = "solve";
};

struct Shard {
  std::size_t k = 0, n = 1;
};

Shard parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  Shard sh;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    std::size_t used = 0;
    const std::string a = s.substr(0, slash), b = s.substr(slash + 1);
    const long long k = std::stoll(a, &used);
    if (used != a.size()) throw std::invalid_argument("k");
    const long long n = std::stoll(b, &used);
    if (used != b.size()) throw std::invalid_argument("n");
    if (n < 1 || k < 0 || k >= n) throw std::out_of_range("range");
    sh.k = static_cast<std::size_t>(k);
    sh.n = static_cast<std::size_t>(n);
  } catch (const std::exception&) {
    throw UsageError("--shard = '" + s +
                     "': must be k/N with whole numbers 0 <= k < N (rows with index % N == k)");
  }
  return sh;
}

std::string read_table(const std::string& path) {
  return read_input_file(path, kMaxTableBytes, "run table (--table)");
}

// --resume: the indices of the complete lines already in path; a trailing partial line (a kill in
// the middle of a write) is cut off. Throws UsageError for a file that is not a batch output.
std::vector<bool> finished_rows(const std::string& path, std::size_t rows) {
  std::vector<bool> done(rows, false);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--resume: cannot read '" + path + "'");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  std::size_t start = 0, number = 1;
  while (start < complete) {
    const std::size_t end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    const nlohmann::json j = json_nested_deeper_than(line, kMaxJsonDepth)
                                 ? nlohmann::json()
                                 : nlohmann::json::parse(line, nullptr, false);
    if (!j.is_object() || !j.contains("index") || !j["index"].is_number_unsigned() ||
        j["index"].get<std::size_t>() >= rows)
      throw UsageError(
          fmt::format("--resume: '{}' line {} is not a row of this table's batch", path, number));
    done[j["index"].get<std::size_t>()] = true;
    start = end + 1;
    ++number;
  }
  if (complete < text.size()) {
    if (::truncate(path.c_str(), static_cast<off_t>(complete)) != 0)
      throw std::runtime_error(
          fmt::format("cannot cut the partial last line of '{}': {}", path, std::strerror(errno)));
  }
  return done;
}

// The output stream: stdout, or the file opened for appending (resume) or created (new).
int open_output(const BatchArgs& a) {
  if (a.out.empty() || a.out == "-") return STDOUT_FILENO;
  int flags = O_WRONLY | O_CREAT | O_CLOEXEC;
  flags |= a.resume ? O_APPEND : O_TRUNC;
  const int fd = ::open(a.out.c_str(), flags, 0644);
  if (fd < 0)
    throw UsageError(fmt::format("--out '{}': cannot open: {}", a.out, std::strerror(errno)));
  return fd;
}

void write_all(int fd, const std::string& s, const std::string& what) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t w = ::write(fd, s.data() + done, s.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0)
      throw std::runtime_error(fmt::format("cannot write to {}: {}", what, std::strerror(errno)));
    done += static_cast<std::size_t>(w);
  }
}

class Progress {
 public:
  Progress(std::size_t total, bool on) : total_(total), on_(on && ::isatty(STDERR_FILENO)) {}
  void row_done() {
    ++done_;
    if (!on_) return;
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = s > 0 ? done_ / s : 0.0;
    const double eta = rate > 0 ? (total_ - done_) / rate : 0.0;
    std::cerr << fmt::format("\rbatch: {}/{} rows, {:.3g} rows/s, ETA {:.0f} s   ", done_, total_,
                             rate, eta)
              << std::flush;
  }
  void finish() const {
    if (on_ && done_ > 0) std::cerr << "\n";
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::size_t total_, done_ = 0;
  bool on_;
  Clock::time_point start_ = Clock::now();
};

int run_batch(const BatchArgs& a) {
  const Shard shard = parse_shard(a.shard);
  const BatchCommand command = parse_batch_command(a.command);
  if (a.c.path == "-" && a.table == "-")
    throw UsageError(
        "the case and --table are both '-': standard input can hold one of them, not both");
  const BatchCase base = read_batch_case(a.c.path, a.c.sets);  // bad input before any row runs
  const std::vector<BatchRow> rows = parse_batch_table(read_table(a.table), a.table);
  const bool to_file = !a.out.empty() && a.out != "-";
  if (a.resume && !to_file) throw UsageError("--resume needs --out FILE");
  check_outputs_apart({{"case", a.c.path}, {"--table", a.table}}, {{"--out", a.out}});
  struct stat st {};
  const bool exists = to_file && ::stat(a.out.c_str(), &st) == 0;
  if (exists && !S_ISREG(st.st_mode))
    throw UsageError("--out '" + a.out + "': exists and is not a regular file");
  if (exists && !a.resume && !a.force)
    throw UsageError("--out '" + a.out +
                     "' exists: --resume continues it, --force starts it again");
  if (!exists && a.resume) throw UsageError("--resume: '" + a.out + "' does not exist");
  check_output_file(a.out);

  std::vector<bool> done =
      a.resume ? finished_rows(a.out, rows.size()) : std::vector<bool>(rows.size(), false);
  std::vector<std::size_t> todo;
  for (std::size_t i = shard.k; i < rows.size(); i += shard.n) {
    if (!done[i]) todo.push_back(i);
  }
  const int fd = open_output(a);
  struct Cleanup {  // on every way out: stop polling, and close a file that was not closed below
    int fd;
    ~Cleanup() {
      set_interrupt_polling(false);
      if (fd != STDOUT_FILENO && fd >= 0) ::close(fd);
    }
  } cleanup{fd};
  const std::string what = to_file ? "'" + a.out + "'" : "standard output";
  Progress progress(todo.size(), !a.quiet && !quiet());
  set_interrupt_polling(true);
  std::size_t unsolved = 0;
  // Rows are solved a block at a time on the threads, and each block is written in row order when
  // it is complete: a killed batch loses at most the block in flight.
  const std::size_t block = 64 * static_cast<std::size_t>(omp_get_max_threads());
  std::vector<std::string> lines(block);
  std::vector<char> solved(block);
  for (std::size_t first = 0; first < todo.size() && interrupt_signal() == 0; first += block) {
    const long count = static_cast<long>(std::min(block, todo.size() - first));
#pragma omp parallel for schedule(dynamic, 4)
    for (long t = 0; t < count; ++t) {
      bool ok = false;
      const std::size_t i = todo[first + t];
      lines[t] = interrupt_signal() == 0
                     ? batch_row_json(base, i, rows[i], command, a.timings, ok).dump() + "\n"
                     : std::string();
      solved[t] = ok;
    }
    for (long t = 0; t < count; ++t) {
      if (lines[t].empty()) break;  // skipped after a signal: the rows after it cannot be written
      write_all(fd, lines[t], what);
      progress.row_done();
      if (!solved[t]) ++unsolved;
    }
  }
  progress.finish();
  if (fd != STDOUT_FILENO) {
    cleanup.fd = -1;
    if (::close(fd) != 0)
      throw std::runtime_error(fmt::format("cannot write to {}: {}", what, std::strerror(errno)));
  }
  if (const int sig = interrupt_signal()) {
    std::cerr << "screwflow: batch interrupted (signal " << sig << "); the finished rows are in "
              << what << (to_file ? "; --resume continues" : "") << "\n";
    return 128 + sig;
  }
  if (unsolved > 0) {
    std::cerr << fmt::format("screwflow: batch: {} of {} rows not solved (see their status)\n",
                             unsolved, todo.size());
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

void add_batch_command(CLI::App& app) {
  auto args = std::make_shared<BatchArgs>();
  CLI::App* sub = app.add_subcommand(
      "batch",
      "Solve every row of a run table (CSV or JSON Lines of case-key overrides) and stream one "
      "JSON object per row (JSON Lines, in row order)");
  add_case_options(sub, args->c);
  sub->add_option("--table", args->table,
                  "Run table: CSV with a header of dotted case keys (an empty cell keeps the "
                  "case's value), or JSON Lines of {\"key\": value} objects")
      ->type_name("TABLE")
      ->required();
  sub->add_option("--out", args->out,
                  "JSON Lines output, written as rows finish (default: standard output)")
      ->type_name("FILE.jsonl");
  sub->add_option("--shard", args->shard,
                  "Run only the rows whose index (0-based) is k modulo N; the shards' outputs "
                  "sorted by index give the unsharded output")
      ->type_name("k/N")
      ->default_str("0/1");
  sub->add_flag("--resume", args->resume,
                "Continue an interrupted batch: keep the complete lines of --out, run the rest");
  sub->add_flag("--force", args->force, "Start again even if --out exists");
  sub->add_flag("--timings", args->timings,
                "Keep solver.seconds in each line (left out by default so that outputs are "
                "reproducible byte for byte)");
  sub->add_flag("--quiet", args->quiet, "No progress line on a terminal");
  sub->add_option("--command", args->command,
                  "What each row runs: solve (the solve --json object) or convey (the convey "
                  "--json object; the case needs a [conveyor] section)")
      ->type_name("solve|convey")
      ->default_str("solve");
  sub->callback([args]() { throw CLI::RuntimeError(guarded([&]() { return run_batch(*args); })); });
}

}  // namespace screwflow::cli
