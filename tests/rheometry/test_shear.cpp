// The shear and wall cells against limits that do not depend on this code: frictionless spheres are
// much weaker than frictional ones (GDR MiDi 2004; Chialvo, Sun and Sundaresan 2012: mu_s about 0.1
// against about 0.35 at particle friction 0.5), steady simple shear carries the same shear stress
// across the cell (momentum balance), and a wall cannot carry more than its contact friction.
// Tiny cells and short strains: a few seconds each.

#include <catch2/catch.hpp>

#include <cmath>

#include "screwflow/case/case_io.hpp"
#include "screwflow/rheometry/rheometry.hpp"

using namespace screwflow;
using namespace screwflow::rheometry;

namespace {

CaseSpec small_case(double particle_friction) {
  CaseSpec c = load_case(std::string(SCREWFLOW_SOURCE_DIR) + "/tests/dem/data/small.toml");
  c.dem.particle_friction = particle_friction;
  c.dem.time_step_fraction = 0.1;
  return c;
}

CellOptions quick(double i, std::uint64_t seed) {
  CellOptions o;
  o.particles = 150;
  o.inertial_number = i;
  o.pressure_pa = 128.4 / 1e-3 / 300.0;  // stiffness number 300: few steps per unit strain
  o.transient_strain = 1.0;
  o.average_strain = 1.5;
  o.seed = seed;
  return o;
}

}  // namespace

TEST_CASE("A frictionless bulk is much weaker than a frictional one under the same protocol",
          "[rheometry]") {
  const CellResult f0 = run_shear_point(small_case(0.0), quick(0.03, 1));
  const CellResult f5 = run_shear_point(small_case(0.5), quick(0.03, 1));
  REQUIRE(f0.status == RunStatus::completed);
  REQUIRE(f5.status == RunStatus::completed);
  INFO("mu frictionless " << f0.mu << " +- " << f0.mu_se << ", frictional " << f5.mu << " +- "
                          << f5.mu_se << "; phi " << f0.phi << ", " << f5.phi);
  // Published mu at small I: about 0.1 (frictionless) and 0.35 - 0.4 (friction 0.5).
  CHECK(f0.mu < 0.2);
  CHECK(f5.mu > 0.28);
  CHECK(f5.mu < 0.5);
  CHECK(f5.mu - f0.mu > 5 * std::hypot(f0.mu_se, f5.mu_se));
  // Frictionless spheres pack denser (random close packing 0.64 against about 0.59).
  CHECK(f0.phi > f5.phi + 0.02);
  // The barostat holds the imposed normal stress.
  CHECK(f5.normal_stress_pa == Approx(f5.pressure_pa).epsilon(0.1));
}

TEST_CASE("Steady simple shear has the same shear stress in every slab", "[rheometry]") {
  CellOptions o = quick(0.05, 3);
  o.particles = 240;
  o.aspect_y = 2.0;
  o.slabs = 3;
  o.average_strain = 3.0;
  const CellResult r = run_shear_point(small_case(0.5), o);
  REQUIRE(r.status == RunStatus::completed);
  REQUIRE(r.slab_shear_stress_pa.size() == 3);
  double mean = 0;
  for (double t : r.slab_shear_stress_pa) mean += t / 3;
  // The slabs add up to the cell's stress (the contact branches are shared exactly).
  CHECK(mean == Approx(r.shear_stress_pa).epsilon(1e-6));
  for (int k = 0; k < 3; ++k) {
    INFO("slab " << k << ": " << r.slab_shear_stress_pa[k] << " +- " << r.slab_shear_stress_se[k]
                 << " Pa, cell " << r.shear_stress_pa << " Pa");
    CHECK(std::fabs(r.slab_shear_stress_pa[k] - mean) <
          std::max(3.0 * r.slab_shear_stress_se[k], 0.1 * mean));
  }
  // And the mean velocity is the imposed linear profile (slab centres at (k + 1/2) Ly / 3).
  const double u_lo = r.slab_velocity_m_s[0], u_hi = r.slab_velocity_m_s[2];
  CHECK((u_hi - u_lo) / (2.0 / 3.0 * r.cell_y_m) == Approx(r.shear_rate_s).epsilon(0.25));
}

TEST_CASE("A wall slips at no more than its contact friction", "[rheometry]") {
  CellOptions o = quick(0.03, 5);
  o.particles = 200;
  o.wall_friction = 0.2;
  const CellResult r = run_wall_point(small_case(0.5), o);
  REQUIRE(r.status == RunStatus::completed);
  INFO("wall mu " << r.wall_mu << " +- " << r.wall_mu_se << ", slip " << r.slip_velocity_m_s
                  << " of " << r.top_velocity_m_s);
  CHECK(r.wall_mu <= 0.2 + 2 * r.wall_mu_se);
  CHECK(r.wall_mu > 0.05);
  // Below the bulk's friction the material slides over the wall as a block.
  CHECK(r.slip_velocity_m_s > 0.3 * r.top_velocity_m_s);
  CHECK(r.normal_stress_pa == Approx(o.pressure_pa).epsilon(0.1));
}

TEST_CASE("The mu(I) fit recovers known parameters and their errors", "[rheometry]") {
  // Exact points of mu_s 0.38, mu_2 0.64, I_0 0.28 with errors 0.005, perturbed by +-1 se.
  const double ms = 0.38, m2 = 0.64, i0 = 0.28;
  std::vector<Point> pts;
  const double is[] = {1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0};
  int k = 0;
  for (double i : is) {
    const double se = 0.005;
    pts.push_back({i, ms + (m2 - ms) / (1 + i0 / i) + ((k++ % 2) ? se : -se), se});
  }
  const Fit f = fit_mu_of_i(pts);
  REQUIRE(f.ok);
  CHECK(f.dof == 4);
  CHECK(std::fabs(f.value[0] - ms) < 3 * f.se[0]);
  CHECK(std::fabs(f.value[1] - m2) < 3 * f.se[1]);
  CHECK(std::fabs(f.value[2] - i0) < 3 * f.se[2]);
  CHECK(f.se[0] > 0.001);
  CHECK(f.se[0] < 0.01);
  CHECK(f.chi2 == Approx(7.0).margin(4.0));  // seven residuals of about one se each
  // Exact data: the exact parameters and chi2 0.
  for (std::size_t q = 0; q < pts.size(); ++q)
    pts[q].value = ms + (m2 - ms) / (1 + i0 / pts[q].inertial_number);
  const Fit e = fit_mu_of_i(pts);
  CHECK(e.value[0] == Approx(ms).epsilon(1e-6));
  CHECK(e.value[1] == Approx(m2).epsilon(1e-6));
  CHECK(e.value[2] == Approx(i0).epsilon(1e-5));
  CHECK(e.chi2 < 1e-8);
  // phi(I) = phi_0 - b I from exact points.
  std::vector<Point> ph;
  for (double i : is) ph.push_back({i, 0.6 - 0.3 * i, 0.002});
  const Fit p = fit_phi_of_i(ph);
  REQUIRE(p.ok);
  CHECK(p.value[0] == Approx(0.6));
  CHECK(p.value[1] == Approx(0.3));
  // Weighted least squares of a line: var(phi_0) = sum(w I^2) / det.
  double s0 = 0, s1 = 0, s2 = 0;
  for (double i : is) s0 += 1 / 4e-6, s1 += i / 4e-6, s2 += i * i / 4e-6;
  CHECK(p.se[0] == Approx(std::sqrt(s2 / (s0 * s2 - s1 * s1))));
  // Too few points: a status, not a throw.
  const Fit bad = fit_mu_of_i({pts[0], pts[1]});
  CHECK_FALSE(bad.ok);
  CHECK_FALSE(bad.message.empty());
}

// Three points for three parameters: the curve passes through each (chi2 0, dof 0) and the
// standard errors mean nothing; such a "fit" was written as one. Now fewer than kMinMuFitPoints
// distinct inertial numbers is not fitted, with a status saying how many are needed; a point
// repeated does not count twice.
TEST_CASE("The mu(I) fit needs four distinct inertial numbers", "[rheometry][hostile]") {
  const auto mu = [](double i) { return 0.38 + 0.26 / (1 + 0.28 / i); };
  std::vector<Point> three = {
      {0.01, mu(0.01), 0.005}, {0.03, mu(0.03), 0.005}, {0.1, mu(0.1), 0.005}};
  const Fit f3 = fit_mu_of_i(three);
  CHECK_FALSE(f3.ok);
  CHECK(f3.message.find("not fitted") != std::string::npos);
  CHECK(f3.message.find("needs at least 4") != std::string::npos);
  std::vector<Point> repeated = three;
  repeated.push_back(three[1]);
  CHECK_FALSE(fit_mu_of_i(repeated).ok);
  std::vector<Point> four = three;
  four.push_back({0.3, mu(0.3), 0.005});
  const Fit f4 = fit_mu_of_i(four);
  REQUIRE(f4.ok);
  CHECK(f4.dof == 1);
  CHECK(f4.value[0] == Approx(0.38).epsilon(1e-5));
}

TEST_CASE("A cell whose strain would take more steps than a count can hold fails at once",
          "[rheometry]") {
  // 1e300 units of strain at a finite rate: the step count would overflow a 64-bit integer.
  for (const bool wall : {false, true}) {
    CellOptions o = quick(0.03, 7);
    o.average_strain = 1e300;
    const CellResult r =
        wall ? run_wall_point(small_case(0.5), o) : run_shear_point(small_case(0.5), o);
    INFO(r.message);
    CHECK(r.status == RunStatus::failed);
    CHECK(r.message.find("steps") != std::string::npos);
  }
}
