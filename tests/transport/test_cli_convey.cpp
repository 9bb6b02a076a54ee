// The convey and characteristic commands: JSON keys against the closed form, CSV, plot, exit codes.

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/core/kinematics.hpp"
#include "screwflow/model/closed_form.hpp"
#include "screwflow/model/solve.hpp"

using namespace screwflow;
using namespace screwflow::testing;

namespace {
void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

const char* kCase =
    "name = \"cli\"\n[geometry]\nbarrel_diameter = 0.038\nshaft_diameter = 0.013\npitch = 0.038\n"
    "[material]\nsolid_fraction = 0.6\nparticle_density = 2500\n"
    "[friction]\nbarrel = 0.5\nshaft = 0.3\nflight = 0.3\n[operation]\nspeed_rpm = 60\n"
    "[model]\nclosure = \"isotropic\"\n"
    "[conveyor]\nturns = 4\ninlet_pressure = 1000\noutlet_pressure = 2500\n";

std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(text);
  for (std::string line; std::getline(ss, line);) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}
}  // namespace

TEST_CASE("ConveyJsonHasTheKeysAndTheClosedFormFlow", "[transport][cli]") {
  const auto dir = scratch_dir("convey_json");
  write(dir / "c.toml", kCase);
  const CliRun r =
      run_cli("convey " + (dir / "c.toml").string() + " --json --csv " + (dir / "p.csv").string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key :
       {"status", "mass_flow_kg_s", "discharge_m3_s", "phi_b_deg_inlet", "phi_b_deg_outlet",
        "max_pressure_ratio", "profile", "torque_n_m", "power_w"})
    CHECK(j.contains(key));
  CHECK(j["status"] == "converged");
  // The exponential closed form: cos(phi) - K sin(phi) = M0 + (r_b^2 - r_s^2) ln 2.5 / (4 pi 4 mu_b
  // r_b^2).
  const CaseSpec c = load_case((dir / "c.toml").string());
  const ClosedForm cf = isotropic_coefficients(c.geometry, c.friction, PushShape::line);
  const double rb2 = 0.019 * 0.019, rs2 = 0.0065 * 0.0065;
  const auto phi =
      solve_closed_form(cf.k, cf.m + (rb2 - rs2) * std::log(2.5) / (16 * kPi * 0.5 * rb2));
  REQUIRE(phi);
  const double va = scaled_axial_velocity(c.geometry, *phi) * 2 * kPi * 0.019;
  CHECK(j["mass_flow_kg_s"].get<double>() ==
        Approx(2500 * 0.6 * va * c.geometry.annulus_area_m2()).epsilon(1e-8));
  CHECK(j["discharge_m3_s"].get<double>() ==
        Approx(va * c.geometry.annulus_area_m2()).epsilon(1e-8));
  CHECK(j["phi_b_deg_inlet"].get<double>() == Approx(*phi * 180 / kPi).epsilon(1e-8));
  const auto& prof = j["profile"];
  for (const char* key : {"z_m", "pressure_pa", "phi_b_deg"}) REQUIRE(prof[key].size() == 101);
  CHECK(prof["pressure_pa"].back().get<double>() == Approx(2500).epsilon(1e-9));
  const auto rows = read_csv(slurp((dir / "p.csv").string()));
  REQUIRE(rows.size() == 102);
  CHECK(rows[0][0] == "z_m");
  CHECK(rows[0][1] == "pressure_pa");
  CHECK(std::stod(rows[101][1]) == Approx(2500).epsilon(1e-9));
  // The table prints the same mass flow.
  const CliRun t = run_cli("convey " + (dir / "c.toml").string());
  REQUIRE(t.status == 0);
  CHECK_THAT(t.out, Catch::Contains("mass flow"));
}

TEST_CASE("ConveyStallAndBadInputExitCodes", "[transport][cli]") {
  const auto dir = scratch_dir("convey_codes");
  write(dir / "c.toml", kCase);
  const std::string c = (dir / "c.toml").string();
  const CliRun s = run_cli("convey " + c + " --json --set conveyor.outlet_pressure=1e30");
  REQUIRE(s.status == 0);  // stall is an answer, not a failure
  const auto j = nlohmann::json::parse(s.out);
  CHECK(j["status"] == "stall");
  CHECK(j["mass_flow_kg_s"].get<double>() == 0);
  CHECK(j["max_pressure_ratio"].get<double>() > 1);
  CHECK_THAT(s.err, Catch::Contains("stall"));
  const CliRun bad = run_cli("convey " + c + " --set conveyor.inlet_pressure=-1");
  CHECK(bad.status == 2);
  CHECK_THAT(bad.err, Catch::Contains("conveyor.inlet_pressure"));
  const CliRun closure = run_cli("convey " + c + " --set model.closure=paper");
  CHECK(closure.status == 2);
  CHECK_THAT(closure.err, Catch::Contains("model.closure"));
  const CliRun sheared =
      run_cli("convey " + c + " --set model.kinematics=sheared --set material.mu_s=0.4");
  CHECK(sheared.status == 2);
  CHECK_THAT(sheared.err, Catch::Contains("model.kinematics = sheared"));
  const CliRun range = run_cli("characteristic " + c + " --outlet-pressure 5:1:3");
  CHECK(range.status == 2);
  CHECK_THAT(range.err, Catch::Contains("--outlet-pressure"));
}

TEST_CASE("CharacteristicPastTheRangeOfDoublesFailsClearly", "[transport][cli]") {
  // 300 turns at mu_b = 0.5: the zero-flow pressure rise exp(int beta dz) passes 1e308. Each point
  // must fail with the reason (exit 1), no stall is claimed, and the JSON holds no null.
  const auto dir = scratch_dir("characteristic_overflow");
  write(dir / "c.toml", kCase);
  const std::string c = (dir / "c.toml").string();
  const CliRun r = run_cli("characteristic " + c +
                           " --set conveyor.turns=300 --outlet-pressure 2000:4000:2 --json");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("range of doubles"));
  CHECK_THAT(r.err, Catch::Contains("no stall point"));
  CHECK_THAT(r.out, !Catch::Contains("null"));
  const auto j = nlohmann::json::parse(r.out);
  for (const auto& pt : j["points"]) CHECK(pt["status"] == "failed");
}

TEST_CASE("AFailingGnuplotLeavesNoPlotAndNoTemporaryFile", "[transport][cli]") {
  const auto dir = scratch_dir("characteristic_bad_gnuplot");
  write(dir / "c.toml", kCase);
  ::setenv("SCREWFLOW_GNUPLOT", "false", 1);  // exits 1 without drawing
  const CliRun r = run_cli("characteristic " + (dir / "c.toml").string() +
                           " --outlet-pressure 1000:2000:2 --plot " + (dir / "c.png").string());
  ::unsetenv("SCREWFLOW_GNUPLOT");
  CHECK(r.status == 1);
  CHECK_THAT(r.err, Catch::Contains("gnuplot failed to draw"));
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    INFO(e.path());
    ++files;
  }
  CHECK(files == 1);  // c.toml only
}

TEST_CASE("CharacteristicIsMonotoneEndsAtStallAndMeetsSolve", "[transport][cli]") {
  const auto dir = scratch_dir("characteristic");
  write(dir / "c.toml", kCase);
  const std::string c = (dir / "c.toml").string() + " --set conveyor.turns=1";
  // The stall pressure of this case, from convey.
  const CliRun s = run_cli("convey " + c + " --json");
  REQUIRE(s.status == 0);
  const double stall = nlohmann::json::parse(s.out)["stall_outlet_pressure_pa"].get<double>();
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  const std::string plot = have_gnuplot ? " --plot " + (dir / "c.png").string() : "";
  // From the inlet pressure (zero rise, where it must meet solve) to beyond the stall pressure.
  const double b = 1.3 * stall;
  const CliRun r = run_cli("characteristic " + c + " --outlet-pressure 1000:" + std::to_string(b) +
                           ":21 --csv " + (dir / "c.csv").string() + " --script " +
                           (dir / "c.gp").string() + plot);
  INFO(r.err);
  REQUIRE(r.status == 0);
  const auto rows = read_csv(slurp((dir / "c.csv").string()));
  REQUIRE(rows.size() >= 22);
  CHECK(rows[0][0] == "outlet_pressure_pa");
  CHECK(rows[0][4] == "mass_flow_kg_s");
  const SolveResult fd = solve(load_case((dir / "c.toml").string(), {"conveyor.turns=1"}));
  double last = 1e300;
  bool stall_row = false;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const double p = std::stod(rows[i][0]), m = std::stod(rows[i][4]);
    if (p < stall) {
      CHECK(rows[i][2] == "converged");
      CHECK(m < last);
      last = m;
    } else {
      CHECK(m <= 1e-12);
    }
    if (rows[i][3] == "1") {
      stall_row = true;
      CHECK(p == Approx(stall).epsilon(1e-12));
    }
    if (p == 1000) CHECK(m == Approx(fd.discharge.mass_kg_s).epsilon(1e-10));
  }
  CHECK(stall_row);
  CHECK_THAT(slurp((dir / "c.gp").string()), Catch::Contains("$data << EOD"));
  if (have_gnuplot) {
    CHECK(std::filesystem::file_size(dir / "c.png") > 1000);
    std::size_t leftovers = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().filename().string().find(".tmp.") != std::string::npos) ++leftovers;
    CHECK(leftovers == 0);
  }
}

TEST_CASE("A pressure past the range of doubles is reported in a few digits", "[transport][cli]") {
  // 1e308 turns: ln P itself is about 1e142, which std::to_string printed with all 143 digits.
  const auto dir = scratch_dir("convey_lnp");
  write(dir / "c.toml", kCase);
  const CliRun r = run_cli("convey " + (dir / "c.toml").string() + " --set conveyor.turns=1e308");
  const std::string text = r.out + r.err;
  const auto at = text.find("ln P = ");
  REQUIRE(at != std::string::npos);
  const auto end = text.find(')', at);
  REQUIRE(end != std::string::npos);
  INFO(text.substr(at, end - at));
  CHECK(end - at < 7 + 16);
  std::filesystem::remove_all(dir);
}
