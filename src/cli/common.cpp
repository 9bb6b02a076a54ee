#include "cli/common.hpp"

#include <omp.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include <fmt/format.h>

#include "screwflow/atomic_file.hpp"
#include "screwflow/case_io.hpp"

namespace screwflow::cli {

void add_case_options(CLI::App* app, CaseArgs& args) {
  app->add_option("case", args.path, "Case file (TOML, SI units; keys in cases/README.md)")
      ->required();
  app->add_option("--set", args.sets,
                  "Override a case key, e.g. --set friction.shaft=0.2 (repeatable; value in TOML "
                  "syntax, a bare word is a string)")
      ->type_name("KEY=VALUE");
}

CaseSpec load_case_args(const CaseArgs& args) {
  return load_case(args.path, args.sets);
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "screwflow: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const UsageError& e) {
    std::cerr << "screwflow: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "screwflow: error: " << e.what() << "\n";
    return kExitFailed;
  }
}

void apply_threads(int threads) {
  if (threads < 0) throw UsageError("--threads = " + std::to_string(threads) + ": must be >= 0");
  if (threads > 0) omp_set_num_threads(threads);
}

void check_output_file(const std::string& path) {
  if (path.empty() || path == "-") return;
  namespace fs = std::filesystem;
  const fs::path p(path);
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (fs::is_directory(p, ec)) throw UsageError("output file '" + path + "' is a directory");
  if (!fs::is_directory(dir, ec))
    throw UsageError("output file '" + path + "': directory '" + dir.string() + "' does not exist");
  if (::access(dir.c_str(), W_OK) != 0)
    throw UsageError("output file '" + path + "': directory '" + dir.string() +
                     "' is not writable");
}

void emit(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::fwrite(text.data(), 1, text.size(), stdout);
    std::fflush(stdout);
    return;
  }
  try {
    write_file_atomic(path, text);
  } catch (const std::runtime_error& e) {
    throw UsageError(e.what());
  }
}

std::string fmt_number(double v) {
  return fmt::format("{}", v);
}

}  // namespace screwflow::cli
