// screwflow optimize CASE.toml: the design (pitch ratio, shaft ratio, ...) that maximises discharge
// or efficiency, or minimises specific energy, with NLopt (src/design/optimize.cpp); with
// --target-capacity the design of least drive power at that capacity, each candidate run at the
// speed that delivers it.

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"

namespace screwflow::cli {

namespace {

struct OptimizeArgs {
  CaseArgs c;
  std::string objective = "discharge";
  std::string target_capacity;
  std::string vary = "pitch_ratio";
  std::vector<std::string> bounds;
  double max_power = 0, min_discharge = 0;
  std::string global = "grid";
  int grid_points = 0;
  int direct_evaluations = 400;
  int max_evaluations = 500;
  double xtol = 0;
  bool json = false;
  std::string out;
};

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

double parse_number(const std::string& opt, const std::string& text) {
  // strtod, not stod: stod throws for a subnormal number (1e-310), which is a number.
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!text.empty() && end == text.c_str() + text.size()) return v;
  throw InputError("(command line)", opt, text, "must be a number");
}

// Default bounds: p/D_b in [0.2, 8] (the range); D_s/D_b in [0, 0.9]; any other key needs
// --bounds.
std::pair<double, double> default_bounds(const std::string& key) {
  const std::string k = design::canonical_key(key);
  if (k == "geometry.pitch_ratio") return {0.2, 8.0};
  if (k == "geometry.shaft_ratio") return {0.0, 0.9};
  throw InputError("(command line)", "--bounds", "(missing)",
                   "variable " + key + " has no default bounds: give --bounds " + key + "=LO,HI");
}

std::vector<design::DesignVariable> variables(const OptimizeArgs& a) {
  std::vector<design::DesignVariable> vars;
  for (const auto& v : split(a.vary, ',')) vars.push_back({v, 0, 0});
  if (vars.empty()) throw InputError("(command line)", "--vary", a.vary, "names no variable");
  std::vector<bool> given(vars.size(), false);
  for (const auto& b : a.bounds) {
    // VAR=LO,HI, or LO,HI for the first variable without bounds so far.
    const auto eq = b.find('=');
    const std::string name = eq == std::string::npos ? "" : b.substr(0, eq);
    const auto parts = split(eq == std::string::npos ? b : b.substr(eq + 1), ',');
    if (parts.size() != 2 || (eq != std::string::npos && name.empty()))
      throw InputError("(command line)", "--bounds", b, "must be LO,HI or VAR=LO,HI");
    std::size_t i = 0;
    if (name.empty()) {
      while (i < vars.size() && given[i]) ++i;
    } else {
      while (i < vars.size() && design::canonical_key(vars[i].key) != design::canonical_key(name))
        ++i;
    }
    if (i == vars.size())
      throw InputError("(command line)", "--bounds", b,
                       name.empty() ? "more --bounds than --vary variables"
                                    : "names a variable that --vary does not list");
    vars[i].lower = parse_number("--bounds", parts[0]);
    vars[i].upper = parse_number("--bounds", parts[1]);
    given[i] = true;
  }
  for (std::size_t i = 0; i < vars.size(); ++i)
    if (!given[i]) std::tie(vars[i].lower, vars[i].upper) = default_bounds(vars[i].key);
  return vars;
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}

}  // namespace

void add_optimize_command(CLI::App& app) {
  auto a = std::make_shared<OptimizeArgs>();
  CLI::App* sub = app.add_subcommand(
      "optimize",
      "Find the design (pitch ratio by default) with the largest discharge, the best efficiency "
      "or specific energy, or (--target-capacity) the least drive power at a given capacity, "
      "with NLopt");
  add_case_options(sub, a->c);
  sub->add_option("--objective", a->objective,
                  "discharge (max Q), efficiency (max Q/P), specific-energy (min P/mass flow), "
                  "power (min drive power at --target-capacity; the default there)")
      ->check(CLI::IsMember({"discharge", "efficiency", "specific-energy", "power"}))
      ->capture_default_str();
  sub->add_option(
         "--target-capacity", a->target_capacity,
         "Run every design at the screw speed that delivers this capacity (as solve --capacity: "
         "t/h, kg/h, kg/s or m3/h, e.g. 40t/h) and minimise the drive power omega n T P / eta "
         "there: W over operation.length with a barrel pressure (operation.barrel_pressure or "
         "inlet_head); per metre of screw without a length; per Pa without a pressure")
      ->type_name("VALUE[UNIT]");
  sub->add_option("--vary", a->vary,
                  "Comma-separated design variables: pitch_ratio, shaft_ratio or any numeric case "
                  "key (the grid stage takes at most 10: 3^n <= 1e5 points)")
      ->capture_default_str();
  sub->add_option("--bounds", a->bounds,
                  "Bounds of a variable: VAR=LO,HI, or LO,HI for the next variable in --vary order "
                  "(defaults: pitch_ratio 0.2,8; shaft_ratio 0,0.9)")
      ->type_name("[VAR=]LO,HI");
  sub->add_option("--max-power", a->max_power,
                  "Constraint: drive power <= W (one pitch; needs operation.barrel_pressure)")
      ->type_name("W")
      ->default_str("none");
  sub->add_option("--min-discharge", a->min_discharge, "Constraint: bulk discharge >= m^3/s")
      ->type_name("M3_S")
      ->default_str("none");
  sub->add_option(
         "--global", a->global,
         "Global stage: grid (bracketing sweep, at least 3^n points, at most 10 variables) or "
         "direct (NLopt GN_DIRECT_L, any number)")
      ->check(CLI::IsMember({"grid", "direct"}))
      ->capture_default_str();
  sub->add_option(
         "--grid-points", a->grid_points,
         "Grid points per variable (grid stage; 0 = 41 for closed forms, 21 for Ipopt closures)")
      ->capture_default_str();
  sub->add_option("--direct-evaluations", a->direct_evaluations, "Budget of the DIRECT stage")
      ->capture_default_str();
  sub->add_option("--max-evaluations", a->max_evaluations, "Budget of the local polish")
      ->capture_default_str();
  sub->add_option(
         "--xtol", a->xtol,
         "Relative step tolerance of the local polish (xtol_rel; 0 = 1e-11 for closed forms, 1e-7 "
         "for Ipopt closures)")
      ->capture_default_str();
  sub->add_flag("--json", a->json, "Print one JSON object instead of the text report");
  sub->add_option("--out", a->out, "Also write the JSON object to this file (atomically)")
      ->type_name("FILE.json");
  sub->callback([a, sub]() {
    throw CLI::RuntimeError(guarded([&]() {
      std::optional<CapacityTarget> target;
      if (!a->target_capacity.empty())
        target = parse_capacity("--target-capacity", a->target_capacity);
      const CaseSpec base = load_case_args(a->c);
      check_output_file(a->out);
      check_outputs_apart({{"case", a->c.path}, {"model.prior", base.model.prior_path}},
                          {{"--out", a->out}});
      design::OptimizeOptions o;
      o.objective = design::parse_objective(
          target && !sub->count("--objective") ? std::string("power") : a->objective);
      if (target) {
        o.target_capacity = target->si;
        o.target_volumetric = target->volumetric;
      }
      o.variables = variables(*a);
      if (sub->count("--max-power")) o.max_power_w = a->max_power;
      if (sub->count("--min-discharge")) o.min_discharge_m3_s = a->min_discharge;
      o.global = a->global == "direct" ? design::GlobalStage::direct : design::GlobalStage::grid;
      o.grid_points = a->grid_points;
      o.direct_evaluations = a->direct_evaluations;
      o.max_evaluations = a->max_evaluations;
      o.xtol_rel = a->xtol;
      const design::OptimizeResult r = design::optimize(base, o);
      note(fmt::format("optimize: {} model solves, {}, {:.3g} s", r.evaluations, r.algorithm,
                       r.seconds));

      nlohmann::json j;
      add_version_keys(j);
      j["optimum"] = nlohmann::json::object();
      for (const auto& [k, v] : r.optimum) j["optimum"][k] = v;
      j["objective"] = number_or_null(r.objective);
      j["objective_name"] = design::to_string(o.objective);
      j["objective_unit"] = r.objective_unit;
      j["evaluations"] = r.evaluations;
      j["global_evaluations"] = r.global_evaluations;
      j["algorithm"] = r.algorithm;
      j["stopping_reason"] = r.stopping_reason;
      j["status"] = to_string(r.status);
      j["message"] = r.message;
      j["seconds"] = r.seconds;
      if (o.max_power_w) j["constraints"]["max_power_w"] = *o.max_power_w;
      if (o.min_discharge_m3_s) j["constraints"]["min_discharge_m3_s"] = *o.min_discharge_m3_s;
      const double rpm = r.best_case.operation.speed_rad_s * 60 / (2 * kPi);
      if (target)
        j["capacity"] = {{"target", target->value},
                         {"unit", target->unit},
                         {"speed_rpm", rpm},
                         {"speed_rad_s", r.best_case.operation.speed_rad_s}};
      j["result"] = result_json(r.best_case, r.best);
      require_finite(j);
      if (!a->out.empty()) emit(a->out, j.dump(2) + "\n");
      if (a->json) {
        emit("", j.dump(2) + "\n");
      } else {
        std::string s = fmt::format("screwflow optimize: {}  ({})\n", base.name, base.source);
        s += fmt::format("  closure            {}\n", to_string(r.best.closure));
        for (const auto& [k, v] : r.optimum) s += fmt::format("  optimum {:<10} {:.10g}\n", k, v);
        s += fmt::format("  objective          {} = {:.10g} {}\n", design::to_string(o.objective),
                         r.objective, r.objective_unit);
        if (target)
          // The solved speed to 9 digits: re-entered, it meets the capacity to 1e-8.
          s += fmt::format("  target capacity    {:.6g} {} at screw speed {:.9g} rpm\n",
                           target->value, target->unit, rpm);
        s += fmt::format("  discharge          {:.6g} m^3/h, {:.6g} t/h\n",
                         3600 * r.best.discharge.bulk_m3_s, 3.6 * r.best.discharge.mass_kg_s);
        if (r.best.drive_power_w)
          s += fmt::format("  drive power        {:.6g} kW over {:.6g} m\n",
                           *r.best.drive_power_w / 1000, *r.best_case.operation.length_m);
        else if (r.best.power_w)
          s += fmt::format("  drive power        {:.6g} W (one pitch)\n", *r.best.power_w);
        s += fmt::format("  plug angle phi_b   {:.6g} deg\n", r.best.phi_b_rad * 180 / kPi);
        s += fmt::format("  evaluations        {} model solves ({} in the global stage)\n",
                         r.evaluations, r.global_evaluations);
        s += fmt::format("  algorithm          {}\n", r.algorithm);
        s += fmt::format("  stopping reason    {}\n", r.stopping_reason);
        s += fmt::format("  status             {}: {}\n", to_string(r.status), r.message);
        s += fmt::format("  time               {:.3g} s\n", r.seconds);
        emit("", s);
      }
      if (r.status != Status::converged) {
        std::cerr << "screwflow: optimize " << to_string(r.status) << ": " << r.message << "\n";
        return kExitFailed;
      }
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
