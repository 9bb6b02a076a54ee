// screwflow: command-line front end. Each subcommand lives in its own cmd_*.cpp.

#include <iostream>

#include "cli/commands.hpp"
#include "cli/common.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "screwflow: granular flow through screw conveyors (rigid-plug model of Gupta and Nott,\n"
      "closures, reference DEM, design). SI units throughout; case keys in cases/README.md.\n"
      "Exit status: 0 success, 1 a computation failed, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "screwflow 0.1.0");
  int threads = 0;
  app.add_option("--threads", threads,
                 "OpenMP threads for parallel work (0 = OMP_NUM_THREADS or all cores)")
      ->check(CLI::NonNegativeNumber);
  app.parse_complete_callback([&]() { screwflow::cli::apply_threads(threads); });
  screwflow::cli::add_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command finished; its status travels in the exception
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : screwflow::cli::kExitBadInput;
  }
  return 0;
}
