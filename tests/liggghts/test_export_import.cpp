// The exported deck carries the case's contact model and schedule; the importer reconstructs
// hand-computable quantities from a synthetic LIGGGHTS run directory.

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include "scratch.hpp"

#include "dem/dem_cases.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/liggghts/export.hpp"
#include "screwflow/liggghts/import.hpp"

using namespace screwflow;
using namespace screwflow::liggghts;

namespace {

CaseSpec test_case() {
  testing::SmallConveyor c;
  c.name = "lg-test";
  c.barrel_diameter_m = 0.010;
  c.shaft_diameter_m = 0.004;
  c.pitch_ratio = 0.5;
  c.shaft_friction = 0.2;
  c.flight_friction = 0.3;
  c.particle_friction = 0.4;
  c.speed_rad_s = 20;
  c.dem_extra = "radial_bins = 4\nseed = 3\n";
  return parse_case(testing::small_conveyor_text(c), "test.toml");
}

const std::string& file_of(const Deck& d, const std::string& name) {
  for (const auto& [n, content] : d.files)
    if (n == name) return content;
  FAIL("no file " << name);
  static std::string none;
  return none;
}

// The numbers of a "fix ... property/global NAME peratomtypepair 4 v11 v12 ..." line.
std::vector<double> matrix(const std::string& deck, const std::string& name) {
  const auto at = deck.find("property/global " + name + " peratomtypepair 4");
  REQUIRE(at != std::string::npos);
  std::string rest = deck.substr(at + name.size() + 36);
  std::vector<double> v;
  std::istringstream in(rest);
  std::string w;
  while (v.size() < 16 && in >> w)
    if (w != "&") v.push_back(std::stod(w));
  REQUIRE(v.size() == 16);
  return v;
}

std::string tmpdir(const std::string& tag) {
  return (screwflow::testing::scratch_dir("liggghts") / tag).string();
}

}  // namespace

TEST_CASE("The deck carries k_n = K m g / d_p and the per-surface friction matrix",
          "[liggghts][io]") {
  const CaseSpec c = test_case();
  const Deck d = make_deck(c, ExportOptions{});
  const std::string& in = file_of(d, "in.screwflow");
  // Hand value: m = 2500 pi (1e-3)^3 / 6 = 1.3090e-6 kg; k_n = 1e4 m 9.81 / 1e-3 = 128.41 N/m.
  const double m = 2500.0 * kPi * 1e-9 / 6.0;
  const double kn = 1e4 * m * 9.81 / 1e-3;
  const std::vector<double> k = matrix(in, "kn");
  CHECK(k[0] == Approx(kn).epsilon(1e-12));  // particle-particle
  CHECK(k[1] == Approx(kn).epsilon(1e-12));  // particle-barrel
  const std::vector<double> kt = matrix(in, "kt");
  CHECK(kt[0] == Approx(kn * 2.0 / 7.0).epsilon(1e-12));
  const std::vector<double> mu = matrix(in, "coefficientFriction");
  CHECK(mu[0] == 0.4);  // particle-particle
  CHECK(mu[1] == 0.5);  // barrel
  CHECK(mu[2] == 0.2);  // shaft
  CHECK(mu[3] == 0.3);  // flight
  CHECK(mu[4] == 0.5);  // symmetric
  CHECK(mu[5] == 0.0);  // wall-wall: no contact
  // The same gamma_n as screwflow dem.
  const dem::ContactParameters p = dem::contact_parameters(c);
  CHECK(matrix(in, "gamman_abs")[0] == Approx(p.normal_damping_n_s_m).epsilon(1e-12));
  CHECK(matrix(in, "gammat_abs")[3] == Approx(0.5 * p.normal_damping_n_s_m).epsilon(1e-12));
  CHECK(in.find(
            "pair_style      gran model hooke/stiffness tangential history absolute_damping on") !=
        std::string::npos);
  CHECK(in.find("zcylinder 0.0050000000000000001 0 0") != std::string::npos);
  CHECK(in.find("boundary        f f p") != std::string::npos);
  CHECK(in.find("move/mesh mesh flight rotate origin 0. 0. 0. axis 0. 0. 1. period") !=
        std::string::npos);
}

TEST_CASE("The time step gives a whole number of steps per turn, as screwflow dem",
          "[liggghts][io]") {
  const CaseSpec c = test_case();
  const Deck d = make_deck(c, ExportOptions{});
  const dem::ContactParameters p = dem::contact_parameters(c);
  const DeckPlan& plan = d.plan;
  CHECK(plan.time_step_s <= p.time_step_s);
  CHECK(plan.time_step_s * static_cast<double>(plan.steps_per_turn) * 20.0 ==
        Approx(2 * kPi).epsilon(1e-12));
  CHECK(plan.steps_per_turn == static_cast<long long>(std::ceil(2 * kPi / (20.0 * p.time_step_s))));
  CHECK(plan.startup_steps == plan.steps_per_turn);      // turns_startup = 1
  CHECK(plan.average_steps == 2 * plan.steps_per_turn);  // turns_average = 2
  CHECK(plan.rotation_start_step == plan.fill_steps + plan.settle_steps);
  const long long tc = std::llround(p.contact_time_s / plan.time_step_s);
  CHECK(plan.fill_steps == 100 * tc);
  CHECK(plan.settle_steps == 50 * tc);
}

TEST_CASE("A turn of more time steps than a count can hold is bad input", "[liggghts][io]") {
  CaseSpec c = test_case();
  c.operation.speed_rad_s = 1e-12;  // 2.7e17 steps a turn at the contact law's time step
  CHECK_THROWS_AS(make_deck(c, ExportOptions{}), InputError);
  CHECK_THROWS_WITH(make_deck(c, ExportOptions{}), Catch::Contains("steps a screw turn"));
  // The speed is named beside the time step: it is the speed that makes the turn that long.
  CHECK_THROWS_WITH(make_deck(c, ExportOptions{}),
                    Catch::Contains("operation.speed = 1e-12 rad/s") &&
                        Catch::Contains("dem.time_step_fraction = "));
}

TEST_CASE("A chord tolerance below 1e-4 r_b, or not a number, is bad input in the library",
          "[liggghts][io]") {
  // r_b = 5 mm: the floor is 5e-7 m. 1e-9 m meshed into more than 10 GB; nan was taken as the
  // default.
  const CaseSpec c = test_case();
  for (const double tol : {1e-9, 4.9e-7, -1.0, std::nan(""), HUGE_VAL}) {
    ExportOptions o;
    o.chord_tolerance_m = tol;
    CHECK_THROWS_AS(make_deck(c, o), InputError);
    CHECK_THROWS_WITH(make_deck(c, o), Catch::Contains("--chord-tolerance"));
  }
  ExportOptions at_floor;
  at_floor.chord_tolerance_m = 5e-7 * (1 + 1e-12);
  CHECK(make_deck(c, at_floor).plan.meshes.flight.triangles.size() > 0);
  // The default 0.01 d_p is held to the same floor: d_p = 10 um gives 1e-7 m < 5e-7 m.
  CaseSpec fine = c;
  fine.dem.particle_diameter_m = 1e-5;
  CHECK_THROWS_WITH(make_deck(fine, ExportOptions{}),
                    Catch::Contains("--chord-tolerance") && Catch::Contains("default 0.01 d_p"));
}

TEST_CASE("The initial particles reach the target solid fraction, clear of walls and of each other",
          "[liggghts][io]") {
  const CaseSpec c = test_case();
  const InitialPacking pk = initial_packing(c);
  const Geometry& g = c.geometry;
  const double vfree = kPi * (25e-6 - 4e-6) * 5e-3 - kPi * (4.9e-3 * 4.9e-3 - 4e-6) * 1e-3;
  CHECK(pk.free_volume_m3 == Approx(vfree).epsilon(1e-12));
  // N = round(0.56 V_free / <V>), <V> = pi/6 d^3 (0.3 0.9^3 + 0.4 + 0.3 1.1^3).
  const double vmean = kPi / 6.0 * 1e-9 * (0.3 * 0.729 + 0.4 + 0.3 * 1.331);
  CHECK(static_cast<long long>(pk.particles.size()) == std::llround(0.56 * vfree / vmean));
  CHECK(std::abs(pk.solid_fraction - 0.56) < 1.1e-9 / vfree);  // within one particle volume
  REQUIRE(pk.growth_start > 0.3);
  REQUIRE(pk.growth_start < 1.0);
  for (std::size_t i = 0; i < pk.particles.size(); ++i) {
    const InitialParticle& a = pk.particles[i];
    const double Ra = 0.5 * a.diameter_m * pk.growth_start;
    const double r = std::hypot(a.x, a.y);
    REQUIRE(r + Ra <= g.barrel_radius_m);
    REQUIRE(r - Ra >= g.shaft_radius_m);
    REQUIRE(a.z >= 0);
    REQUIRE(a.z < g.pitch_m);
    REQUIRE(a.id == static_cast<long long>(i) + 1);
    if (i > 0) REQUIRE(a.size_class >= pk.particles[i - 1].size_class);  // id ranges per class
    for (std::size_t j = i + 1; j < pk.particles.size(); ++j) {
      const InitialParticle& b = pk.particles[j];
      double dz = a.z - b.z;
      dz -= g.pitch_m * std::round(dz / g.pitch_m);
      const double dist =
          std::sqrt((a.x - b.x) * (a.x - b.x) + (a.y - b.y) * (a.y - b.y) + dz * dz);
      REQUIRE(dist >= Ra + 0.5 * b.diameter_m * pk.growth_start);
    }
  }
}

TEST_CASE("The importer reconstructs V_a, wall pressures and speed from a synthetic run",
          "[liggghts][io]") {
  const CaseSpec c = test_case();
  const std::string dir = tmpdir("run");
  REQUIRE(::mkdir(dir.c_str(), 0755) == 0);
  REQUIRE(::mkdir((dir + "/post").c_str(), 0755) == 0);
  const double p = 5e-3, rb = 5e-3, rs = 2e-3, R = 0.5e-3, rho = 2500;
  {
    std::ofstream j(dir + "/screwflow_export.json");
    j << R"({"format": "screwflow-liggghts-export 1", "case": "lg-test", "particles": 2,
      "solid_fraction": 0.1, "time_step_s": 1e-5, "rotation_start_step": 100,
      "average_start_step": 200, "average_steps": 100, "free_volume_m3": 2.67e-7})";
  }
  // Two snapshots at the rotation start angle plus 2 pi k: particle 1 presses on the barrel with
  // 0.01 N (force on it -0.01 e_r), particle 2 on the shaft with 0.02 N (+0.02 e_r); v_z = 0.1,
  // 0.3. Particle 1 rolls (spin v_z / R about y: its contact point is at rest) and the barrel holds
  // it back with 0.003 N along -z.
  const long long steps[2] = {200, 250};
  for (long long s : steps) {
    std::ofstream f(dir + "/post/particles_" + std::to_string(s) + ".dump");
    f << "ITEM: TIMESTEP\n"
      << s << "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff pp\n"
      << "-0.006 0.006\n-0.006 0.006\n0 0.005\n"
      << "ITEM: ATOMS id radius x y z vx vy vz omegax omegay omegaz f_force_wbarrel[1] "
         "f_force_wbarrel[2] f_force_wbarrel[3] f_force_wscrew[1] f_force_wscrew[2] "
         "f_force_wscrew[3] c_str[1] c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]\n";
    f << "1 " << R << " " << rb - R << " 0 0.0025 0 0 0.1 0 " << 0.1 / R
      << " 0 -0.01 0 -0.003 0 0 0 0 0 0 0 0 0\n";
    f << "2 " << R << " 0 " << rs + R << " 0.0025 0 0 0.3 0 0 0 0 0 0 0 0.02 0 0 0 0 0 0 0\n";
  }
  {
    std::ofstream l(dir + "/log.screwflow");
    l << "Loop time of 2.0 on 1 procs for 100 steps with 2 atoms, finish time x\n"
      << "Loop time of 1.0 on 1 procs for 100 steps with 2 atoms, finish time x\n"
      << "Loop time of 1.0 on 1 procs for 100 steps with 2 atoms, finish time x\n";
  }
  const ImportResult r = import_liggghts(c, dir);
  CHECK(r.particles == 2);
  CHECK(r.snapshots == 2);
  // Equal masses: V_a = 0.2 m/s; omega r_b = 0.1 m/s.
  CHECK(r.scaled_axial_velocity == Approx(0.2 / (20 * rb)).epsilon(1e-12));
  const double vol = 2 * 4.0 / 3.0 * kPi * R * R * R;
  CHECK(r.solid_fraction == Approx(vol / free_volume_m3(c.geometry)).epsilon(1e-12));
  (void)rho;
  // Mean barrel pressure 0.01 N / (2 pi r_b p); shaft 0.02 N / (2 pi r_s p).
  CHECK(r.fields.wall(dem::Surface::barrel).mean_pressure_pa ==
        Approx(0.01 / (2 * kPi * rb * p)).epsilon(1e-9));
  CHECK(r.fields.wall(dem::Surface::shaft).mean_pressure_pa ==
        Approx(0.02 / (2 * kPi * rs * p)).epsilon(1e-9));
  CHECK(r.fields.wall(dem::Surface::leading).mean_pressure_pa == 0);
  // The friction the rolling particle mobilises, 0.003 / 0.01, although its contact point is at
  // rest (the shear is taken along the centre's motion over the wall).
  CHECK(r.fields.wall(dem::Surface::barrel).mobilised_friction == Approx(0.3).epsilon(1e-12));
  // 2 particles x 200 steps / 2 s in the two rotating runs; 600 / 4 s over all.
  CHECK(r.rotating_particle_steps_per_second == Approx(200.0));
  CHECK(r.particle_steps_per_second == Approx(150.0));
  CHECK(r.ranks == 1);

  const std::string out = dir + "/out";
  write_import_outputs(c, r, out);
  std::ifstream w(out + "/walls.csv");
  std::string header;
  std::getline(w, header);
  CHECK(header == "surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples");
  std::ifstream pr(out + "/profiles.csv");
  std::getline(pr, header);
  CHECK(header.rfind("r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa", 0) == 0);
  const dem::DemSummary s = dem::read_dem_summary(out);
  CHECK(s.producer == "liggghts");
  CHECK(s.particles == 2);
  CHECK(s.threads == 1);
}

TEST_CASE("Importing a directory without a run is bad input", "[liggghts][io]") {
  const CaseSpec c = test_case();
  CHECK_THROWS_AS(import_liggghts(c, "/nonexistent/screwflow_lg"), InputError);
}

// The synthetic run above with the particle rows of each dump given (NUMBER OF ATOMS 2).
std::string synthetic_run(const std::string& tag, const std::string& rows) {
  const std::string dir = tmpdir(tag);
  REQUIRE(::mkdir(dir.c_str(), 0755) == 0);
  REQUIRE(::mkdir((dir + "/post").c_str(), 0755) == 0);
  std::ofstream(dir + "/screwflow_export.json")
      << R"({"format": "screwflow-liggghts-export 1", "case": "lg-test", "particles": 2,
      "solid_fraction": 0.1, "time_step_s": 1e-5, "rotation_start_step": 100,
      "average_start_step": 200, "average_steps": 100, "free_volume_m3": 2.67e-7})";
  for (long long s : {200, 250}) {
    std::ofstream f(dir + "/post/particles_" + std::to_string(s) + ".dump", std::ios::binary);
    f << "ITEM: TIMESTEP\n"
      << s << "\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS ff ff pp\n"
      << "-0.006 0.006\n-0.006 0.006\n0 0.005\n"
      << "ITEM: ATOMS id radius x y z vx vy vz omegax omegay omegaz f_force_wbarrel[1] "
         "f_force_wbarrel[2] f_force_wbarrel[3] f_force_wscrew[1] f_force_wscrew[2] "
         "f_force_wscrew[3] c_str[1] c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]\n"
      << rows;
  }
  std::ofstream(dir + "/log.screwflow")
      << "Loop time of 1.0 on 1 procs for 100 steps with 2 atoms, finish time x\n";
  return dir;
}

// Duplicated atom ids (a dump of two runs concatenated, or a hand-edited one) were averaged as two
// particles, and anything after the NUMBER OF ATOMS rows was ignored; both are bad input naming the
// file, the line and the rule.
TEST_CASE("A dump with duplicate atom ids, bad rows or trailing junk is refused with its line",
          "[liggghts][io][hostile]") {
  const CaseSpec c = test_case();
  const std::string a = "1 0.0005 0.0045 0 0.0025 0 0 0.1 0 0 0 -0.01 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string b = "2 0.0005 0 0.0025 0.0025 0 0 0.3 0 0 0 0 0 0 0 0.02 0 0 0 0 0 0 0\n";
  const std::string b_as_1 = "1" + b.substr(1);
  REQUIRE_NOTHROW(import_liggghts(c, synthetic_run("good", a + b)));
  REQUIRE_NOTHROW(import_liggghts(c, synthetic_run("good_ws", a + b + "\n  \n")));
  const auto refused = [&](const std::string& tag, const std::string& rows,
                           const std::string& rule) {
    INFO(tag);
    const std::string dir = synthetic_run(tag, rows);
    CHECK_THROWS_AS(import_liggghts(c, dir), InputError);
    CHECK_THROWS_WITH(import_liggghts(c, dir),
                      Catch::Contains(dir + "/post/particles_200.dump") && Catch::Contains(rule));
  };
  refused("duplicate", a + b_as_1, "line 11");
  refused("duplicate_rule", a + b_as_1, "atom id 1 appears twice");
  refused("junk", a + b + "junk\n", "line 12");
  refused("extra_row", a + b + b, "after the 2 atom rows");
  refused("nul", a + b + std::string(4, '\0'), "line 12");
  refused("short_row", a + "2 0.0005 0 0.0025\n", "line 11");
  refused("long_row", a + b.substr(0, b.size() - 1) + " 7\n", "23 numbers");
  refused("word", a + "2 0.0005 x" + b.substr(8), "line 11");
  refused("bad_id", a + "-2" + b.substr(1), "atom id");
  refused("frac_id", a + "2.5" + b.substr(1), "atom id");
}

// screwflow_export.json padded with NUL bytes (read as the object alone), counts that do not fit
// a long long (cast undefined), a negative count or a subnormal time step were taken.
TEST_CASE("An export record with junk or numbers out of range is refused",
          "[liggghts][io][hostile]") {
  const CaseSpec c = test_case();
  const std::string a = "1 0.0005 0.0045 0 0.0025 0 0 0.1 0 0 0 -0.01 0 0 0 0 0 0 0 0 0 0 0\n";
  const std::string b = "2 0.0005 0 0.0025 0.0025 0 0 0.3 0 0 0 0 0 0 0 0.02 0 0 0 0 0 0 0\n";
  const std::string good = R"({"format": "screwflow-liggghts-export 1", "case": "lg-test",
      "particles": 2, "solid_fraction": 0.1, "time_step_s": 1e-5, "rotation_start_step": 100,
      "average_start_step": 200, "average_steps": 100, "free_volume_m3": 2.67e-7})";
  int k = 0;
  for (const auto& [text, rule] :
       {std::pair<std::string, std::string>{good + std::string(3, '\0'), "NUL byte"},
        {std::regex_replace(good, std::regex("\"particles\": 2"), "\"particles\": 1e300"),
         "must be in"},
        {std::regex_replace(good, std::regex("\"average_steps\": 100"), "\"average_steps\": -5"),
         "must be in"},
        {std::regex_replace(good, std::regex("1e-5"), "1e-320"), "time_step_s"},
        {std::regex_replace(good, std::regex("\"particles\": 2"), "\"particles\": 2.5"),
         "whole number"},
        {std::regex_replace(good, std::regex("\"average_start_step\": 200"),
                            "\"average_start_step\": 50"),
         "rotation_start_step"},
        {"[1, 2]", "JSON object"}}) {
    INFO(rule);
    const std::string dir = synthetic_run("meta" + std::to_string(k++), a + b);
    std::ofstream(dir + "/screwflow_export.json", std::ios::binary | std::ios::trunc) << text;
    CHECK_THROWS_WITH(import_liggghts(c, dir),
                      Catch::Contains(dir + "/screwflow_export.json") && Catch::Contains(rule));
  }
}
