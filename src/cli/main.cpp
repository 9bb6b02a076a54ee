// screwflow: command-line front end. Each subcommand lives in its own cmd_*.cpp.

#include <iostream>

#include "cli/commands.hpp"
#include "cli/common.hpp"
#include "screwflow/interrupt.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "screwflow: granular flow through screw conveyors (rigid-plug model of Gupta and Nott,\n"
      "closures, reference DEM, design). SI units throughout; case keys in cases/README.md.\n"
      "Exit status: 0 success, 1 a computation failed, 2 bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "screwflow 0.1.0");
  // Applied as soon as it is parsed, so before any subcommand runs; accepted after the subcommand
  // too.
  app.add_option_function<int>(
         "--threads", [](const int& n) { screwflow::cli::apply_threads(n); },
         "OpenMP threads for parallel work (0 = OMP_NUM_THREADS or all cores); results do not "
         "depend on it")
      ->check(CLI::Range(0, 4096))
      ->trigger_on_parse();
  app.fallthrough();
  screwflow::install_interrupt_handlers();
  screwflow::cli::add_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::RuntimeError& e) {
    return e.get_exit_code();  // a command finished; its status travels in the exception
  } catch (const CLI::ParseError& e) {
    if (app.get_subcommands().empty() && dynamic_cast<const CLI::RequiredError*>(&e)) {
      // CLI11 says only "A subcommand is required": name the word it did not know.
      for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--threads") {
          ++i;
          continue;
        }
        bool known = false;
        for (const CLI::App* sub : app.get_subcommands({})) known = known || sub->check_name(a);
        if (a.empty() || a[0] == '-' || known) continue;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({}))
          names += (names.empty() ? "" : ", ") + sub->get_name();
        std::cerr << "screwflow: error: unknown command '" << a << "' (commands: " << names
                  << "; see screwflow --help)\n";
        return screwflow::cli::kExitBadInput;
      }
    }
    const int code = app.exit(e);
    return code == 0 ? 0 : screwflow::cli::kExitBadInput;
  }
  return 0;
}
