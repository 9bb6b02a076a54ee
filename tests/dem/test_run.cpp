// Whole runs of a small conveyor: containment, filling, determinism and bit-identical resume.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "dem/dem_cases.hpp"
#include "scratch.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

// D_b = 8 d_p, D_s = 3 d_p, p = D_b, soft, coarse time step (t_c / 5): a turn is ~4600 steps,
// omega t_c r_b / d_p a little below the validation case (overlaps up to ~0.15 d_p).
CaseSpec small_case(double pitch_ratio = 1.0) {
  testing::SmallConveyor c;
  c.pitch_ratio = pitch_ratio;
  c.dem_extra =
      "time_step_fraction = 0.2\nturns_startup = 0\nturns_average = 1\nradial_bins = 4\nseed = "
      "3\nthreads = 1\n";
  return parse_case(testing::small_conveyor_text(c), "small.toml");
}

bool same_fields(const MeasuredFields& a, const MeasuredFields& b) {
  if (a.samples != b.samples || a.profile.size() != b.profile.size()) return false;
  if (std::memcmp(&a.moments, &b.moments, sizeof a.moments) != 0) return false;
  if (a.scaled_axial_velocity != b.scaled_axial_velocity) return false;
  if (a.scaled_axial_velocity_stderr != b.scaled_axial_velocity_stderr) return false;
  for (std::size_t i = 0; i < a.profile.size(); ++i) {
    if (a.profile[i].pressure_pa != b.profile[i].pressure_pa) return false;
    if (a.profile[i].v_z_m_s != b.profile[i].v_z_m_s) return false;
    if (a.profile[i].solid_fraction != b.profile[i].solid_fraction) return false;
  }
  for (int s = 0; s < 4; ++s)
    for (std::size_t i = 0; i < a.walls[s].bins.size(); ++i)
      if (a.walls[s].bins[i].pressure_pa != b.walls[s].bins[i].pressure_pa) return false;
  return true;
}

}  // namespace

TEST_CASE("Contact parameters follow the scaled forms of the case", "[dem][run]") {
  const CaseSpec c = small_case();
  const ContactParameters k = contact_parameters(c);
  const double m = 2500 * kPi * 1e-9 / 6;
  CHECK(k.reference_mass_kg == Approx(m));
  CHECK(k.normal_stiffness_n_m == Approx(1e4 * m * 9.81 / 1e-3));
  CHECK(k.tangential_stiffness_n_m == Approx(2.0 / 7.0 * k.normal_stiffness_n_m));
  // Default damping: the paper's gamma_n = 317 m sqrt(g / d_p) at K = 1e6, as a damping ratio.
  const double zeta = 317.0 / std::sqrt(2e6);
  CHECK(k.restitution == Approx(std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta))));
  const double m_eff = m / 2, beta = k.normal_damping_n_s_m / (2 * m_eff);
  CHECK(k.contact_time_s == Approx(kPi / std::sqrt(k.normal_stiffness_n_m / m_eff - beta * beta)));
  CHECK(k.time_step_s == Approx(0.2 * k.contact_time_s));
  CHECK(k.tangential_damping_n_s_m == Approx(0.5 * k.normal_damping_n_s_m));
}

TEST_CASE("A small conveyor fills to the target and keeps every particle over the turns",
          "[dem][run]") {
  CaseSpec c = small_case();
  c.dem.turns_startup = 1;
  c.dem.turns_average = 2;
  RunOptions o;
  const DemResult r = run_dem(c, o);
  INFO(r.message);
  REQUIRE(r.status == RunStatus::completed);
  CHECK(r.escaped == 0);
  CHECK(r.summary.particles > 200);
  // The bins count particle volume by centre over the free volume: the target comes back.
  CHECK(r.summary.solid_fraction == Approx(0.56).epsilon(0.01));
  CHECK(r.summary.steps == r.steps_per_turn * 3 + 150 * std::llround(r.contact.contact_time_s /
                                                                     r.summary.time_step_s));
  // The plug is conveyed forwards, below the plunger limit V_a = omega h.
  const double plunger = c.geometry.lead_m() / c.geometry.barrel_radius_m;
  CHECK(r.summary.scaled_axial_velocity > 0.1);
  CHECK(r.summary.scaled_axial_velocity < plunger);
  // Frictionless flights and shaft mobilise no friction; the barrel at most its Coulomb limit.
  CHECK(std::fabs(r.summary.mobilised_friction.leading) < 1e-9);
  CHECK(std::fabs(r.summary.mobilised_friction.shaft) < 1e-9);
  CHECK(r.summary.mobilised_friction.barrel > 0);
  CHECK(r.summary.mobilised_friction.barrel <= 0.5 + 1e-9);
  // The trailing (pushing) flight carries more than the leading one.
  CHECK(r.summary.moments.ptw0 > r.summary.moments.plw0);
  CHECK(r.summary.moments.pb0 == Approx(c.geometry.pitch_m));
}

void check_determinism_and_resume(int threads, double turns_average = 1.0) {
  const screwflow::testing::TempDir scratch("dem_resume");
  const auto dir = scratch.path / "run";
  {
    CaseSpec c = small_case();
    c.dem.turns_average = turns_average;
    RunOptions full;
    full.threads = threads;
    const DemResult a = run_dem(c, full);
    REQUIRE(a.status == RunStatus::completed);
    const DemResult b = run_dem(c, full);
    CHECK(same_fields(a.fields, b.fields));

    RunOptions first = full;
    first.output_dir = dir.string();
    first.stop_after_steps = a.summary.steps * 2 / 3;  // inside the averaging turn
    const DemResult s1 = run_dem(c, first);
    REQUIRE(s1.status == RunStatus::interrupted);
    REQUIRE(std::filesystem::exists(dir / "checkpoint.bin"));
    RunOptions second = full;
    second.resume_from = dir.string();
    const DemResult s2 = run_dem(c, second);
    REQUIRE(s2.status == RunStatus::completed);
    CHECK(s2.summary.steps == a.summary.steps);
    CHECK(same_fields(a.fields, s2.fields));

    // A checkpoint of another case is refused.
    CaseSpec other = c;
    other.dem.seed = 99;
    RunOptions wrong = full;
    wrong.resume_from = dir.string();
    CHECK_THROWS_AS(run_dem(other, wrong), InputError);

    // So is a thread count other than the checkpoint's (the force sums would differ); without a
    // request the checkpoint's count is taken.
    RunOptions other_threads = second;
    other_threads.threads = threads + 1;
    CHECK_THROWS_WITH(run_dem(c, other_threads),
                      Catch::Contains("threads = " + std::to_string(threads + 1)) &&
                          Catch::Contains("the " + std::to_string(threads) + " thread(s)"));
    CaseSpec unset = c;
    unset.dem.threads = 0;
    RunOptions adopt = second;
    adopt.threads = 0;
    adopt.stop_after_steps = s1.summary.steps + 10;
    const DemResult s3 = run_dem(unset, adopt);
    CHECK(s3.summary.threads == threads);
  }
}

TEST_CASE("Same seed gives identical results and a resumed run ends identical (1 thread)",
          "[dem][run]") {
  check_determinism_and_resume(1);
}

// The same on 2 threads, on a schedule of a tenth of a turn (some 1200 steps in all), so that it
// takes a few seconds even when both cores are busy. (No ';' in these names: ctest would split them
// and then run nothing.)
TEST_CASE("Same seed gives identical results and a resumed run ends identical (2 threads)",
          "[dem][threads]") {
  check_determinism_and_resume(2, 0.1);
}

TEST_CASE("A run that blows up stops with a message instead of producing numbers", "[dem][run]") {
  // Far too soft for the speed: the flight drives particles through each other.
  CaseSpec c = small_case();
  c.dem.normal_stiffness_mg_over_d = 3.0;
  c.operation.speed_rad_s = 150.0;
  c.dem.turns_average = 2;
  const DemResult r = run_dem(c, RunOptions{});
  CHECK(r.status == RunStatus::failed);
  CHECK(r.summary.status == "failed");
  CHECK((r.message.find("overlap") != std::string::npos ||
         r.message.find("outside the free space") != std::string::npos));
}

// The blow-up test's energy scale includes the elastic energy of the fill (N k_n (0.01 d_p)^2 / 2):
// at the default stiffness k_n = 1e6 m g / d_p a slow screw's rotational scale alone is some 1000
// times smaller, and the growth of the fill was stopped as a blow-up at 60 rpm though it ran at
// 20 rad/s. Grow, settle and turn for a few hundred steps at 6 and at 100 rad/s.
TEST_CASE("A stiff fill at a slow or a fast screw is not taken for a blow-up", "[dem][run]") {
  const std::string text =
      "name = \"stiff\"\n[geometry]\nbarrel_diameter = 0.010\nshaft_diameter = 0.004\n"
      "pitch = 0.005\nflight_thickness = 0.001\nclearance = 0.0001\n"
      "[material]\nsolid_fraction = 0.56\nparticle_density = 2500\n"
      "[friction]\nbarrel = 0.5\nshaft = 0.0\nflight = 0.0\n[operation]\nspeed_rad_s = 6\n"
      "[dem]\nparticle_diameter = 0.001\nseed = 1\nthreads = 1\n";
  for (double omega : {6.0, 100.0}) {
    CaseSpec c = parse_case(text, "stiff.toml");
    c.operation.speed_rad_s = omega;
    RunOptions o;
    const long long tc_steps = 10;  // t_c / dt at the default time_step_fraction 0.1
    o.stop_after_steps = 150 * tc_steps + 300;
    const DemResult r = run_dem(c, o);
    INFO("omega " << omega << ": " << r.message);
    CHECK(r.status == RunStatus::interrupted);
    CHECK(r.summary.steps == o.stop_after_steps);
    CHECK(r.escaped == 0);
  }
}

TEST_CASE("A case that needs too many particles is refused before anything is allocated",
          "[dem][run]") {
  CaseSpec c = small_case();
  c.dem.particle_diameter_m = 1e-6;  // 0.56 V_free / (pi d^3 / 6), some 3e11 particles a pitch
  CHECK_THROWS_WITH(run_dem(c, RunOptions{}), Catch::Contains("dem.particle_diameter") &&
                                                  Catch::Contains(std::to_string(kMaxParticles)) &&
                                                  Catch::Contains("3.203e+11"));
  RunOptions many;
  many.threads = kMaxThreads + 1;
  CHECK_THROWS_WITH(run_dem(small_case(), many), Catch::Contains("threads"));
}

TEST_CASE("Turns need not be whole", "[dem][run]") {
  CaseSpec c = small_case();
  c.dem.turns_startup = 0.05;
  c.dem.turns_average = 0.05;
  const DemResult r = run_dem(c, RunOptions{});
  INFO(r.message);
  REQUIRE(r.status == RunStatus::completed);
  // round(0.05 n_turn) steps each; a sample every n_turn / 200 steps: 10 samples.
  const long long fill = 150 * std::llround(r.contact.contact_time_s / r.summary.time_step_s);
  CHECK(r.summary.steps == fill + 2 * std::llround(0.05 * static_cast<double>(r.steps_per_turn)));
  CHECK(r.summary.samples == 10);
  CHECK(r.summary.scaled_axial_velocity > 0);
  // Too short an average for an error estimate is bad input naming the key.
  c.dem.turns_average = 0.001;
  CHECK_THROWS_WITH(run_dem(c, RunOptions{}), Catch::Contains("dem.turns_average"));
}

// A library caller of run_dem() is checked as the CLI is: a time step that makes the step counts
// overflow a long long (2 pi / (omega dt) steps a turn; dt = 1e-300 s gave -9223372036854775808)
// and turns out of range are InputErrors naming the key, before anything is built.
TEST_CASE("run_dem checks the step counts of a case built in code", "[dem][run][hostile]") {
  RunOptions dry;
  dry.on_plan = [](const RunPlan&) { return false; };
  CaseSpec c = small_case();
  c.dem.time_step_s = 1e-300;
  CHECK_THROWS_WITH(run_dem(c, dry),
                    Catch::Contains("dem.time_step") && Catch::Contains("steps a screw turn"));
  c = small_case();
  c.dem.time_step_fraction = 1e-200;
  CHECK_THROWS_WITH(run_dem(c, dry), Catch::Contains("dem.time_step_fraction"));
  for (double turns : {1e300, -1.0, std::nan(""), HUGE_VAL}) {
    INFO("turns " << turns);
    c = small_case();
    c.dem.turns_startup = turns;
    CHECK_THROWS_WITH(run_dem(c, dry), Catch::Contains("dem.turns_startup"));
    c = small_case();
    c.dem.turns_average = turns;
    CHECK_THROWS_WITH(run_dem(c, dry), Catch::Contains("dem.turns_average"));
  }
  // The planned counts of a good case are the schedule's (no overflow anywhere).
  RunPlan seen;
  RunOptions look;
  look.on_plan = [&](const RunPlan& p) {
    seen = p;
    return false;
  };
  run_dem(small_case(), look);
  CHECK(seen.steps_per_turn > 0);
  CHECK(seen.total_steps > seen.steps_per_turn);
}

// Huge finite sizes: the particle count of the fill is not a number (inf / inf) and the message
// said "-nan particles"; now the key and the rule are named.
TEST_CASE("A huge finite geometry or gravity is refused naming its key", "[dem][run][hostile]") {
  for (const char* key : {"geometry.barrel_diameter", "geometry.pitch"}) {
    CaseSpec c = small_case();
    if (std::string(key) == "geometry.barrel_diameter")
      c.geometry.barrel_radius_m = 5e307;
    else
      c.geometry.barrel_radius_m = 1e3, c.geometry.pitch_m = 1e308;
    INFO(key);
    try {
      run_dem(c, RunOptions{});
      FAIL("no InputError");
    } catch (const InputError& e) {
      CHECK(std::string(e.what()).find("nan") == std::string::npos);
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
  }
  for (bool on : {true, false}) {
    CaseSpec c = small_case();
    c.dem.gravity = on;
    c.dem.gravity_m_s2 = 1e308;  // k_n = K m g / d_p overflows to inf
    INFO("gravity " << on);
    CHECK_THROWS_WITH(contact_parameters(c), Catch::Contains("dem.gravity_acceleration") &&
                                                 !Catch::Contains("normal_damping"));
    CHECK_THROWS_WITH(run_dem(c, RunOptions{}), Catch::Contains("dem.gravity_acceleration"));
  }
}

// A screw so fast that a turn takes a step or two, too few for the error blocks: the speed is named
// (1e308 rad/s was blamed on dem.turns_average).
TEST_CASE("A screw too fast for the time step is refused naming the speed", "[dem][run][hostile]") {
  RunOptions dry;
  dry.on_plan = [](const RunPlan&) { return false; };
  for (double omega : {1e7, 1e5}) {
    INFO(omega);
    CaseSpec c = small_case();
    c.operation.speed_rad_s = omega;
    CHECK_THROWS_WITH(run_dem(c, dry),
                      Catch::Contains("operation.speed") && Catch::Contains("time step(s)"));
  }
  {
    // 1e308 rad/s: already the case's discharge scale overflows, named by validate_case.
    CaseSpec c = small_case();
    c.operation.speed_rad_s = 1e308;
    CHECK_THROWS_WITH(run_dem(c, dry), Catch::Contains("operation.speed"));
  }
  CaseSpec c = small_case();
  c.operation.speed_rad_s = 600;  // 4551 steps a turn at 30 rad/s: some 228 at 600
  CHECK_NOTHROW(run_dem(c, dry));
}
