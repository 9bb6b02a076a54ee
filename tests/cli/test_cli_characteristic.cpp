// characteristic through the real command line: logarithmic spacing, the range chosen from the
// stall pressure, and the bundled feeder case whose characteristic spans zero rise to stall.

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"

using namespace screwflow::testing;

namespace {

std::string feeder() {
  return source_path("cases/conveyor_feeder.toml");
}

nlohmann::json characteristic_json(const std::string& args) {
  const CliRun r = run_cli("characteristic " + args + " --json");
  INFO(args << "\n" << r.err);
  REQUIRE(r.status == 0);
  return nlohmann::json::parse(r.out);
}

// The points asked for: neither the inserted stall point nor the inserted zero-rise point.
std::vector<double> asked_pressures(const nlohmann::json& j) {
  std::vector<double> p;
  for (const auto& pt : j["points"])
    if (!pt["stall_point"].get<bool>() && !pt["zero_rise"].get<bool>())
      p.push_back(pt["outlet_pressure_pa"].get<double>());
  return p;
}

}  // namespace

TEST_CASE("CharacteristicLogSpacingIsEvenInLnP", "[cli][characteristic]") {
  const auto j = characteristic_json(feeder() + " --outlet-pressure 1e2:1e6:20:log");
  const std::vector<double> p = asked_pressures(j);
  REQUIRE(p.size() == 20);
  CHECK(p.front() == 100.0);
  CHECK(p.back() == 1e6);
  // Four decades in 19 equal steps of ln P.
  for (std::size_t k = 1; k < p.size(); ++k)
    CHECK(std::log(p[k] / p[k - 1]) == Approx(std::log(1e4) / 19).epsilon(1e-12));
  // ":lin" is the default spacing: equal steps in P.
  const std::vector<double> q =
      asked_pressures(characteristic_json(feeder() + " --outlet-pressure 1e3:1e5:5:lin"));
  REQUIRE(q.size() == 5);
  for (std::size_t k = 1; k < q.size(); ++k) CHECK(q[k] - q[k - 1] == Approx(24750.0));
  // A range of 600 decades: B / A overflowed and the last pressure was inf (exit 2, "outlet
  // pressure = inf" blamed on the case file); it is spaced in logarithms. Most of its points fail
  // (exit 1), each at the pressure asked for.
  {
    const CliRun r =
        run_cli("characteristic " + feeder() + " --outlet-pressure 1e-300:1e300:3:log --json");
    INFO(r.err);
    CHECK(r.status == 1);
    const std::vector<double> wide = asked_pressures(nlohmann::json::parse(r.out));
    REQUIRE(wide.size() == 3);
    CHECK(wide[0] == 1e-300);
    CHECK(wide[1] == Approx(1.0).epsilon(1e-12));
    CHECK(wide[2] == 1e300);
  }
  for (const std::string bad : {"1e2:1e6:20:logs", "1e2:1e6:20:", "1e2:1e6", "-1:1e6:20:log"}) {
    INFO(bad);
    const CliRun r = run_cli("characteristic " + feeder() + " --outlet-pressure " + bad);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Catch::Contains("--outlet-pressure"));
  }
}

TEST_CASE("CharacteristicWithoutARangeRunsFromZeroRiseToStall", "[cli][characteristic]") {
  const auto j = characteristic_json(feeder());
  const auto& pts = j["points"];
  REQUIRE(pts.size() == 25);  // --points default; the inserted points are the ends
  const double p_in = j["inlet_pressure_pa"].get<double>();
  const double p_stall = j["stall_outlet_pressure_pa"].get<double>();
  CHECK(p_in == 2000.0);
  CHECK(pts.front()["outlet_pressure_pa"].get<double>() == p_in);
  CHECK(pts.front()["zero_rise"].get<bool>());
  CHECK(pts.back()["outlet_pressure_pa"].get<double>() == p_stall);
  CHECK(pts.back()["stall_point"].get<bool>());
  CHECK(pts.back()["mass_flow_kg_s"].get<double>() == 0.0);
  // Worth plotting: the stall lies between one and three decades above the feed (logarithmic).
  CHECK(p_stall / p_in > 20);
  CHECK(p_stall / p_in < 1000);
  for (std::size_t k = 2; k + 1 < pts.size(); ++k)
    CHECK(std::log(pts[k]["outlet_pressure_pa"].get<double>() /
                   pts[k - 1]["outlet_pressure_pa"].get<double>()) ==
          Approx(std::log(p_stall / p_in) / 24).epsilon(1e-10));
  // The flow falls monotonically from zero rise to stall.
  for (std::size_t k = 1; k < pts.size(); ++k)
    CHECK(pts[k]["mass_flow_kg_s"].get<double>() < pts[k - 1]["mass_flow_kg_s"].get<double>());

  // Zero rise with constant geometry is the fully developed plug: the closed-form solve gives the
  // same mass flow as the integration along the screw.
  const CliRun s = run_cli("solve " + feeder() + " --json");
  REQUIRE(s.status == 0);
  CHECK(pts.front()["mass_flow_kg_s"].get<double>() ==
        Approx(nlohmann::json::parse(s.out)["discharge_kg_s"].get<double>()).epsilon(1e-8));

  // At zero flow d ln P / dpsi is the same at every section, so ln(P_stall / P_in) is
  // proportional to the number of turns: 2 turns give 2/3 of the 3 turns' log ratio.
  const auto two = characteristic_json(feeder() + " --set conveyor.turns=2 --points 5");
  CHECK(std::log(two["stall_outlet_pressure_pa"].get<double>() / p_in) ==
        Approx(std::log(p_stall / p_in) * 2 / 3).epsilon(1e-9));
  CHECK(two["points"].size() == 5);
}

TEST_CASE("CharacteristicPlotsTheBundledFeederInEveryFormat", "[cli][characteristic]") {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    WARN("gnuplot is not installed: plots not checked");
    return;
  }
  const auto dir = scratch_dir("screwflow_characteristic");
  for (const std::string ext : {"svg", "png", "pdf"}) {
    INFO(ext);
    const std::string f = (dir / ("feeder." + ext)).string();
    const CliRun r = run_cli("characteristic " + feeder() + " --plot " + f + " --quiet");
    REQUIRE(r.status == 0);
    CHECK(r.err.empty());  // --quiet: not even the stall note
    const std::string img = slurp(f);
    if (ext == "svg") CHECK_THAT(img, Catch::Contains("</svg>"));
    if (ext == "png") CHECK(img.substr(1, 3) == "PNG");
    if (ext == "pdf") CHECK(img.substr(0, 5) == "%PDF-");
  }
  // The script of an automatic logarithmic range draws a logarithmic pressure axis.
  const std::string gp = (dir / "feeder.gp").string();
  REQUIRE(run_cli("characteristic " + feeder() + " --script " + gp + " -q").status == 0);
  CHECK_THAT(slurp(gp), Catch::Contains("set logscale x"));
  const CliRun bad = run_cli("characteristic " + feeder() + " --plot " + (dir / "x.jpg").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains(".svg, .png or .pdf"));
}

TEST_CASE("ConveyPlotsPressureAndFlowAlongTheScrew", "[cli][characteristic][plot]") {
  const std::string c = source_path("cases/conveyor_tapered.toml");
  const auto dir = scratch_dir("screwflow_convey_plot");
  // A bad format is bad input before anything is solved or written.
  const CliRun bad = run_cli("convey " + c + " --plot " + (dir / "p.gif").string());
  CHECK(bad.status == 2);
  CHECK(bad.out.empty());
  CHECK_THAT(bad.err, Catch::Contains(".svg, .png or .pdf"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    WARN("gnuplot is not installed: plots not checked");
    return;
  }
  const CliRun plain = run_cli("convey " + c);
  REQUIRE(plain.status == 0);
  for (const std::string ext : {"svg", "png", "pdf"}) {
    INFO(ext);
    const std::string f = (dir / ("p." + ext)).string();
    const CliRun r = run_cli("convey " + c + " --plot " + f);
    REQUIRE(r.status == 0);
    CHECK(r.out == plain.out);  // the table is the same with or without the plot
    const std::string img = slurp(f);
    if (ext == "svg") {
      CHECK_THAT(img, Catch::Contains("</svg>"));
      CHECK_THAT(img, Catch::Contains("pressure [kPa]"));
      CHECK_THAT(img, Catch::Contains("bulk volume flow [m^3/h]"));
    }
    if (ext == "png") CHECK(img.substr(1, 3) == "PNG");
    if (ext == "pdf") CHECK(img.substr(0, 5) == "%PDF-");
  }
}

TEST_CASE("ValidatePlotsTheCampaignFigureFromTheCommittedData", "[cli][characteristic][plot]") {
  const auto dir = scratch_dir("screwflow_validate_plot");
  const std::string campaign = source_path("validation/campaign");
  const CliRun bad = run_cli("validate " + campaign + " --plot " + (dir / "v.jpeg").string());
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains(".svg, .png or .pdf"));
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    WARN("gnuplot is not installed: plots not checked");
    return;
  }
  const CliRun plain = run_cli("validate " + campaign);
  const std::string f = (dir / "campaign.svg").string();
  const CliRun r = run_cli("validate " + campaign + " --plot " + f);
  CHECK(r.status == plain.status);  // 1 when a judged case fails; the figure is drawn either way
  CHECK(r.out == plain.out);
  const std::string svg = slurp(f);
  CHECK_THAT(svg, Catch::Contains("</svg>"));
  // One panel per screw friction (and gravity), the DEM points and every closure named.
  for (const char* text : {"mu_screw = 0", "mu_screw = 0.3", "mu_screw = 0.5", "DEM (2 s.e.)",
                           "isotropic", "least-squares", "calibrated", "p / D_b"})
    CHECK_THAT(svg, Catch::Contains(text));
}
