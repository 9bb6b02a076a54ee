// screwflow solve CASE.toml: the fully developed rigid-plug model for one case.

#include <iostream>
#include <memory>

#include "cli/common.hpp"
#include "cli/result_json.hpp"
#include "screwflow/solve.hpp"

namespace screwflow::cli {

namespace {
struct SolveArgs {
  CaseArgs c;
  bool json = false;
  std::string out;
};
}  // namespace

void add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* sub = app.add_subcommand(
      "solve", "Solve one case with the rigid-plug model and print the result table (or JSON)");
  add_case_options(sub, args->c);
  sub->add_flag("--json", args->json, "Print one JSON object to stdout instead of the table");
  sub->add_option("--out", args->out, "Also write the JSON object to this file (atomically)")
      ->type_name("FILE.json");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec c = load_case_args(args->c);
      check_output_file(args->out);
      const SolveResult r = solve(c);
      const nlohmann::json j = result_json(c, r);
      require_finite(j);
      if (!args->out.empty()) emit(args->out, j.dump(2) + "\n");
      if (args->json) {
        emit("", j.dump(2) + "\n");
      } else {
        emit("", result_table(c, r));
      }
      if (!r.usable()) {
        std::cerr << "screwflow: solve " << to_string(r.status) << ": " << r.message << "\n";
        return kExitFailed;
      }
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
