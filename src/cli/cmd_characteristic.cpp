// screwflow characteristic CASE.toml --outlet-pressure A:B:N[:log]: mass flow against back-pressure
// (convey at N outlet pressures from A to B Pa, evenly or logarithmically spaced, plus the stall
// point when it lies in [A, B]; without --outlet-pressure from the inlet to the stall pressure). CSV to stdout or --csv FILE; --plot FILE.{png,svg,pdf} draws it with gnuplot (which must
// be on PATH; Debian package gnuplot-nox); --script FILE.gp writes the gnuplot script with the data
// inline.

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>

#include <fmt/format.h>

#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/transport/transport.hpp"

namespace screwflow::cli {

namespace {

constexpr double kDeg = 180.0 / kPi;

struct CharacteristicArgs {
  CaseArgs c;
  std::string range;
  int points = 25;
  std::string csv;
  std::string plot;
  std::string script;
  bool json = false;
};

// N outlet pressures from a to b (n >= 2), evenly spaced, or evenly in ln P (P_k = a (b / a)^(k /
// (N - 1))); the ends exact.
std::vector<double> spaced(double a, double b, long n, bool log) {
  std::vector<double> p;
  for (long k = 0; k < n; ++k) {
    const double t = n == 1 ? 0.0 : static_cast<double>(k) / static_cast<double>(n - 1);
    // In logarithms: b / a overflows for 1e-300 and 1e300.
    p.push_back(log ? std::exp(std::log(a) + t * (std::log(b) - std::log(a))) : a + (b - a) * t);
  }
  p.front() = a;
  p.back() = b;
  return p;
}

struct Range {
  std::vector<double> pressures;
  bool log = false;
};

Range parse_range(const std::string& text) {
  const std::string rule =
      "--outlet-pressure must be A:B:N or A:B:N:log (logarithmic spacing; :lin is the default) "
      "with 0 < A <= B (Pa) and N >= 1 points";
  std::vector<std::string> parts;
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
  if (!text.empty() && text.back() == ':') parts.push_back("");  // getline drops a last empty
  Range r;
  if (parts.size() == 4) {
    if (parts[3] == "log")
      r.log = true;
    else if (parts[3] != "lin")
      throw UsageError(rule + " (got \"" + text + "\")");
    parts.pop_back();
  }
  if (parts.size() != 3) throw UsageError(rule + " (got \"" + text + "\")");
  double a = 0, b = 0;
  long n = 0;
  try {
    std::size_t ia = 0, ib = 0, in = 0;
    a = std::stod(parts[0], &ia);
    b = std::stod(parts[1], &ib);
    n = std::stol(parts[2], &in);
    if (ia != parts[0].size() || ib != parts[1].size() || in != parts[2].size())
      throw std::invalid_argument("trailing characters");
  } catch (const std::exception&) {
    throw UsageError(rule + " (got \"" + text + "\")");
  }
  if (!(a > 0) || !(b >= a) || n < 1 || n > 100000 || (n == 1 && b != a) || (n > 1 && b == a))
    throw UsageError(rule + " (got \"" + text + "\")");
  r.pressures = spaced(a, b, n, r.log);
  return r;
}

// Without --outlet-pressure: from the inlet pressure (zero rise) to the stall pressure, where the
// flow stops, logarithmically spaced when the stall pressure is more than 20 inlet pressures.
Range automatic_range(const CaseSpec& c, int points) {
  const Characteristic probe = characteristic(c, {c.conveyor.inlet_pressure_pa});
  const double a = probe.inlet_pressure_pa, b = probe.stall_outlet_pressure_pa;
  if (!(probe.max_pressure_ratio > 1) || !std::isfinite(b) || !(b > a))
    throw UsageError(
        "characteristic: no stall pressure to choose the range from (the flights self-lock or "
        "the zero-flow integration failed): give --outlet-pressure A:B:N");
  Range r;
  r.log = b / a > 20;
  r.pressures = spaced(a, b, points, r.log);
  return r;
}

std::string characteristic_csv(const Characteristic& ch) {
  std::string s =
      "outlet_pressure_pa,pressure_ratio,status,stall_point,mass_flow_kg_s,discharge_m3_s,"
      "phi_b_deg_inlet,phi_b_deg_outlet,torque_n_m,power_w,zero_rise\n";
  for (const auto& pt : ch.points) {
    const auto& r = pt.result;
    // Torque and power are empty cells where self-locking flights leave them undetermined.
    const auto cell = [&](double v) { return r.torque_determined ? fmt::format("{}", v) : ""; };
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", pt.outlet_pressure_pa,
                     pt.outlet_pressure_pa / ch.inlet_pressure_pa, to_string(r.status),
                     pt.is_stall_point ? 1 : 0, r.mass_flow_kg_s, r.discharge_m3_s,
                     r.phi_b_inlet_rad * kDeg, r.phi_b_outlet_rad * kDeg, cell(r.torque_n_m),
                     cell(r.power_w), pt.is_zero_rise ? 1 : 0);
  }
  return s;
}

nlohmann::json characteristic_json(const CaseSpec& c, const Characteristic& ch) {
  nlohmann::json j;
  add_version_keys(j);
  j["name"] = c.name;
  j["inlet_pressure_pa"] = ch.inlet_pressure_pa;
  j["stall_outlet_pressure_pa"] = ch.stall_outlet_pressure_pa;
  j["max_pressure_ratio"] = ch.max_pressure_ratio;
  j["points"] = nlohmann::json::array();
  for (const auto& pt : ch.points) {
    const auto& r = pt.result;
    j["points"].push_back(
        {{"outlet_pressure_pa", pt.outlet_pressure_pa},
         {"pressure_ratio", pt.outlet_pressure_pa / ch.inlet_pressure_pa},
         {"status", to_string(r.status)},
         {"message", r.message},
         {"stall_point", pt.is_stall_point},
         {"zero_rise", pt.is_zero_rise},
         {"mass_flow_kg_s", r.mass_flow_kg_s},
         {"discharge_m3_s", r.discharge_m3_s},
         {"phi_b_deg_inlet", r.phi_b_inlet_rad * kDeg},
         {"phi_b_deg_outlet", r.phi_b_outlet_rad * kDeg},
         {"torque_n_m",
          r.torque_determined ? nlohmann::json(r.torque_n_m) : nlohmann::json(nullptr)},
         {"power_w", r.torque_determined ? nlohmann::json(r.power_w) : nlohmann::json(nullptr)}});
  }
  return j;
}

// The gnuplot terminal for an output file, from its extension (svg, png, pdf as every --plot).
std::string terminal_for(const std::string& path) {
  return gnuplot_terminal(plot_format_for(path), 900, 600);
}

// A gnuplot script with the data inline; output_path empty leaves terminal and output to the
// caller.
std::string gnuplot_script(const CaseSpec& c, const Characteristic& ch, bool logx,
                           const std::string& terminal, const std::string& output_path) {
  std::string s = "# screwflow characteristic: mass flow against outlet (back-)pressure\n";
  // Names and paths go into single-quoted strings (no backquote substitution there) and comments
  // on one line: nothing from the input can run a command.
  s += fmt::format("# case {} ({}); inlet pressure {} Pa\n", one_line(c.name), one_line(c.source),
                   ch.inlet_pressure_pa);
  s += terminal;
  if (!output_path.empty()) s += "set output " + gnuplot_quote(output_path) + "\n";
  s += "$data << EOD\n";
  for (const auto& pt : ch.points)
    s += fmt::format("{} {} {}\n", pt.outlet_pressure_pa, pt.result.mass_flow_kg_s * 3600,
                     pt.is_stall_point ? 1 : 0);
  s += "EOD\n";
  s += "set title " + gnuplot_quote("screwflow characteristic: " + c.name) + "\n";
  s += "set xlabel 'outlet pressure [Pa]'\nset ylabel 'mass flow [kg/h]'\nset grid\n";
  s += "set key top right\nset yrange [0:*]\n";
  if (logx) s += "set logscale x\nset format x '%g'\n";
  s += fmt::format("set arrow from {0},graph 0 to {0},graph 1 nohead dashtype 2 lc rgb 'gray40'\n",
                   ch.inlet_pressure_pa);
  s +=
      fmt::format("set label 'P_out = P_in' at {},graph 0.95 offset 0.5,0\n", ch.inlet_pressure_pa);
  s += "plot $data using 1:2 with linespoints pt 7 ps 0.6 lw 2 title 'mass flow', \\\n";
  s += "     $data using 1:($3 > 0 ? $2 : 1/0) with points pt 6 ps 2 lw 2 lc rgb 'red' title "
       "'stall'\n";
  if (!output_path.empty()) s += "unset output\n";
  return s;
}

}  // namespace

void add_characteristic_command(CLI::App& app) {
  auto args = std::make_shared<CharacteristicArgs>();
  CLI::App* sub = app.add_subcommand(
      "characteristic",
      "Mass flow against back-pressure: convey at outlet pressures A..B (N points) plus the stall "
      "point; CSV, JSON and a gnuplot plot");
  add_case_options(sub, args->c);
  sub->add_option("--outlet-pressure", args->range,
                  "Outlet pressures from A to B Pa, N points, evenly spaced or (:log) evenly in "
                  "ln P, e.g. 1e2:1e6:20:log (default: from the inlet pressure to the stall "
                  "pressure, logarithmic when that is more than 20 inlet pressures)")
      ->type_name("A:B:N[:log]");
  sub->add_option("--points", args->points,
                  "Points of the default range (without --outlet-pressure)")
      ->check(CLI::Range(2, 100000));
  sub->add_option("--csv", args->csv, "Write the CSV to this file (atomically; default stdout)")
      ->type_name("FILE.csv");
  sub->add_flag("--json", args->json, "Print JSON to stdout instead of CSV");
  sub->add_option("--plot", args->plot, "Draw the curve with gnuplot into this file")
      ->type_name("FILE.{png,svg,pdf}");
  sub->add_option("--script", args->script,
                  "Write a gnuplot script with the data inline (atomically)")
      ->type_name("FILE.gp");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      Range range;
      if (!args->range.empty()) range = parse_range(args->range);
      if (!args->plot.empty()) terminal_for(args->plot);  // reject a bad extension before solving
      const CaseSpec c = load_case_args(args->c);
      for (const std::string* out : {&args->csv, &args->plot, &args->script})
        check_output_file(*out);
      check_outputs_apart(
          {{"case", args->c.path}, {"model.prior", c.model.prior_path}},
          {{"--csv", args->csv}, {"--plot", args->plot}, {"--script", args->script}});
      if (args->range.empty()) {
        range = automatic_range(c, args->points);
        note(fmt::format("characteristic: outlet pressures {:.6g} to {:.6g} Pa, {} points{}",
                         range.pressures.front(), range.pressures.back(), range.pressures.size(),
                         range.log ? ", logarithmic" : ""));
      }
      const Characteristic ch = characteristic(c, range.pressures);
      const std::string csv = characteristic_csv(ch);
      if (!args->csv.empty()) emit(args->csv, csv);
      if (args->json) {
        nlohmann::json j = characteristic_json(c, ch);
        require_finite(j);
        emit("", j.dump(2) + "\n");
      } else if (args->csv.empty()) {
        emit("", csv);
      }
      if (!args->script.empty()) emit(args->script, gnuplot_script(c, ch, range.log, "", ""));
      if (!args->plot.empty()) {
        const std::string terminal = terminal_for(args->plot);
        draw_with_gnuplot(args->plot, [&](const std::string& tmp) {
          return gnuplot_script(c, ch, range.log, terminal, tmp);
        });
      }
      bool failed = false;
      for (const auto& pt : ch.points)
        if (pt.result.status == ConveyStatus::failed) {
          failed = true;
          std::cerr << "screwflow: characteristic: outlet pressure " << pt.outlet_pressure_pa
                    << " Pa failed: " << pt.result.message << "\n";
        }
      // The stall pressure, a note (not under --quiet).
      if (quiet()) {
        // nothing
      } else if (ch.max_pressure_ratio > 0) {
        std::cerr << fmt::format(
            "screwflow: characteristic: stall at outlet pressure {:.6g} Pa (P_out / P_in = "
            "{:.6g})\n",
            ch.stall_outlet_pressure_pa, ch.max_pressure_ratio);
      } else if (!ch.points.empty() && !ch.points.front().result.torque_determined) {
        std::cerr << "screwflow: characteristic: no stall point: the flights self-lock, the screw "
                     "holds any pressure ratio (torque and power undetermined)\n";
      } else {
        std::cerr << "screwflow: characteristic: no stall point (the zero-flow integration "
                     "failed)\n";
      }
      return failed ? kExitFailed : kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
