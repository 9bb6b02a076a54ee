// screwflow solve CASE.toml: the fully developed rigid-plug model for one case.

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/model/solve.hpp"

namespace screwflow::cli {

namespace {
struct SolveArgs {
  CaseArgs c;
  bool json = false;
  std::string out;
  std::string capacity;
  std::string out_fields;
};

// kinematics = sheared: the (r, zeta) maps as CSV, one row per velocity node.
std::string fields_csv(const SolveResult& r) {
  const FlowFields& f = r.flow_fields;
  std::string s = "r_m,zeta_m,v_r_m_s,v_theta_m_s,v_z_m_s,pressure_scaled\n";
  for (std::size_t k = 0; k < f.r_m.size(); ++k)
    s += fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g}\n", f.r_m[k], f.zeta_m[k],
                     f.v_r_m_s[k], f.v_theta_m_s[k], f.v_z_m_s[k], f.pressure[k]);
  return s;
}

}  // namespace

void add_solve_command(CLI::App& app) {
  auto args = std::make_shared<SolveArgs>();
  CLI::App* sub = app.add_subcommand(
      "solve", "Solve one case with the rigid-plug model and print the result table (or JSON)");
  add_case_options(sub, args->c);
  sub->add_flag("--json", args->json, "Print one JSON object to stdout instead of the table");
  sub->add_option("--out", args->out, "Also write the JSON object to this file (atomically)")
      ->type_name("FILE.json");
  sub->add_option("--capacity", args->capacity,
                  "Solve for the screw speed that delivers this capacity and report the case at "
                  "that speed: t/h, kg/h, kg/s (mass) or m3/h (bulk volume), e.g. 40t/h")
      ->type_name("VALUE[UNIT]");
  sub->add_option("--out-fields", args->out_fields,
                  "With model.kinematics = \"sheared\": write the (r, zeta) velocity and pressure "
                  "maps to this CSV file (atomically)")
      ->type_name("FILE.csv");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      std::optional<CapacityTarget> target;
      if (!args->capacity.empty()) target = parse_capacity("--capacity", args->capacity);
      CaseSpec c = load_case_args(args->c);
      check_output_file(args->out);
      check_output_file(args->out_fields);
      check_outputs_apart({{"case", args->c.path}, {"model.prior", c.model.prior_path}},
                          {{"--out", args->out}, {"--out-fields", args->out_fields}});
      if (!args->out_fields.empty() && c.model.kinematics != Kinematics::sheared)
        throw InputError(c.source, "model.kinematics", to_string(c.model.kinematics),
                         "--out-fields needs model.kinematics = \"sheared\" (the rigid plug has "
                         "no (r, zeta) field)");
      SolveResult r;
      if (target) {
        CapacitySolve cs = solve_for_capacity(c, target->si, target->volumetric);
        if (!cs.met) {
          std::cerr << "screwflow: solve --capacity "
                    << fmt::format("{:.6g} {}", target->value, target->unit) << ": " << cs.message
                    << "\n";
          return kExitFailed;
        }
        c = std::move(cs.spec);
        r = std::move(cs.result);
      } else {
        r = solve(c);
      }
      nlohmann::json j = result_json(c, r);
      if (target)
        j["capacity"] = {{"target", target->value},
                         {"unit", target->unit},
                         {"speed_rpm", c.operation.speed_rad_s * 60 / (2 * kPi)},
                         {"speed_rad_s", c.operation.speed_rad_s}};
      require_finite(j);
      if (!args->out.empty()) emit(args->out, j.dump(2) + "\n");
      if (!args->out_fields.empty()) emit(args->out_fields, fields_csv(r));
      if (args->json) {
        emit("", j.dump(2) + "\n");
      } else {
        emit("", (target ? fmt::format("Target capacity {:.6g} {}: screw speed {:.9g} rpm\n",
                                       target->value, target->unit,
                                       c.operation.speed_rad_s * 60 / (2 * kPi))
                         : std::string()) +
                     result_table(c, r));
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
