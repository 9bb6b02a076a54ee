// Engineering results through the real command line: t/h, the fill-head pressure, torque and drive
// power over a screw length against hand calculations, and the speed for a target capacity.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "cli/cli_runner.hpp"
#include "screwflow/core/geometry.hpp"

using namespace screwflow;
using namespace screwflow::testing;

namespace {

// A conveyor of engineering size: D_b = 300 mm, D_s = 90 mm, p = 250 mm, 40 rpm, wheat-like bulk.
constexpr double kRb = 0.15, kRs = 0.045, kPitch = 0.25, kRpm = 40, kNu = 0.6, kRhoP = 1300;
constexpr double kMuB = 0.4, kG = 9.80665;

std::string case_text(double mus, double muw, const std::string& closure) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "name = \"eng\"\n[geometry]\nbarrel_diameter = %.17g\nshaft_diameter = %.17g\n"
                "pitch = %.17g\n[material]\nsolid_fraction = %.17g\nparticle_density = %.17g\n"
                "[friction]\nbarrel = %.17g\nshaft = %.17g\nflight = %.17g\n"
                "[operation]\nspeed_rpm = %.17g\n[model]\nclosure = \"%s\"\n",
                2 * kRb, 2 * kRs, kPitch, kNu, kRhoP, kMuB, mus, muw, kRpm, closure.c_str());
  return buf;
}

std::string write_case(const TempDir& d, const std::string& text) {
  const auto p = d.path / "eng.toml";
  std::ofstream(p) << text;
  return p.string();
}

nlohmann::json solve_json(const std::string& args) {
  const CliRun r = run_cli("solve " + args + " --json");
  INFO(args << "\n" << r.err);
  REQUIRE(r.status == 0);
  return nlohmann::json::parse(r.out);
}

}  // namespace

TEST_CASE("TonnesPerHourAndDrivePowerMatchAHandCalculation", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0, 0, "frictionless"));
  const double L = 6.5, H = 1.2, eta = 0.85;
  const auto j = solve_json(c + " --set operation.length=6.5 --set operation.inlet_head=1.2" +
                            " --set operation.drive_efficiency=0.85");
  REQUIRE(j["status"] == "converged");
  // Frictionless screw: phi_b = pi/2 - alpha_b, V_a = omega r_b sin(alpha_b) cos(alpha_b).
  const double omega = kRpm * 2 * kPi / 60, h = kPitch / (2 * kPi);
  const double alpha = std::atan(h / kRb);
  const double va = omega * kRb * std::sin(alpha) * std::cos(alpha);
  const double mass = kRhoP * kNu * va * kPi * (kRb * kRb - kRs * kRs);  // kg/s
  CHECK(j["discharge_t_h"].get<double>() == Approx(mass * 3600 / 1000).epsilon(1e-12));
  // Fill head: P = rho_bulk g H; one pitch: barrel friction mu_b P over 2 pi r_b p, lever r_b,
  // along the plug's velocity at angle phi_b to e_theta: T1 = 2 pi mu_b r_b^2 p P cos(phi_b).
  const double P = kNu * kRhoP * kG * H;
  const double t1 = 2 * kPi * kMuB * kRb * kRb * kPitch * P * std::sin(alpha);  // cos(phi) = sin(a)
  const double pitches = L / kPitch;
  CHECK(j["barrel_pressure_pa"].get<double>() == Approx(P).epsilon(1e-14));
  CHECK(j["torque_n_m"].get<double>() == Approx(t1).epsilon(1e-12));
  CHECK(j["pitches"].get<double>() == Approx(26.0).epsilon(1e-14));
  CHECK(j["screw_torque_n_m"].get<double>() == Approx(t1 * pitches).epsilon(1e-12));
  CHECK(j["drive_power_kw"].get<double>() ==
        Approx(omega * t1 * pitches / eta / 1000).epsilon(1e-12));
  CHECK(j["case"]["operation"]["length_m"].get<double>() == L);
  CHECK(j["case"]["operation"]["inlet_head_m"].get<double>() == H);
  CHECK(j["case"]["operation"]["drive_efficiency"].get<double>() == eta);

  // The table carries the same numbers in t/h and kW.
  const CliRun t = run_cli("solve " + c +
                           " --set operation.length=6.5 --set operation.inlet_head=1.2 --set "
                           "operation.drive_efficiency=0.85");
  REQUIRE(t.status == 0);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g t/h", mass * 3.6);
  CHECK_THAT(t.out, Catch::Contains(buf));
  std::snprintf(buf, sizeof buf, "%.6g kW", omega * t1 * pitches / eta / 1000);
  CHECK_THAT(t.out, Catch::Contains(buf));
}

TEST_CASE("DrivePowerWithAGivenBarrelPressureAndScrewFriction", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  const auto j = solve_json(c + " --set operation.length=4 --set operation.barrel_pressure=2000");
  REQUIRE(j["status"] == "converged");
  const double omega = kRpm * 2 * kPi / 60;
  const double phi = j["phi_b_deg"].get<double>() * kPi / 180;
  const double t1 = 2 * kPi * kMuB * kRb * kRb * kPitch * 2000 * std::cos(phi);
  CHECK(j["screw_torque_n_m"].get<double>() == Approx(t1 * 4 / kPitch).epsilon(1e-12));
  CHECK(j["drive_power_kw"].get<double>() == Approx(omega * t1 * 4 / kPitch / 1000).epsilon(1e-12));
  // Without a pressure there is no absolute torque; the length alone changes nothing.
  const auto k = solve_json(c + " --set operation.length=4");
  CHECK_FALSE(k.contains("drive_power_kw"));
  CHECK_FALSE(k.contains("torque_n_m"));
}

TEST_CASE("TheSpeedForATargetCapacityDeliversIt", "[cli][engineering]") {
  TempDir d;
  struct Target {
    std::string text;
    const char* key;
    double value;  // in the key's unit
  };
  for (const std::string closure : {"isotropic", "least-squares"}) {
    const std::string c = write_case(d, case_text(0.3, 0.3, closure));
    for (const Target& t :
         {Target{"40t/h", "discharge_t_h", 40.0}, Target{"'25000 kg/h'", "discharge_t_h", 25.0},
          Target{"3kg/s", "discharge_kg_s", 3.0},
          Target{"30m3/h", "discharge_m3_s", 30.0 / 3600}}) {
      INFO(closure << " " << t.text);
      const auto j = solve_json(c + " --capacity " + t.text);
      CHECK(j["status"] == "converged");
      CHECK(j[t.key].get<double>() == Approx(t.value).epsilon(1e-9));
      const double rpm = j["case"]["operation"]["speed_rpm"].get<double>();
      CHECK(j["capacity"]["speed_rpm"].get<double>() == rpm);
      CHECK(rpm != Approx(kRpm));
      // Re-solved at that speed, without --capacity, the case delivers the capacity.
      char set[96];
      std::snprintf(set, sizeof set, " --set operation.speed_rpm=%.17g", rpm);
      const auto again = solve_json(c + set);
      CHECK(again[t.key].get<double>() == Approx(t.value).epsilon(1e-6));
    }
  }
}

TEST_CASE("ACapacityThatCannotBeMetIsAFailureAndABadOneIsBadInput", "[cli][engineering]") {
  TempDir d;
  // Self-locking flights: the plug sticks at every speed.
  const std::string stick = write_case(d, case_text(0.3, 5, "isotropic"));
  const CliRun r = run_cli("solve " + stick + " --capacity 40t/h");
  CHECK(r.status == 1);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Catch::Contains("cannot be met"));
  CHECK_THAT(r.err, Catch::Contains("stick"));

  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  // A capacity no finite speed delivers: the message said "at -nan rpm ... a discharge of -nan".
  const CliRun huge = run_cli("solve " + c + " --capacity 1e308t/h");
  CHECK(huge.status == 1);
  CHECK(huge.out.empty());
  CHECK_THAT(huge.err, Catch::Contains("cannot be met") && Catch::Contains("beyond the range"));
  CHECK_THAT(huge.err, !Catch::Contains("nan"));
  for (const std::string bad : {"40", "t/h", "40t/hr", "40T/H", "-5t/h", "0t/h", "1e999t/h",
                                "nan t/h", "0x10t/h", "40 kg / h", "40m^3/h"}) {
    INFO(bad);
    const CliRun b = run_cli("solve " + c + " --capacity '" + bad + "'");
    CHECK(b.status == 2);
    CHECK(b.out.empty());
    CHECK_THAT(b.err, Catch::Contains("--capacity"));
  }
}

TEST_CASE("OperationKeysAreChecked", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  for (const std::string set :
       {"operation.drive_efficiency=0", "operation.drive_efficiency=1.5", "operation.length=-1",
        "operation.inlet_head=0", "operation.length=\"x\""}) {
    INFO(set);
    const CliRun b = run_cli("solve " + c + " --set '" + set + "'");
    CHECK(b.status == 2);
    CHECK_THAT(b.err, Catch::Contains(set.substr(0, set.find('='))));
  }
  const CliRun both =
      run_cli("solve " + c + " --set operation.inlet_head=1 --set operation.barrel_pressure=10");
  CHECK(both.status == 2);
  CHECK_THAT(both.err, Catch::Contains("inlet_head"));
}

TEST_CASE("ConveyReportsTheDrivePowerOverTheEfficiency", "[cli][engineering]") {
  const CliRun r = run_cli("convey " + source_path("cases/conveyor_backpressure.toml") +
                           " --json --set operation.drive_efficiency=0.8");
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.out);
  REQUIRE(j["status"] == "converged");
  const double shaft = j["power_w"].get<double>();
  CHECK(shaft > 0);
  CHECK(j["power_w"].get<double>() ==
        Approx(j["torque_n_m"].get<double>() * 2 * kPi).epsilon(1e-14));  // 60 rpm
  CHECK(j["drive_power_kw"].get<double>() == Approx(shaft / 0.8 / 1000).epsilon(1e-14));
}

namespace {

nlohmann::json optimize_json(const std::string& args) {
  const CliRun r = run_cli("optimize " + args + " --json");
  INFO(args << "\n" << r.err);
  REQUIRE(r.status == 0);
  return nlohmann::json::parse(r.out);
}

// Drive power (kW) of the case at pitch p (m) at the speed for the capacity, by solve --capacity.
double power_at_capacity_kw(const std::string& c, double pitch, const std::string& capacity) {
  char set[96];
  std::snprintf(set, sizeof set, " --set geometry.pitch=%.17g --capacity ", pitch);
  return solve_json(c + set + capacity)["drive_power_kw"].get<double>();
}

}  // namespace

TEST_CASE("OptimizeAtATargetCapacityMinimisesTheDrivePowerThere", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  const std::string opts = " --set operation.length=4 --set operation.barrel_pressure=2000";
  struct Target {
    std::string text;
    const char* key;
    double value;
  };
  for (const Target& t :
       {Target{"40t/h", "discharge_t_h", 40.0}, Target{"30m3/h", "discharge_m3_s", 30.0 / 3600}}) {
    INFO(t.text);
    const auto j = optimize_json(c + opts + " --target-capacity " + t.text);
    REQUIRE(j["status"] == "converged");
    CHECK(j["objective_name"] == "power");
    CHECK(j["objective_unit"] == "W");
    const double ratio = j["optimum"]["pitch_ratio"].get<double>();
    CHECK(ratio > 0.25);  // inside the default bounds [0.2, 8], not on one
    CHECK(ratio < 7.9);
    const double rpm = j["capacity"]["speed_rpm"].get<double>();
    CHECK(j["result"]["case"]["operation"]["speed_rpm"].get<double>() == rpm);
    CHECK(j["result"][t.key].get<double>() == Approx(t.value).epsilon(1e-9));
    const double kw = j["result"]["drive_power_kw"].get<double>();
    CHECK(j["objective"].get<double>() == Approx(1000 * kw).epsilon(1e-12));

    // The optimum re-solved at its pitch and speed, without any target, delivers the capacity.
    const double pitch = ratio * 2 * kRb;
    char set[160];
    std::snprintf(set, sizeof set, " --set geometry.pitch=%.17g --set operation.speed_rpm=%.17g",
                  pitch, rpm);
    const auto again = solve_json(c + opts + set);
    CHECK(again[t.key].get<double>() == Approx(t.value).epsilon(1e-6));
    CHECK(again["drive_power_kw"].get<double>() == Approx(kw).epsilon(1e-9));

    // A minimum against its neighbours, each solved by solve --capacity at its own speed.
    for (double f : {0.98, 0.995, 1.005, 1.02}) {
      INFO("pitch x " << f);
      CHECK(power_at_capacity_kw(c + opts, pitch * f, t.text) > kw);
    }
  }
}

TEST_CASE("OptimizeTargetCapacityOptionsAreChecked", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  for (const std::string bad :
       {" --target-capacity 40", " --target-capacity 40t/h --objective discharge",
        " --objective power", " --target-capacity -1t/h"}) {
    INFO(bad);
    const CliRun r = run_cli("optimize " + c + bad);
    CHECK(r.status == 2);
    CHECK(r.out.empty());
    CHECK_THAT(r.err, Catch::Contains("--target-capacity") || Catch::Contains("--objective"));
  }
  // Self-locking flights: no design delivers the capacity.
  const std::string stick = write_case(d, case_text(0.3, 5, "isotropic"));
  const CliRun s = run_cli("optimize " + stick + " --target-capacity 40t/h --bounds 0.2,0.4");
  CHECK(s.status == 1);
}

TEST_CASE("TheSpeedPrintedForACapacityMeetsItWhenReEntered", "[cli][engineering]") {
  TempDir d;
  const std::string c = write_case(d, case_text(0.3, 0.3, "isotropic"));
  for (const std::string cap : {"40t/h", "7.3t/h", "123456kg/h", "30m3/h"}) {
    INFO(cap);
    // The table's first line names the solved speed; typed back in, it gives the capacity.
    const CliRun t = run_cli("solve " + c + " --capacity " + cap);
    REQUIRE(t.status == 0);
    const std::string marker = "screw speed ";
    const auto at = t.out.find(marker);
    REQUIRE(at != std::string::npos);
    const std::string rpm =
        t.out.substr(at + marker.size(), t.out.find(' ', at + marker.size()) - at - marker.size());
    const auto j = solve_json(c + " --set operation.speed_rpm=" + rpm);
    const bool volumetric = cap.find("m3/h") != std::string::npos;
    const double want = cap == "40t/h"    ? 40.0
                        : cap == "7.3t/h" ? 7.3
                        : cap == "30m3/h" ? 30.0 / 3600
                                          : 123.456;
    const double got =
        volumetric ? j["discharge_m3_s"].get<double>() : j["discharge_t_h"].get<double>();
    CHECK(got == Approx(want).epsilon(1e-6));
  }
  // optimize prints its speed the same way.
  const CliRun o = run_cli("optimize " + c + " --target-capacity 40t/h");
  REQUIRE(o.status == 0);
  CHECK_THAT(o.out, Catch::Contains("target capacity    40 t/h at screw speed"));
}
