#pragma once
// Shared pieces of the command-line front end.

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "screwflow/case/case.hpp"

namespace screwflow::cli {

// Exit statuses: 0 success, 1 a computation failed, 2 bad input (case, option, file).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;
inline constexpr int kExitBadInput = 2;

// Thrown by commands for bad command-line input that is not a case-file problem.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CaseArgs {
  std::string path;
  std::vector<std::string> sets;
};

// Adds the positional CASE.toml and the repeatable --set KEY=VALUE.
void add_case_options(CLI::App* app, CaseArgs& args);
CaseSpec load_case_args(const CaseArgs& args);

// Runs a command body, turning exceptions into a one-line message on stderr and an exit status.
int guarded(const std::function<int()>& body);

// Sets the OpenMP thread count from --threads (0 = leave OMP_NUM_THREADS / the default).
void apply_threads(int threads);

// The most OpenMP threads a command may start: 4 a core of this machine, at least 64 and at most
// dem::kMaxThreads (1024). Beyond it libgomp printed its own "Thread creation failed" and exited,
// and OMP_NUM_THREADS=100000 crashed (SIGSEGV) in the first parallel region.
int thread_limit();
// "" for a thread count within thread_limit(), else the rule it breaks (for --threads' validator).
std::string thread_count_rule(long long n);
// Throws InputError naming OMP_NUM_THREADS when the OpenMP default (after --threads) exceeds
// thread_limit(); guarded() calls it before every command body.
void check_openmp_threads();

// Checks, before any work is done, that an output file can be written at path, by the rule of
// screwflow/report/atomic_file.hpp (a FIFO or character device is written through, a symlink followed, a
// directory, socket or block device refused). Throws InputError naming the path. "" and "-" pass.
void check_output_file(const std::string& path);

// Checks, before any work is done, that path can be made an output directory (it or the nearest
// existing directory above it is a directory this user may write into): throws InputError naming
// path for a file in the way, a directory that may not be written, or "-" (standard output is no
// directory). Creates nothing.
void check_output_directory(const std::string& path);

// The DEM's time step against the screw turn and the contact time, before a run or an export:
// screwflow::check_dem_step_counts (screwflow/case/case_io.hpp) with dem::contact_parameters(c).
void check_dem_step_counts(const CaseSpec& c);

// A file named by (option, path), e.g. {"case", "x.toml"} or {"--out", "r.json"}.
using NamedPath = std::pair<std::string, std::string>;
// Throws UsageError when an output names the same file as an input or another output (after
// symbolic links, or the same name when it does not exist yet): `solve x.toml --out x.toml`
// replaced the case with its result. "" and "-" are skipped.
void check_outputs_apart(const std::vector<NamedPath>& inputs,
                         const std::vector<NamedPath>& outputs);

// Whether path (a file or directory, existing or not) is dir or lies under it, after symbolic links;
// false when either cannot be resolved. "" and "-" lie nowhere.
bool lies_in(const std::string& path, const std::string& dir);

// Throws UsageError when an input (a file or directory) lies in or is the output directory dir,
// which --force replaces as a whole. "-" is skipped.
void check_not_inside(const std::string& dir, const std::vector<NamedPath>& inputs);

// Writes text atomically to path, or to stdout when path is empty or "-". Throws InputError for a
// target that may not be written, std::runtime_error (exit status 1) when the write fails (a full
// disk, a full or closed stdout).
void emit(const std::string& path, const std::string& text);

// A capacity on the command line, VALUE[ ]UNIT with UNIT one of t/h, kg/h, kg/s (mass flow) or
// m3/h (bulk volume flow): solve --capacity and optimize --target-capacity.
struct CapacityTarget {
  double si = 0.0;  // kg/s, or m^3/s when volumetric
  bool volumetric = false;
  double value = 0.0;  // as given, in unit
  std::string unit;
};
// Throws UsageError naming the option for anything else (no unit, a value <= 0, another unit).
CapacityTarget parse_capacity(const std::string& option, const std::string& text);

// Global --quiet / --verbose (main.cpp), read by every command's progress and notes on stderr.
enum class Verbosity { quiet, normal, verbose };
void set_verbosity(Verbosity v);
Verbosity verbosity();
inline bool quiet() {
  return verbosity() == Verbosity::quiet;
}
inline bool verbose() {
  return verbosity() == Verbosity::verbose;
}

// A progress update on stderr (nothing under --quiet): on a terminal one line rewritten in place
// ('\r'), in a log or a pipe one line per update. progress_end() ends an in-place line.
void progress(const std::string& text);
void progress_end();

// A line on stderr under --verbose only ("screwflow: " is prepended).
void note(const std::string& text);

// A number for a table: at most `digits` significant digits, no trailing noise (59.99999999999999
// -> 60) and no negative zero (-0 -> 0). JSON keeps full precision.
std::string fmt_table(double v, int digits = 6);

// Formats a double for JSON/CSV: shortest representation that round-trips.
std::string fmt_number(double v);

// Every registered command adds itself here (one per cmd_*.cpp).

}  // namespace screwflow::cli
