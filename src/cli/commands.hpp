#pragma once
// The list of subcommands. Each cmd_<name>.cpp defines add_<name>_command.

#include <CLI/CLI.hpp>

namespace screwflow::cli {

void add_solve_command(CLI::App& app);

inline void add_all_commands(CLI::App& app) {
  add_solve_command(app);
}

}  // namespace screwflow::cli
