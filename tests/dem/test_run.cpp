// Whole runs of a small conveyor: containment, filling, determinism and bit-identical resume.

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "dem/dem_cases.hpp"
#include "screwflow/case_io.hpp"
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

void check_determinism_and_resume(int threads) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("screwflow_test_dem_resume_" + std::to_string(threads));
  std::filesystem::remove_all(dir);
  {
    CaseSpec c = small_case();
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
  }
}

TEST_CASE("Same seed gives identical results; a resumed run ends identical (1 thread)",
          "[dem][run]") {
  check_determinism_and_resume(1);
}

// The same on 2 threads. Not in the default suite: on a machine whose 2 cores are oversubscribed,
// OpenMP barriers (several per step) make it take minutes. Run with: test_dem "[threads]".
TEST_CASE("Same seed gives identical results; a resumed run ends identical (2 threads)",
          "[.][dem][threads]") {
  check_determinism_and_resume(2);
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
