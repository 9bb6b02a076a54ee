// The sheared kinematics through the real command line: the case keys, the rheology table, the
// JSON and field outputs, and the rigid-plug limit of a strong bulk.

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"

using namespace screwflow::testing;
using nlohmann::json;

namespace {

std::string campaign_case(const std::string& name) {
  return source_path("validation/campaign/" + name + "/case.toml");
}

json solve_json(const std::string& args, CliRun* raw = nullptr) {
  const CliRun r = run_cli("solve " + args + " --json");
  if (raw) *raw = r;
  INFO(r.err);
  REQUIRE(!r.out.empty());
  return json::parse(r.out);
}

// run_cli with one environment variable set for the command.
CliRun run_cli_env(const std::string& env, const std::string& args) {
  const auto dir = scratch_dir("sheared_cli_env");
  const std::string out = (dir / "out").string(), err = (dir / "err").string();
  const std::string cmd = env + " " + SCREWFLOW_CLI + " " + args + " >" + out + " 2>" + err;
  const int raw = std::system(cmd.c_str());
  CliRun r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

}  // namespace

TEST_CASE("ShearedSolveKeepsEveryRigidPlugKeyAndAddsKinematicsAndProfiles", "[sheared][cli]") {
  const std::string c = campaign_case("pd1_mu0.5");
  const json rigid = solve_json(c);
  CliRun raw;
  const json sh = solve_json(c + " --set model.kinematics=sheared", &raw);
  INFO(raw.err);
  CHECK(raw.status == 0);
  CHECK(sh["status"] == "converged");
  CHECK(sh["kinematics"] == "sheared");
  CHECK(rigid["kinematics"] == "rigid-plug");
  // Every key of the rigid-plug result, except the closed forms' own coefficients K and M (which
  // the numerical closures do not report either).
  for (auto it = rigid.begin(); it != rigid.end(); ++it) {
    if (it.key() == "K" || it.key() == "M") continue;
    INFO(it.key());
    CHECK(sh.contains(it.key()));
  }
  // Profiles: nodes from the shaft to the barrel (r_s = 2.75 mm, r_b = 8 mm), one value each.
  const auto& p = sh["profiles"];
  REQUIRE(p["r_m"].size() > 2);
  CHECK(p["v_theta_m_s"].size() == p["r_m"].size());
  CHECK(p["v_z_m_s"].size() == p["r_m"].size());
  CHECK(p["r_m"].front().get<double>() == Approx(0.00275).epsilon(1e-12));
  CHECK(p["r_m"].back().get<double>() == Approx(0.008).epsilon(1e-12));
  // The rigid plug's profiles: v_theta = Omega r, v_z = V_a.
  const auto& q = rigid["profiles"];
  const double omega_plug = rigid["plug_angular_velocity_rad_s"].get<double>();
  for (std::size_t i = 0; i < q["r_m"].size(); ++i) {
    CHECK(q["v_theta_m_s"][i].get<double>() ==
          Approx(omega_plug * q["r_m"][i].get<double>()).epsilon(1e-12));
    CHECK(q["v_z_m_s"][i].get<double>() ==
          Approx(rigid["axial_velocity_m_s"].get<double>()).epsilon(1e-12));
  }
  // The bulk comes from the rheology table by the [dem] particles (cases/rheology.toml:
  // campaign-k1e4, mu_s = 0.3562, mu_2 = 0.83, I_0 = 0.54).
  CHECK(sh["rheology"]["mu_s"].get<double>() == Approx(0.3562));
  CHECK(sh["rheology"]["mu_2"].get<double>() == Approx(0.83));
  CHECK(sh["rheology"]["I_0"].get<double>() == Approx(0.54));
  CHECK(sh["rheology"]["source"].get<std::string>().find("campaign-k1e4") != std::string::npos);
  // Discharge and kinematics are the field's: Q = V_a pi (r_b^2 - r_s^2).
  const double va = sh["axial_velocity_m_s"].get<double>();
  CHECK(sh["discharge_m3_s"].get<double>() ==
        Approx(va * M_PI * (0.008 * 0.008 - 0.00275 * 0.00275)).epsilon(1e-9));
  CHECK(sh["scaled_axial_velocity"].get<double>() == Approx(va / (20.0 * 0.008)).epsilon(1e-12));
  // The field's own wall loads: the barrel's mean normal stress is the normalisation, Pb0 = p;
  // only the exact relation of the plug's balances is formed; the rigid plug has no "walls".
  CHECK(sh["balances"] == "field");
  for (const char* k : {"Fr", "Ft", "Fz", "Tr", "Tt", "Tz"}) CHECK(sh["residuals"][k].is_null());
  CHECK(std::abs(sh["residuals"]["exact"].get<double>()) < 1e-12);
  CHECK(sh["moments"]["Pb0"].get<double>() == Approx(0.016).epsilon(1e-9));  // p = 2 D_b x 1
  // The walls' mean normal stress is of P_n's smooth positive part (P_n + sqrt(P_n^2 + f^2)) / 2,
  // f = 1e-3, within f^2 / (4 P_n) of P_n: the barrel's is 1 to that (P_n >= 0.05 here).
  CHECK(sh["walls"]["barrel"]["mean_normal_stress"].get<double>() == Approx(1.0).epsilon(1e-5));
  for (const char* w : {"barrel", "shaft", "leading", "trailing"}) {
    INFO(w);
    CHECK(sh["walls"][w]["mobilised_friction"].get<double>() > 0.0);
    CHECK(sh["walls"][w]["mobilised_friction"].get<double>() <= 0.5 + 1e-9);  // contact friction
    CHECK(sh["walls"][w]["axial_friction"].is_number());
  }
  CHECK(sh["side_resultants"]["Pbar"].get<double>() > 0.0);
  CHECK(!rigid.contains("walls"));
  CHECK(rigid["balances"] == "corrected");
}

TEST_CASE("AStrongBulkThroughTheCaseGivesTheRigidPlugModelsDischarge", "[sheared][cli]") {
  // Frictionless screw: the rigid plug's V_a is the closed form whatever the pressures, so a very
  // strong bulk (mu_s = 5) must reproduce the rigid-plug model; the residual difference is the
  // viscosity mu P / eps of the regularised bulk below yield (eps = 2e-2).
  for (const char* name : {"pd2_mu0", "pd4_mu0"}) {
    const std::string c = campaign_case(name);
    const json rigid = solve_json(c);
    const json sh = solve_json(c + " --set model.kinematics=sheared --set material.mu_s=5");
    INFO(name << ": " << sh["message"]);
    REQUIRE(sh["status"] == "converged");
    CHECK(sh["rheology"]["source"] == "[material]");
    CHECK(sh["scaled_axial_velocity"].get<double>() ==
          Approx(rigid["scaled_axial_velocity"].get<double>()).epsilon(5e-4));
  }
}

TEST_CASE("ShearedKinematicsBadInputIsExitTwoWithTheRule", "[sheared][cli]") {
  const std::string c = campaign_case("pd2_mu0.3");
  {
    // A particle set that is not in the table names the command that calibrates it.
    const CliRun r =
        run_cli("solve " + c + " --set model.kinematics=sheared --set dem.particle_friction=0.3");
    CHECK(r.status == 2);
    CHECK(r.err.find("screwflow rheometry") != std::string::npos);
    CHECK(r.err.find("particle_friction") != std::string::npos);
  }
  {
    const CliRun r = run_cli("solve " + c + " --set model.kinematics=plug");
    CHECK(r.status == 2);
    CHECK(r.err.find("model.kinematics") != std::string::npos);
  }
  {
    // No [dem] section and no [material] mu_s: nothing to take the bulk from.
    const CliRun r = run_cli("solve " + source_path("cases/friction_isotropic.toml") +
                             " --set model.kinematics=sheared");
    CHECK(r.status == 2);
    CHECK(r.err.find("material.mu_s") != std::string::npos);
  }
  {
    const CliRun r = run_cli("solve " + c + " --set material.mu_s=0.4 --set material.mu_2=0.3");
    CHECK(r.status == 2);
    CHECK(r.err.find("material.mu_2") != std::string::npos);
  }
  {
    const CliRun r = run_cli("solve " + c + " --out-fields /dev/null");
    CHECK(r.status == 2);
    CHECK(r.err.find("--out-fields") != std::string::npos);
  }
}

TEST_CASE("TheRheologyTableIsFoundThroughScrewflowDataDir", "[sheared][cli]") {
  // A table of its own, with a different mu_s for the same particles, wins over the bundled one.
  const auto dir = scratch_dir("sheared_table");
  std::ifstream in(source_path("cases/rheology.toml"));
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("mu_s = 0.3562");
  REQUIRE(at != std::string::npos);
  text.replace(at, 13, "mu_s = 0.4000");
  std::ofstream((dir / "rheology.toml").string()) << text;
  const std::string c = campaign_case("pd1_mu0");
  const CliRun r = run_cli("solve " + c + " --set model.kinematics=sheared --json");
  const CliRun mine = run_cli_env("SCREWFLOW_DATA_DIR=" + dir.string(),
                                  "solve " + c + " --set model.kinematics=sheared --json");
  REQUIRE(r.status == 0);
  REQUIRE(mine.status == 0);
  CHECK(json::parse(r.out)["rheology"]["mu_s"].get<double>() == Approx(0.3562));
  CHECK(json::parse(mine.out)["rheology"]["mu_s"].get<double>() == Approx(0.4));
}

TEST_CASE("OutFieldsWritesTheMapsAndSweepUsesTheSameSolve", "[sheared][cli]") {
  const auto dir = scratch_dir("sheared_fields");
  const std::string f = (dir / "fields.csv").string();
  const std::string c = campaign_case("pd2_mu0.3");
  CliRun raw;
  const json sh = solve_json(c + " --set model.kinematics=sheared --out-fields " + f, &raw);
  REQUIRE(raw.status == 0);
  std::ifstream in(f);
  std::string line;
  std::getline(in, line);
  CHECK(line == "r_m,zeta_m,v_r_m_s,v_theta_m_s,v_z_m_s,pressure_scaled");
  int rows = 0;
  double zmax = 0.0;
  while (std::getline(in, line)) {
    ++rows;
    zmax = std::max(zmax, std::stod(line.substr(line.find(',') + 1)));
  }
  // Default mesh 6 x 12 Q2 elements: 13 x 25 velocity nodes over zeta in [0, p], p = 2 D_b.
  CHECK(rows == 13 * 25);
  CHECK(zmax == Approx(0.032).epsilon(1e-9));
  // sweep solves through the same entry point: its point at p/d 2 is this case's V_a.
  const CliRun s = run_cli("sweep " + c +
                           " --set model.kinematics=sheared --param geometry.pitch_ratio "
                           "--from 2 --to 3 --points 2 --json");
  REQUIRE(s.status == 0);
  const json row = json::parse(s.out.substr(0, s.out.find('\n')));
  CHECK(row["scaled_axial_velocity"].get<double>() ==
        Approx(sh["scaled_axial_velocity"].get<double>()).epsilon(1e-12));
}

TEST_CASE("TheWallLayerLawReadsTheTablesCurvesAndIsOffWithoutThem", "[sheared][cli][wall-law]") {
  // The bundled table with every lateral_* line removed (no curves: the law is off, the walls are
  // Coulomb at the contact friction, the result is the default's), then with a one-point curve
  // f = 0.3 on the 0.5 barrel, which is Coulomb at smooth_min(0.5, 0.3) (docs/sheared.md 3).
  const auto dir = scratch_dir("sheared_wall_law");
  std::ifstream in(source_path("cases/rheology.toml"));
  std::string bare;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("lateral_", 0) != 0 && line.rfind("transverse_", 0) != 0) bare += line + "\n";
  std::ofstream((dir / "rheology.toml").string()) << bare;
  const std::string c = campaign_case("pd1_mu0");
  const std::string env = "SCREWFLOW_DATA_DIR=" + dir.string();
  const std::string sheared = "solve " + c + " --set model.kinematics=sheared --json";
  const CliRun off = run_cli_env(env, sheared);
  const CliRun none = run_cli_env(env, sheared + " --set model.wall_law=layer");
  REQUIRE(off.status == 0);
  REQUIRE(none.status == 0);
  const json a = json::parse(off.out), b = json::parse(none.out);
  CHECK(b["scaled_axial_velocity"].get<double>() == a["scaled_axial_velocity"].get<double>());
  CHECK(b["message"].get<std::string>().find("contact friction: barrel, shaft, flight") !=
        std::string::npos);
  const auto at = bare.find("friction = 0.5\nslip_limit = 0.199");
  REQUIRE(at != std::string::npos);
  std::string one = bare;
  one.insert(at, "lateral_ratio = [1.0]\nlateral_slip_limit = [0.3]\n");
  std::ofstream((dir / "rheology.toml").string()) << one;
  const CliRun law = run_cli_env(env, sheared + " --set model.wall_law=layer");
  const double smin = 0.5 * (0.5 + 0.3 - std::sqrt(0.2 * 0.2 + 1e-4));
  std::ostringstream mu;
  mu.precision(17);
  mu << smin;
  const CliRun coulomb = run_cli_env(env, sheared + " --set friction.barrel=" + mu.str());
  REQUIRE(law.status == 0);
  REQUIRE(coulomb.status == 0);
  const json l = json::parse(law.out), k = json::parse(coulomb.out);
  CHECK(l["message"].get<std::string>().find("layer law f(K) from") != std::string::npos);
  CHECK(l["scaled_axial_velocity"].get<double>() ==
        Approx(k["scaled_axial_velocity"].get<double>()).epsilon(1e-6));
  CHECK(l["scaled_axial_velocity"].get<double>() != a["scaled_axial_velocity"].get<double>());
}
