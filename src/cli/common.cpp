#include "common.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"
#include "screwflow/core/geometry.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "screwflow/report/gnuplot.hpp"

namespace screwflow::cli {

void add_case_options(CLI::App* app, CaseArgs& args) {
  app->add_option(
         "case", args.path,
         "Case file (TOML, SI units; keys in cases/README.md; - reads it from standard input)")
      ->required();
  app->add_option("--set", args.sets,
                  "Override a case key, e.g. --set friction.shaft=0.2 (repeatable; value in TOML "
                  "syntax, a bare word is a string)")
      ->type_name("KEY=VALUE");
}

CaseSpec load_case_args(const CaseArgs& args) {
  return load_case(args.path, args.sets);
}

// Messages: "screwflow: bad input: ..." for exit status 2 (the input or the command line is wrong),
// "screwflow: error: ..." for exit status 1 (a computation failed, or an output could not be
// written). One line each.
namespace {
// One line of at most 4000 bytes: a message that quotes a huge input (a key or a value of
// megabytes) keeps its start and says how long it was.
std::string short_line(const std::string& s) {
  std::string line = one_line(s);
  if (line.size() > 4000)
    line = utf8_prefix(line, 3000) + "... (" + std::to_string(line.size()) + " bytes)";
  return line;
}
}  // namespace

int guarded(const std::function<int()>& body) {
  try {
    check_openmp_threads();
    return body();
  } catch (const InputError& e) {
    std::cerr << "screwflow: bad input: " << short_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << "screwflow: bad input: " << short_line(e.what()) << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "screwflow: error: " << short_line(e.what()) << "\n";
    return kExitFailed;
  }
}

int thread_limit() {
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  return std::clamp(4 * cores, 64, dem::kMaxThreads);
}

std::string thread_count_rule(long long n) {
  if (n >= 0 && n <= thread_limit()) return "";
  return fmt::format(
      "must be in [0, {}]: at most 4 threads a core of the {} core(s) here, at least 64 and at "
      "most {}",
      thread_limit(), std::max(1u, std::thread::hardware_concurrency()), dem::kMaxThreads);
}

void check_openmp_threads() {
  const int n = omp_get_max_threads();
  if (n <= thread_limit()) return;
  const char* env = std::getenv("OMP_NUM_THREADS");
  throw InputError("environment", "OMP_NUM_THREADS", env ? one_line(env) : std::to_string(n),
                   "asks for " + std::to_string(n) + " OpenMP threads: " + thread_count_rule(n) +
                       " (set it lower, or give the global --threads N before the command)");
}

void apply_threads(int threads) {
  if (threads < 0) throw UsageError("--threads = " + std::to_string(threads) + ": must be >= 0");
  if (threads > 0) omp_set_num_threads(threads);
}

void check_output_file(const std::string& path) {
  if (path.empty() || path == "-") return;
  resolve_output_target(path);  // throws InputError for a target that may not be written
}

void check_output_directory(const std::string& path) {
  namespace fs = std::filesystem;
  const auto bad = [&](const std::string& rule) { throw InputError(path, "", "", rule); };
  if (path.empty()) bad("an output directory name must not be empty");
  if (path == "-")
    bad("a directory of results cannot be standard output ('-'); name a directory (./- for one "
        "called -)");
  // The path itself, else the nearest ancestor that exists (the directories below it are made).
  fs::path p = fs::path(path).lexically_normal();
  for (;;) {
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (fs::exists(st)) {
      if (!fs::is_directory(st))
        bad(p == fs::path(path).lexically_normal()
                ? "exists and is not a directory (an output directory cannot replace it)"
                : "cannot be made: '" + p.string() + "' is not a directory");
      if (::access(p.c_str(), W_OK) != 0)
        bad("cannot be written: directory '" + p.string() + "': " + std::strerror(errno));
      return;
    }
    if (ec && ec != std::errc::no_such_file_or_directory)
      bad("cannot be made: '" + p.string() + "': " + ec.message());
    const fs::path up = p.has_relative_path() ? p.parent_path() : p;
    if (up.empty())
      p = ".";
    else if (up == p)
      return;  // the root does not exist: let the creation report it
    else
      p = up;
  }
}

void check_dem_step_counts(const CaseSpec& c) {
  const dem::ContactParameters k = dem::contact_parameters(c);
  screwflow::check_dem_step_counts(c, k.time_step_s, k.contact_time_s);
}

namespace {
bool same_file(const std::string& a, const std::string& b) {
  namespace fs = std::filesystem;
  std::error_code ea, eb;
  const bool both = fs::exists(a, ea) && fs::exists(b, eb);
  if (both) {
    // A device or FIFO (/dev/null twice, /dev/stdout) is written through, never replaced.
    if (!fs::is_regular_file(a, ea) || !fs::is_regular_file(b, eb)) return false;
  }
  // The names after symbolic links, not the inodes: an output is renamed over its own name only,
  // so a hard link of an input (another name of the same inode) leaves the input as it was.
  std::error_code ca, cb;
  const fs::path pa = fs::weakly_canonical(a, ca), pb = fs::weakly_canonical(b, cb);
  if (ca || cb) return fs::path(a).lexically_normal() == fs::path(b).lexically_normal();
  return pa == pb;
}
}  // namespace

void check_outputs_apart(const std::vector<NamedPath>& inputs,
                         const std::vector<NamedPath>& outputs) {
  const auto named = [](const NamedPath& p) { return !p.second.empty() && p.second != "-"; };
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    if (!named(outputs[i])) continue;
    for (const NamedPath& in : inputs)
      if (named(in) && same_file(in.second, outputs[i].second))
        throw UsageError(fmt::format("{} '{}' is the {} '{}': the output would replace its input",
                                     outputs[i].first, outputs[i].second, in.first, in.second));
    for (std::size_t k = 0; k < i; ++k)
      if (named(outputs[k]) && same_file(outputs[k].second, outputs[i].second))
        throw UsageError(
            fmt::format("{} '{}' and {} '{}' are the same file: one output would "
                        "replace the other",
                        outputs[k].first, outputs[k].second, outputs[i].first, outputs[i].second));
  }
}

bool lies_in(const std::string& path, const std::string& dir) {
  namespace fs = std::filesystem;
  if (path.empty() || path == "-") return false;
  std::error_code e1, e2;
  const fs::path d = fs::weakly_canonical(dir, e1);
  const fs::path p = fs::weakly_canonical(path, e2);
  if (e1 || e2) return false;
  const fs::path rel = p.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

void check_not_inside(const std::string& dir, const std::vector<NamedPath>& inputs) {
  for (const auto& [what, path] : inputs) {
    if (lies_in(path, dir))
      throw UsageError("--out " + dir + ": holds " + what + " " + path +
                       ", which replacing the directory would delete; choose another --out");
  }
}

void emit(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    const bool ok = std::fwrite(text.data(), 1, text.size(), stdout) == text.size();
    if (!ok || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw std::runtime_error(std::string("cannot write to standard output: ") +
                               std::strerror(errno));
    return;
  }
  write_file_atomic(path, text);
}

CapacityTarget parse_capacity(const std::string& option, const std::string& text) {
  const std::string rule =
      "must be a number > 0 followed by a unit: t/h, kg/h, kg/s (mass flow) or m3/h (bulk "
      "volume flow), e.g. 40t/h";
  const auto bad = [&]() { throw UsageError(option + " \"" + text + "\": " + rule); };
  std::size_t n = 0;
  while (n < text.size() && std::string("0123456789.eE+-").find(text[n]) != std::string::npos) ++n;
  const std::string number = text.substr(0, n);
  std::string unit = text.substr(n);
  if (!unit.empty() && unit.front() == ' ') unit.erase(0, 1);
  if (number.empty()) bad();
  char* end = nullptr;
  const double v = std::strtod(number.c_str(), &end);
  if (end != number.c_str() + number.size() || !std::isfinite(v) || !(v > 0)) bad();
  CapacityTarget t;
  t.value = v;
  t.unit = unit;
  if (unit == "t/h") {
    t.si = v / 3.6;  // 1 t/h = 1000 kg / 3600 s
  } else if (unit == "kg/h") {
    t.si = v / 3600;
  } else if (unit == "kg/s") {
    t.si = v;
  } else if (unit == "m3/h") {
    t.si = v / 3600;
    t.volumetric = true;
  } else {
    bad();
  }
  return t;
}

namespace {
Verbosity g_verbosity = Verbosity::normal;
bool g_progress_open = false;  // an in-place progress line waits for its end
}  // namespace

void set_verbosity(Verbosity v) {
  g_verbosity = v;
}
Verbosity verbosity() {
  return g_verbosity;
}

void progress(const std::string& text) {
  if (quiet()) return;
  static const bool tty = ::isatty(STDERR_FILENO) == 1;
  if (tty) {
    std::fprintf(stderr, "\r%s\033[K", text.c_str());
    g_progress_open = true;
  } else {
    std::fprintf(stderr, "%s\n", text.c_str());
  }
  std::fflush(stderr);
}

void progress_end() {
  if (g_progress_open) std::fprintf(stderr, "\n");
  g_progress_open = false;
}

void note(const std::string& text) {
  if (!verbose()) return;
  progress_end();
  std::fprintf(stderr, "screwflow: %s\n", text.c_str());
}

std::string fmt_table(double v, int digits) {
  if (!std::isfinite(v)) return fmt::format("{}", v);
  // %g rounds to `digits` significant digits; a result that rounds to zero loses its sign.
  std::string s = fmt::format("{:.{}g}", v, digits);
  if (s.size() > 1 && s[0] == '-' && std::strtod(s.c_str(), nullptr) == 0.0) s.erase(0, 1);
  return s;
}

std::string fmt_number(double v) {
  return fmt::format("{}", v);
}

}  // namespace screwflow::cli
