// screwflow sweep CASE.toml --param KEY --from A --to B --points N [--param2 ...] [--closures a,b]
//   [--csv FILE] [--columns a,b,c] [--json] [--plot FILE.svg|png]: a one- or two-way table of
//   solve() results.
//
// The table has one row per point and fixed columns (cli/sweep_columns.hpp, docs/studies.md): the
// swept parameter(s) first ("sweep.<key>"), then the same result columns for every case and
// closure, scalar fields of `solve --json` flattened to dotted keys (residuals.Fz,
// case.geometry.pitch_m, ...); a value the case or closure does not give is an empty cell (null in
// --json). --columns picks columns (in the order given); --json writes the same rows as JSON Lines,
// each with schema_version and screwflow_version. solver.seconds is not a column: it is a
// wall-clock time, not a result, and keeping it would make the table differ from run to run.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"
#include "sweep_columns.hpp"

namespace screwflow::cli {

namespace {

struct SweepArgs {
  CaseArgs c;
  std::string param, param2;
  double from = 0, to = 0, from2 = 0, to2 = 0;
  int points = 21, points2 = 5;
  std::string closures;
  std::string csv, plot;
  std::string columns;
  bool json = false;
};

Closure parse_closure_name(const std::string& s) {
  if (const auto c = closure_from_name(s)) return *c;
  std::string names;
  for (const std::string& n : closure_names()) names += (names.empty() ? "" : ", ") + n;
  throw InputError("(command line)", "--closures", s, "must be a comma-separated list of " + names);
}

std::string csv_cell(const nlohmann::json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) {
    std::string s = "\"";
    for (char ch : v.get<std::string>()) s += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return s + "\"";
  }
  if (v.is_number_float()) return fmt_number(v.get<double>());
  return v.dump();  // integers, booleans
}

// The columns of the table: all (the swept keys, then sweep_columns()), or those of --columns in the
// order given. Throws UsageError for a name that is not a column.
std::vector<std::string> table_columns(const design::SweepSpec& spec, const std::string& chosen) {
  const auto key = [](const std::string& k) {
    try {
      return "sweep." + design::canonical_key(k);
    } catch (const InputError&) {
      return "sweep." + k;  // run_sweep reports the unknown key
    }
  };
  std::vector<std::string> all = {key(spec.param.key)};
  if (spec.param2) all.push_back(key(spec.param2->key));
  for (const auto& c : sweep_columns()) all.push_back(c.name);
  if (chosen.empty()) return all;
  std::vector<std::string> out;
  std::stringstream ss(chosen);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    if (std::find(all.begin(), all.end(), item) == all.end())
      throw UsageError("--columns: '" + item +
                       "' is not a column of the sweep table (the columns are listed in "
                       "docs/studies.md; the swept keys are " +
                       all[0] + (spec.param2 ? " and " + all[1] : std::string()) + ")");
    out.push_back(item);
  }
  if (out.empty()) throw UsageError("--columns: no column given");
  return out;
}

std::vector<nlohmann::json> sweep_rows(const std::vector<design::SweepPoint>& pts) {
  std::vector<nlohmann::json> rows;
  rows.reserve(pts.size());
  for (const auto& p : pts) rows.push_back(sweep_row(p.values, p.spec, p.result));
  return rows;
}

std::string sweep_csv(const std::vector<nlohmann::json>& rows,
                      const std::vector<std::string>& header) {
  std::string out;
  for (std::size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += "\n";
  for (const auto& row : rows) {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (i) out += ",";
      const auto it = row.find(header[i]);
      if (it != row.end()) out += csv_cell(*it);
    }
    out += "\n";
  }
  return out;
}

std::string sweep_jsonl(const std::vector<nlohmann::json>& rows,
                        const std::vector<std::string>& header) {
  std::string out;
  for (const auto& row : rows) {
    nlohmann::json j = nlohmann::json::object();
    add_version_keys(j);
    for (const auto& k : header) j[k] = row.at(k);
    require_finite(j);
    out += j.dump() + "\n";
  }
  return out;
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  CLI::App* sub = app.add_subcommand(
      "sweep",
      "Solve a case over a range of one case key (or a two-way table of two) and write a CSV "
      "and a plot");
  add_case_options(sub, a->c);
  sub->add_option("--param", a->param,
                  "Case key to vary, e.g. geometry.pitch_ratio, friction.flight, "
                  "geometry.shaft_diameter, operation.speed_rpm (also geometry.shaft_ratio = "
                  "D_s/D_b)")
      ->required();
  sub->add_option("--from", a->from, "First value (the key's case-file unit)")->required();
  sub->add_option("--to", a->to, "Last value")->required();
  sub->add_option("--points", a->points,
                  "Number of values, from and to included (a sweep has at most 1e5 points in all: "
                  "closures x --points x --points2)")
      ->capture_default_str();
  sub->add_option("--param2", a->param2, "Second key, for a two-way table (varies slowest)");
  sub->add_option("--from2", a->from2, "First value of --param2");
  sub->add_option("--to2", a->to2, "Last value of --param2");
  sub->add_option("--points2", a->points2, "Number of values of --param2")->capture_default_str();
  sub->add_option("--closures", a->closures,
                  "Comma-separated closures, one sweep each (default: the case's model.closure)")
      ->type_name("a,b,c");
  sub->add_option("--csv", a->csv, "Write the table here (atomically; default: stdout)")
      ->type_name("FILE.csv");
  sub->add_option("--columns", a->columns,
                  "Only these columns, in this order (names as in the CSV header, e.g. "
                  "sweep.geometry.pitch_ratio,status,scaled_axial_velocity)")
      ->type_name("a,b,c");
  sub->add_flag("--json", a->json,
                "Write the table as JSON Lines (one object per point, the same columns, null for "
                "an empty cell) instead of CSV");
  sub->add_option("--plot", a->plot,
                  "Draw V_a/(omega r_b), discharge and power against --param with gnuplot")
      ->type_name("FILE.svg|FILE.png");
  sub->callback([a, sub]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec base = load_case_args(a->c);
      design::SweepSpec spec;
      spec.param = {a->param, a->from, a->to, a->points};
      if (!a->param2.empty()) {
        if (sub->count("--from2") == 0 || sub->count("--to2") == 0)
          throw UsageError("--param2 needs --from2 and --to2");
        spec.param2 = design::SweepAxis{a->param2, a->from2, a->to2, a->points2};
      } else if (sub->count("--from2") || sub->count("--to2") || sub->count("--points2")) {
        throw UsageError("--from2, --to2 and --points2 need --param2");
      }
      if (!a->closures.empty()) {
        std::stringstream ss(a->closures);
        for (std::string item; std::getline(ss, item, ',');)
          if (!item.empty()) spec.closures.push_back(parse_closure_name(item));
      }
      // Values from the command line are blamed on it, not on the case file.
      for (const auto& [opt, v] : {std::pair{"--from", a->from}, std::pair{"--to", a->to},
                                   std::pair{"--from2", a->from2}, std::pair{"--to2", a->to2}})
        if (!std::isfinite(v))
          throw InputError(std::string("sweep ") + opt, "", "",
                           fmt::format("{} = {}: must be a finite number", opt, v));
      const std::vector<std::string> header = table_columns(spec, a->columns);
      if (!a->plot.empty()) design::plot_terminal_for(a->plot);  // bad extension: fail before work
      check_output_file(a->csv);
      check_output_file(a->plot);
      check_outputs_apart({{"case", a->c.path}, {"model.prior", base.model.prior_path}},
                          {{"--csv", a->csv}, {"--plot", a->plot}});
      std::vector<design::SweepPoint> pts;
      try {
        pts = design::run_sweep(base, spec);
      } catch (const InputError& e) {
        // The case itself was valid: a rule broken now is broken by a swept value.
        if (e.file() != base.source) throw;
        std::string from = "sweep --param " + a->param + " (--from/--to)";
        if (!a->param2.empty()) from = "sweep --param " + a->param + " / --param2 " + a->param2;
        throw InputError(from, e.key(), e.value(), e.rule());
      }
      const std::vector<nlohmann::json> rows = sweep_rows(pts);
      emit(a->csv, a->json ? sweep_jsonl(rows, header) : sweep_csv(rows, header));
      if (!a->plot.empty()) {
        // The sweep plot puts the case name in gnuplot's double-quoted strings, where a backquote
        // would run a command: the plot's copy of the name has none.
        std::vector<design::SweepPoint> shown = pts;
        for (auto& p : shown)
          for (char& ch : p.spec.name)
            if (ch == '`') ch = '\'';
        design::write_sweep_plot(shown, spec, a->plot);
      }
      std::size_t failed = 0, stick = 0;
      for (const auto& p : pts) {
        failed += p.result.usable() ? 0 : 1;
        stick += p.result.status == Status::stick ? 1 : 0;
      }
      if (!a->csv.empty()) {
        std::string s =
            fmt::format("screwflow sweep: {} points ({} stick, {} failed) -> {}{}\n", pts.size(),
                        stick, failed, a->csv, a->plot.empty() ? "" : ", " + a->plot);
        emit("", s);
      }
      if (failed) {
        std::cerr << "screwflow: sweep: " << failed << " of " << pts.size()
                  << " points failed (status in the CSV); first: ";
        for (const auto& p : pts)
          if (!p.result.usable()) {
            std::cerr << to_string(p.closure) << " at " << p.values[0].first << " = "
                      << p.values[0].second << ": " << p.result.message << "\n";
            break;
          }
        return kExitFailed;
      }
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
