#pragma once
// Runs the real screwflow executable (path from CMake) and captures status, stdout and stderr.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "scratch.hpp"

namespace screwflow::testing {

struct CliRun {
  int status = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// args is appended to the executable path as shell words (quote them yourself).
inline CliRun run_cli(const std::string& args) {
  static int counter = 0;
  const auto dir = std::filesystem::temp_directory_path();
  const std::string tag = std::to_string(::getpid()) + "_" + std::to_string(counter++);
  const std::string out = (dir / ("sf_out_" + tag)).string();
  const std::string err = (dir / ("sf_err_" + tag)).string();
  const std::string cmd = std::string(SCREWFLOW_CLI) + " " + args + " >" + out + " 2>" + err;
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline std::string source_path(const std::string& rel) {
  return std::string(SCREWFLOW_SOURCE_DIR) + "/" + rel;
}

// A three-dataset copy of the committed validation campaign (its datasets.toml and the runs
// pd1_mu0.3, pd3_mu0.3, pd5_mu0.3) in dir, for tests that corrupt or write next to it.
inline void copy_campaign(const std::filesystem::path& dir) {
  const std::filesystem::path campaign = source_path("validation/campaign");
  std::filesystem::copy_file(campaign / "datasets.toml", dir / "datasets.toml");
  for (const char* d : {"pd1_mu0.3", "pd3_mu0.3", "pd5_mu0.3"})
    std::filesystem::copy(campaign / d, dir / d, std::filesystem::copy_options::recursive);
}

}  // namespace screwflow::testing
