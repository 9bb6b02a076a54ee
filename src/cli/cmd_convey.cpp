// screwflow convey CASE.toml: the pressure along the screw between the inlet and the outlet
// pressure ([conveyor]), the mass flow that meets both, phi_b along the screw, torque and power;
// --plot draws pressure and flow along the screw with gnuplot (svg, png, pdf as every --plot).

#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "common.hpp"
#include "convey_json.hpp"
#include "result_json.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/transport/transport.hpp"

namespace screwflow::cli {

namespace {

constexpr double kDeg = 180.0 / kPi;

struct ConveyArgs {
  CaseArgs c;
  bool json = false;
  std::string out;
  std::string csv;
  std::string plot;
  int points = 101;
};

// Two panels against z: the pressure (kPa), and the bulk volume flow m / (rho_p nu(P)) (m^3/h)
// with phi_b (deg, right axis). The data are inline; every string is single-quoted.
std::string profile_plot_script(const CaseSpec& c, const ConveyResult& r, const std::string& format,
                                const std::string& output_path) {
  const auto& p = r.profile;
  std::string s = gnuplot_terminal(format, 900, 800);
  s += "set output " + gnuplot_quote(output_path) + "\n";
  s += "$d << EOD\n";
  const double rho = c.material.particle_density_kg_m3;
  for (std::size_t i = 0; i < p.z_m.size(); ++i)
    s += fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}\n", p.z_m[i], p.pressure_pa[i] / 1000,
                     r.mass_flow_kg_s / (rho * p.solid_fraction[i]) * 3600, p.phi_b_rad[i] * kDeg);
  s += "EOD\n";
  s += "set multiplot layout 2,1 title " +
       gnuplot_quote(fmt::format("screwflow convey: {}  ({}, {}; {:.4g} kg/h)", c.name,
                                 to_string(r.closure), to_string(r.status),
                                 r.mass_flow_kg_s * 3600)) +
       "\n";
  s += "set grid\nset key top left\nset lmargin 12\nset rmargin 12\n";
  s += "set xlabel 'z along the screw [m]'\nset ylabel 'pressure [kPa]'\n";
  s += "plot $d using 1:2 with lines lw 2 lc rgb '#0072b2' title 'barrel pressure P(z)'\n";
  s += "set ylabel 'bulk volume flow [m^3/h]'\nset y2label 'phi_b [deg]'\nset y2tics\n";
  s += "set yrange [0:*]\nset y2range [0:*]\nset key bottom right\n";
  s += "plot $d using 1:3 with lines lw 2 lc rgb '#d55e00' title 'bulk flow m/(rho_p nu)', \\\n"
       "     $d using 1:4 axes x1y2 with lines lw 2 dt 2 lc rgb '#009e73' title 'phi_b'\n";
  s += "unset multiplot\nunset output\n";
  return s;
}

std::string profile_csv(const ConveyResult& r) {
  const auto& p = r.profile;
  std::string s =
      "z_m,pressure_pa,phi_b_deg,solid_fraction,axial_velocity_m_s,pitch_m,shaft_diameter_m\n";
  for (std::size_t i = 0; i < p.z_m.size(); ++i)
    s += fmt::format("{},{},{},{},{},{},{}\n", p.z_m[i], p.pressure_pa[i], p.phi_b_rad[i] * kDeg,
                     p.solid_fraction[i], p.axial_velocity_m_s[i], p.pitch_m[i],
                     p.shaft_diameter_m[i]);
  return s;
}

std::string convey_table(const CaseSpec& c, const ConveyResult& r) {
  std::string s;
  auto row = [&](const char* label, double v, const char* unit) {
    s += fmt::format("  {:<36} {:>14.6g} {}\n", label, v, unit);
  };
  s += fmt::format("screwflow convey: {}  ({})\n\n", c.name, c.source);
  s += fmt::format("Results  (closure: {}, status: {})\n", to_string(r.closure),
                   to_string(r.status));
  s += fmt::format("  {}\n", r.message);
  row("length", r.length_m, "m");
  row("turns", r.turns, "-");
  row("inlet pressure", r.inlet_pressure_pa, "Pa");
  row("outlet pressure (requested)", r.outlet_pressure_pa, "Pa");
  row("largest pressure ratio (stall)", r.max_pressure_ratio, "-");
  row("stall outlet pressure", r.stall_outlet_pressure_pa, "Pa");
  row("mass flow", r.mass_flow_kg_s * 3600, "kg/h");
  row("bulk discharge at the outlet", r.discharge_m3_s * 3600, "m^3/h");
  row("bulk discharge at the inlet", r.inlet_discharge_m3_s * 3600, "m^3/h");
  row("phi_b at the inlet", r.phi_b_inlet_rad * kDeg, "deg");
  row("phi_b at the outlet", r.phi_b_outlet_rad * kDeg, "deg");
  if (r.torque_determined) {
    row("drive torque", r.torque_n_m, "N m");
    row("drive power", r.power_w, "W");
    row("input power (drive efficiency)", r.power_w / c.operation.drive_efficiency / 1000, "kW");
  } else {
    s += fmt::format("  {:<36} {:>14} (self-locking flights)\n", "drive torque and power",
                     "undetermined");
  }
  const auto& p = r.profile;
  if (!p.z_m.empty()) {
    s += "\nAlong the screw\n";
    s += fmt::format("  {:>10} {:>14} {:>10} {:>8} {:>12} {:>10} {:>10}\n", "z [m]", "P [Pa]",
                     "phi_b [deg]", "nu", "V_a [m/s]", "pitch [m]", "D_s [m]");
    const std::size_t n = p.z_m.size(), stride = std::max<std::size_t>(1, (n - 1) / 10);
    std::vector<std::size_t> rows;
    for (std::size_t i = 0; i < n; i += stride) rows.push_back(i);
    if (rows.back() != n - 1) rows.push_back(n - 1);  // always end on the outlet
    for (std::size_t i : rows)
      s += fmt::format("  {:>10.4g} {:>14.6g} {:>10.4f} {:>8.4f} {:>12.5g} {:>10.4g} {:>10.4g}\n",
                       p.z_m[i], p.pressure_pa[i], p.phi_b_rad[i] * kDeg, p.solid_fraction[i],
                       p.axial_velocity_m_s[i], p.pitch_m[i], p.shaft_diameter_m[i]);
  }
  return s;
}

}  // namespace

void add_convey_command(CLI::App& app) {
  auto args = std::make_shared<ConveyArgs>();
  CLI::App* sub = app.add_subcommand(
      "convey",
      "Pressure and phi_b along the screw between conveyor.inlet_pressure and "
      "conveyor.outlet_pressure, the mass flow that meets both (CVODE), torque and power");
  add_case_options(sub, args->c);
  sub->add_flag("--json", args->json, "Print one JSON object to stdout instead of the table");
  sub->add_option("--out", args->out, "Also write the JSON object to this file (atomically)")
      ->type_name("FILE.json");
  sub->add_option("--csv", args->csv, "Write the profile along the screw as CSV (atomically)")
      ->type_name("FILE.csv");
  sub->add_option("--points", args->points, "Profile points along the screw (ends included)")
      ->check(CLI::Range(2, 100000));
  sub->add_option("--plot", args->plot,
                  "Draw the pressure and the flow (bulk volume flow and phi_b) along the screw "
                  "with gnuplot into this file")
      ->type_name("FILE.svg|png|pdf");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      std::string format;
      if (!args->plot.empty()) format = plot_format_for(args->plot);  // before any work
      const CaseSpec c = load_case_args(args->c);
      for (const std::string* f : {&args->out, &args->csv, &args->plot}) check_output_file(*f);
      check_outputs_apart({{"case", args->c.path}, {"model.prior", c.model.prior_path}},
                          {{"--out", args->out}, {"--csv", args->csv}, {"--plot", args->plot}});
      ConveyOptions o;
      o.profile_points = args->points;
      const ConveyResult r = convey(c, o);
      note(fmt::format("convey: {} integrations, {} CVODE steps, {:.3g} s", r.root_iterations,
                       r.ode_steps, r.seconds));
      const nlohmann::json j = convey_json(c, r);
      require_finite(j);
      if (!args->out.empty()) emit(args->out, j.dump(2) + "\n");
      if (!args->csv.empty()) emit(args->csv, profile_csv(r));
      emit("", args->json ? j.dump(2) + "\n" : convey_table(c, r));
      if (!args->plot.empty()) {
        if (r.profile.z_m.empty())
          throw std::runtime_error("convey --plot " + args->plot + ": no profile to draw (" +
                                   r.message + ")");
        draw_with_gnuplot(args->plot, [&](const std::string& tmp) {
          return profile_plot_script(c, r, format, tmp);
        });
      }
      if (r.status != ConveyStatus::converged)
        std::cerr << "screwflow: convey " << to_string(r.status) << ": " << r.message << "\n";
      return r.usable() ? kExitOk : kExitFailed;
    }));
  });
}

}  // namespace screwflow::cli
