// screwflow validate [DIR]: the model's closures against the DEM datasets of a campaign; --plot
// draws the campaign figure (V_a / (omega r_b) against p/D_b, DEM and closures) with gnuplot.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>

#include <fmt/format.h>

#include "common.hpp"
#include "result_json.hpp"
#include "screwflow/case/friction_json.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/validate/validate.hpp"

namespace screwflow::cli {

namespace {

// Whether a prediction has a velocity to show: it converged (or stuck, V_a = 0) to a finite number.
bool solved(const Prediction& p) {
  return (p.status == Status::converged || p.status == Status::stick) &&
         std::isfinite(p.scaled_axial_velocity);
}

struct ValidateArgs {
  std::string dir = "validation/campaign";
  bool json = false;
  std::string out;
  std::string plot;
};

// The campaign figure: V_a / (omega r_b) against p/D_b, one panel per screw friction (and per
// gravity), with the DEM points and their 2-standard-error bars, the rigid plug at the DEM's own
// phi_b (open stars), every closure at the contact friction, and the frictionless closed form
// pi x / (x^2 + pi^2) (x = p/D_b) as a grey curve. The data are inline; strings single-quoted.
std::string campaign_plot_script(const ValidationReport& rep, const std::string& format,
                                 const std::string& output_path) {
  std::map<std::string, std::vector<const DatasetValidation*>> groups;
  for (const auto& v : rep.cases)
    groups[fmt::format("mu_screw = {:g}{}", v.friction.shaft, v.gravity ? ", gravity" : "")]
        .push_back(&v);
  std::vector<std::string> closures;
  for (const auto& v : rep.cases)
    for (const auto& p : v.predictions)
      if (p.closure != "frictionless" && p.friction == FrictionSource::contact &&
          std::find(closures.begin(), closures.end(), p.closure) == closures.end())
        closures.push_back(p.closure);
  const int panels = std::max<int>(1, static_cast<int>(groups.size()));
  std::string s = gnuplot_terminal(format, std::min(2400, 420 * panels + 200), 520);
  s += "set output " + gnuplot_quote(output_path) + "\n";
  s += "set datafile missing '?'\nset grid\nset key top right font ',8'\n";
  s += "set xlabel 'p / D_b'\nset ylabel 'V_a / (omega r_b)'\nset yrange [0:*]\n";
  s += fmt::format("set multiplot layout 1,{} title {}\n", panels,
                   gnuplot_quote("screwflow validate: " + rep.directory +
                                 " (DEM with 2 s.e.; closures at the contact friction)"));
  constexpr const char* kColours[] = {"#0072b2", "#d55e00", "#009e73", "#cc79a7",
                                      "#e69f00", "#56b4e9", "#000000", "#f0e442"};
  int g = 0;
  for (auto& [title, cases] : groups) {
    std::sort(cases.begin(), cases.end(),
              [](const DatasetValidation* a, const DatasetValidation* b) {
                return a->pitch_ratio < b->pitch_ratio;
              });
    // Columns: p/D_b, DEM, 2 s.e., rigid plug at the DEM's phi_b, then one per closure.
    s += fmt::format("$D{} << EOD\n", g);
    for (const DatasetValidation* v : cases) {
      s +=
          fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}", v->pitch_ratio, v->dem.scaled_axial_velocity,
                      2 * v->dem.scaled_axial_velocity_stderr, v->rigid_plug_scaled_axial_velocity);
      for (const auto& name : closures) {
        std::string cell = "?";
        for (const auto& p : v->predictions)
          if (p.closure == name && p.friction == FrictionSource::contact && solved(p))
            cell = fmt::format("{:.9g}", p.scaled_axial_velocity);
        s += " " + cell;
      }
      s += "\n";
    }
    s += "EOD\n";
    s += "set title " + gnuplot_quote(title) + "\n";
    s += "set xrange [0.2:6]\n";
    s += "plot pi*x/(x*x + pi*pi) with lines lc rgb 'gray60' lw 1 title 'frictionless closed form'";
    for (std::size_t k = 0; k < closures.size(); ++k)
      s += fmt::format(
          ", \\\n     $D{} using 1:{} with linespoints lw 1.5 pt {} ps 0.7 lc rgb '{}' "
          "title {}",
          g, 5 + k, 4 + 2 * static_cast<int>(k % 6), kColours[k % 8], gnuplot_quote(closures[k]));
    s += fmt::format(
        ", \\\n     $D{} using 1:2:3 with yerrorbars pt 3 ps 1.5 lc rgb 'black' "
        "title 'DEM (2 s.e.)'",
        g);
    s += fmt::format(
        ", \\\n     $D{} using 1:4 with points pt 8 ps 1.3 lc rgb 'black' "
        "title 'rigid plug at the DEM phi_b'\n",
        g);
    if (g == 0) s += "unset key\n";  // the first panel's key names every curve
    ++g;
  }
  if (groups.empty()) s += "plot 0 notitle\n";
  s += "unset multiplot\nunset output\n";
  return s;
}

nlohmann::json report_json(const ValidationReport& rep) {
  nlohmann::json j;
  add_version_keys(j);
  j["directory"] = rep.directory;
  j["tolerance"] = rep.settings.tolerance;
  j["judged"] = rep.settings.judged;
  j["judged_friction"] = to_string(rep.settings.judged_friction);
  j["calibration"] = nlohmann::json::array();
  for (const auto& c : rep.calibrations)
    j["calibration"].push_back({{"friction", to_string(c.friction)},
                                {"lateral_stress_ratio", c.lateral_stress_ratio},
                                {"misfit", c.misfit},
                                {"evaluations", c.evaluations},
                                {"cases", rep.settings.calibration}});
  // The report names of the closures judged, in report order (each case has every one): the one list
  // the campaign scripts read instead of their own.
  j["closures"] = nlohmann::json::array();
  if (!rep.cases.empty())
    for (const auto& p : rep.cases.front().predictions)
      if (p.friction == FrictionSource::contact) j["closures"].push_back(p.closure);
  j["cases"] = nlohmann::json::array();
  for (const auto& v : rep.cases) {
    nlohmann::json c;
    c["name"] = v.name;
    c["pitch_ratio"] = v.pitch_ratio;
    c["friction"] = v.friction;                 // screwflow/case/friction_json.hpp
    c["mobilised_friction"] = v.dem.mobilised;  // flight: both faces, normal-load weighted
    c["gravity"] = v.gravity;
    c["calibration_case"] = v.calibration_case;
    c["dem"] = {{"scaled_axial_velocity", v.dem.scaled_axial_velocity},
                {"scaled_axial_velocity_stderr", v.dem.scaled_axial_velocity_stderr},
                {"phi_b_deg", v.dem.phi_b_deg},
                {"solid_fraction", v.dem.solid_fraction},
                {"particles", v.dem.particles}};
    nlohmann::json model = nlohmann::json::object();
    for (const auto& p : v.predictions) {
      const std::string key =
          p.friction == FrictionSource::contact ? p.closure : p.closure + "@mobilised";
      // A prediction that did not solve has no velocity and no error: null, not 0.0.
      const auto shown = [&](double x) { return solved(p) ? nlohmann::json(x) : nlohmann::json(); };
      nlohmann::json m = {{"scaled_axial_velocity", shown(p.scaled_axial_velocity)},
                          {"relative_error", shown(p.relative_error)},
                          {"phi_b_deg", p.phi_b_deg},
                          {"status", to_string(p.status)},
                          {"friction", to_string(p.friction)}};
      if (p.scaled_axial_velocity_min)
        m["scaled_axial_velocity_min"] = *p.scaled_axial_velocity_min;
      if (!p.message.empty()) m["message"] = p.message;
      model[key] = m;
    }
    c["model"] = model;
    c["residuals"] = {{"fz_over_rb_p", v.fz_residual}, {"exact_over_rb2_p", v.exact_residual}};
    c["dem"]["rigid_plug_scaled_axial_velocity"] = v.rigid_plug_scaled_axial_velocity;
    c["dem"]["status"] = v.dem_status;
    if (!v.dem_message.empty()) c["dem"]["message"] = v.dem_message;
    c["judged"] = v.judged;
    c["pass"] = v.pass;
    j["cases"].push_back(c);
  }
  j["pass"] = rep.all_pass();
  return j;
}

std::string report_table(const ValidationReport& rep) {
  std::string s;
  s += fmt::format(
      "screwflow validate: {}  (judged: {} with {} friction; tolerance: {:.0f} % of the "
      "DEM value or 2 standard errors, whichever is larger)\n",
      rep.directory, rep.settings.judged, to_string(rep.settings.judged_friction),
      100 * rep.settings.tolerance);
  for (const auto& c : rep.calibrations)
    s += fmt::format(
        "calibrated lateral-stress ratio K_w = {:.4g} ({} friction, rms misfit {:.3g}, "
        "{} evaluations)\n",
        c.lateral_stress_ratio, to_string(c.friction), c.misfit, c.evaluations);
  for (const auto& v : rep.cases) {
    s += fmt::format(
        "\n{}  p/d = {:g}, friction b/s/f = {:g}/{:g}/{:g} (mobilised {:.3f}/{:.3f}/{:.3f}), "
        "gravity {}{}\n",
        v.name, v.pitch_ratio, v.friction.barrel, v.friction.shaft, v.friction.flight,
        v.dem.mobilised.barrel, v.dem.mobilised.shaft, v.dem.mobilised.flight,
        v.gravity ? "on" : "off", v.calibration_case ? "  [calibration case]" : "");
    s += fmt::format(
        "  DEM      V_a/(w r_b) = {:.4f} +- {:.4f}   phi_b = {:.2f} deg   "
        "rigid-plug residuals: Fz {:.2e}, exact {:.2e}\n"
        "           rigid plug at this phi_b: V_a/(w r_b) = {:.4f} (DEM / rigid plug {:.3f})\n",
        v.dem.scaled_axial_velocity, v.dem.scaled_axial_velocity_stderr, v.dem.phi_b_deg,
        v.fz_residual, v.exact_residual, v.rigid_plug_scaled_axial_velocity,
        v.dem.scaled_axial_velocity / v.rigid_plug_scaled_axial_velocity);
    s += fmt::format("  {:<20} {:>9} {:>8} {:>9} {:>8} {:>9}\n", "closure", "contact", "error",
                     "mobilised", "error", "status");
    const std::size_t n = v.predictions.size() / 2;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& a = v.predictions[i];
      const auto& b = v.predictions[i + n];
      // A prediction that did not solve has no velocity and no error ("-", not 0.0000 and 0.0 %).
      const auto cells = [](const Prediction& p) {
        return solved(p) ? fmt::format("{:>9.4f} {:>7.1f}%", p.scaled_axial_velocity,
                                       100 * p.relative_error)
                         : fmt::format("{:>9} {:>8}", "-", "-");
      };
      s += fmt::format("  {:<20} {} {} {:>9}\n", a.closure, cells(a), cells(b),
                       std::string(to_string(a.status)) + "/" + to_string(b.status));
    }
    if (!v.judged)
      s += fmt::format("  NOT JUDGED: the DEM run {} ({})\n", v.dem_status, v.dem_message);
    else
      s += fmt::format("  {}\n", v.pass ? "PASS" : "FAIL");
  }
  s += fmt::format("\n{}\n", rep.all_pass() ? "all judged cases pass" : "some cases FAIL");
  return s;
}

// Throws UsageError when an output lies in a dataset's directory, whose files validate reads: a
// report written over a DEM run's summary.json or walls.csv would destroy the data it judged.
void check_outside_dataset(const DatasetValidation& v, const std::vector<NamedPath>& outputs) {
  for (const auto& [option, path] : outputs) {
    if (lies_in(path, v.directory))
      throw UsageError(option + " " + path + ": lies in the directory of dataset " + v.name + " (" +
                       v.directory + "), whose files validate reads; write it elsewhere");
  }
}

}  // namespace

void add_validate_command(CLI::App& app) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* sub = app.add_subcommand(
      "validate",
      "Compare every closure with the DEM datasets of a campaign directory (datasets.toml + one "
      "sub-directory per DEM run); exit status 1 if a case fails its tolerance");
  sub->add_option("dir", args->dir, "Campaign directory")->capture_default_str();
  sub->add_flag("--json", args->json, "Print the whole table as one JSON object");
  sub->add_option("--out", args->out, "Also write the JSON to this file (atomically)")
      ->type_name("FILE.json");
  sub->add_option("--plot", args->plot,
                  "Draw the campaign figure (V_a / (omega r_b) against p/D_b: DEM with 2 standard "
                  "errors, every closure, the frictionless closed form) with gnuplot")
      ->type_name("FILE.svg|png|pdf");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      std::string format;
      if (!args->plot.empty()) format = plot_format_for(args->plot);  // before any work
      check_output_file(args->out);
      check_output_file(args->plot);
      const std::vector<NamedPath> outputs = {{"--out", args->out}, {"--plot", args->plot}};
      check_outputs_apart({{"campaign's datasets.toml", args->dir + "/datasets.toml"}}, outputs);
      const ValidationReport rep = validate_campaign(args->dir);
      for (const DatasetValidation& v : rep.cases) check_outside_dataset(v, outputs);
      const nlohmann::json j = report_json(rep);
      require_finite(j);
      if (!args->out.empty()) emit(args->out, j.dump(2) + "\n");
      emit("", args->json ? j.dump(2) + "\n" : report_table(rep));
      if (!args->plot.empty())
        draw_with_gnuplot(args->plot, [&](const std::string& tmp) {
          return campaign_plot_script(rep, format, tmp);
        });
      return rep.all_pass() ? kExitOk : kExitFailed;
    }));
  });
}

}  // namespace screwflow::cli
