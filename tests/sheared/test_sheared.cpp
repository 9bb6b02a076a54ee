// The sheared-flow model against independent values: the rigid plug's closed form and kinematics
// (a strong bulk), the rigid plug's upper bound, circular Couette flow (flat flights, Newtonian),
// plane Couette and Couette-Poiseuille flow (thin gap, wide channel), mass conservation, the exact
// power relation, and mesh convergence.

#include <algorithm>
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include "screwflow/core/kinematics.hpp"
#include "screwflow/model/balances.hpp"
#include "screwflow/sheared/sheared.hpp"
#include "sheared/fe.hpp"

using namespace screwflow;
namespace sh = screwflow::sheared;

namespace {
// The graded 2 x 3 mesh of the Jacobian and wall-law tests: r in [0.34, 1], zeta in [0, 4].
sh::detail::Mesh graded_test_mesh() {
  sh::detail::Mesh m;
  m.nr = 2;
  m.nz = 3;
  m.re = sh::detail::graded_edges(0.34, 1.0, 2, 2.0);
  m.ze = sh::detail::graded_edges(0.0, 4.0, 3, 2.0);
  return m;
}

// The campaign's reduced geometry: r_b = 19 mm, r_s = 6.5 mm, pitch p/d * 2 r_b.
sh::Options campaign(double pitch_ratio, double mu_b, double mu_screw, double mu_bulk) {
  sh::Options o;
  o.geometry = Geometry{0.019, 0.0065, 2 * 0.019 * pitch_ratio, 0, 0};
  o.speed_rad_s = 20.0;
  o.barrel.friction = mu_b;
  o.shaft.friction = mu_screw;
  o.flight.friction = mu_screw;
  o.mu_s = mu_bulk;
  o.mu_2 = mu_bulk;
  o.cells_r = 3;
  o.cells_zeta = 6;
  return o;
}

double barrel_helix(const sh::Options& o) {
  return std::atan(o.geometry.pitch_m / (2 * kPi) / o.geometry.barrel_radius_m);
}

// The assembled Jacobian at x against central differences (F(x + h e_c) - F(x - h e_c)) / 2h,
// h = 1e-6: the largest entry error and the largest entry.
struct JacobianCheck {
  double worst = 0.0, scale = 0.0;
};
JacobianCheck check_jacobian(const sh::detail::Problem& p, const std::vector<double>& x,
                             const sh::detail::Law& law) {
  std::vector<double> f, fp, fm;
  Eigen::SparseMatrix<double> jac;
  p.assemble(x, law, f, &jac);
  const Eigen::MatrixXd dense(jac);
  JacobianCheck out;
  out.scale = dense.cwiseAbs().maxCoeff();
  for (int c = 0; c < p.size(); ++c) {
    auto xp = x, xm = x;
    xp[c] += 1e-6;
    xm[c] -= 1e-6;
    p.assemble(xp, law, fp, nullptr);
    p.assemble(xm, law, fm, nullptr);
    for (int r = 0; r < p.size(); ++r)
      out.worst = std::max(out.worst, std::abs((fp[r] - fm[r]) / 2e-6 - dense(r, c)));
  }
  return out;
}

}  // namespace

TEST_CASE("AStrongBulkWithAFrictionlessScrewIsThePapersRigidPlug", "[sheared]") {
  // cot(phi_b) = tan(alpha_b), V_a / (omega r_b) = sin(alpha_b) cos(alpha_b) (Gupta and Nott),
  // in the limit of a rigid bulk (mu_s -> infinity) and a sharp yield (eps -> 0).
  for (double x : {1.0, 3.0}) {
    auto o = campaign(x, 0.5, 0.0, 20.0);
    o.rate_regularisation = 1e-3;
    const auto r = sh::solve(o);
    INFO(r.message);
    REQUIRE(r.status == sh::Status::converged);
    const double a = barrel_helix(o);
    CHECK(r.scaled_axial_velocity == Approx(std::sin(a) * std::cos(a)).epsilon(1e-5));
    CHECK(r.phi_b_wall_rad == Approx(0.5 * kPi - a).epsilon(1e-5));
    // The plug slides over the whole barrel at its own velocity (angle phi_b to e_theta): the
    // friction on it is mu_b P_n against that velocity, axial part -mu_b sin(phi_b) = -mu_b cos(a)
    // per unit normal force (to the slip regularisation, delta^2 / (2 |s|^2) < 5e-3).
    CHECK(r.mobilised_barrel == Approx(0.5).epsilon(5e-3));
    CHECK(r.axial_friction_barrel == Approx(-0.5 * std::cos(a)).epsilon(5e-3));
    CHECK(r.axial_friction_shaft == 0.0);
  }
}

TEST_CASE("AStrongBulkWithScrewFrictionMovesAsARigidPlugBelowTheUpperBound", "[sheared]") {
  for (double x : {1.0, 2.0}) {
    auto o = campaign(x, 0.5, 0.3, 20.0);
    // Rigid to 1e-3 needs a sharper yield than the default regularisation (2e-2): the strong bulk
    // below yield is a fluid of viscosity mu P / eps.
    o.rate_regularisation = 1e-2;
    o.slip_regularisation = 1e-2;
    const auto r = sh::solve(o);
    INFO(r.message);
    REQUIRE(r.status == sh::Status::converged);
    // Rigid: v_z is the same everywhere, and V_a is the plug kinematics at the field's own phi_b.
    const auto [lo, hi] = std::minmax_element(r.field_v_z_m_s.begin(), r.field_v_z_m_s.end());
    CHECK((*hi - *lo) / r.axial_velocity_m_s < 1e-3);
    CHECK(r.scaled_axial_velocity ==
          Approx(scaled_axial_velocity(o.geometry, r.phi_b_wall_rad)).epsilon(1e-3));
    // Screw friction lowers the throughput below the frictionless value and phi_b below the
    // rigorous upper bound of the balances.
    const double a = barrel_helix(o);
    CHECK(r.scaled_axial_velocity < std::sin(a) * std::cos(a));
    const Friction f{0.5, 0.3, 0.3};
    CHECK(r.phi_b_wall_rad > 0.0);
    CHECK(r.phi_b_wall_rad <= phi_upper_bound_rad(o.geometry, f));
  }
}

TEST_CASE("TheExactPowerRelationHoldsForAnyBulk", "[sheared]") {
  // (Tz) - h (Fz): the rigid virtual motion's power on the barrel equals minus that on the screw;
  // with a frictionless screw the barrel term vanishes by itself.
  for (double mu : {20.0, 0.38}) {
    auto o = campaign(2.0, 0.5, 0.3, mu);
    auto r = sh::solve(o);
    REQUIRE(r.status == sh::Status::converged);
    CHECK(std::abs(r.barrel_power_term + r.screw_power_term) <
          1e-8 * std::abs(r.barrel_power_term));
    CHECK(r.barrel_power_term > 0.0);
    o = campaign(2.0, 0.5, 0.0, mu);
    r = sh::solve(o);
    REQUIRE(r.status == sh::Status::converged);
    CHECK(std::abs(r.barrel_power_term) < 1e-9);
  }
}

TEST_CASE("ABulkStrongerThanTheBarrelKeepsTheFrictionlessClosedForm", "[sheared]") {
  // mu_s = 0.6 > mu_b = 0.5: no yielding, so the rigid plug's closed form holds to the
  // regularisation's creep; a bulk weaker than the barrel shears next to it and conveys less.
  auto o = campaign(2.0, 0.5, 0.0, 0.6);
  auto r = sh::solve(o);
  REQUIRE(r.status == sh::Status::converged);
  const double a = barrel_helix(o), closed = std::sin(a) * std::cos(a);
  CHECK(r.scaled_axial_velocity == Approx(closed).epsilon(2e-3));
  o = campaign(2.0, 0.5, 0.0, 0.38);
  r = sh::solve(o);
  REQUIRE(r.status == sh::Status::converged);
  CHECK(r.scaled_axial_velocity < closed * 0.995);
}

namespace {

// Lead 0: the flights are discs z = const, frictionless; no slip at shaft (at rest) and barrel
// (turning at -omega r_b in the screw frame), a Newtonian bulk. Exact: circular Couette flow,
// v_theta = A r + B / r, v_z = v_r = 0.
sh::Options couette_options() {
  sh::Options o = campaign(1.0, 0.5, 0.0, 1.0);
  o.lead_m = 0.0;
  o.rheology = sh::Rheology::newtonian;
  o.barrel.law = sh::WallLaw::no_slip;
  o.shaft.law = sh::WallLaw::no_slip;
  return o;
}

}  // namespace

TEST_CASE("FlatFlightsWithANewtonianBulkGiveCircularCouetteFlow", "[sheared]") {
  sh::Options o = couette_options();
  const double rb = o.geometry.barrel_radius_m, rs = o.geometry.shaft_radius_m;
  const double w = o.speed_rad_s;
  // Screw frame: v(r_s) = 0, v(r_b) = -omega r_b; lab frame adds omega r.
  const double bcoef = w * rb * rb * rs * rs / (rb * rb - rs * rs);
  const double acoef = -bcoef / (rs * rs);
  double err[2];
  for (int level = 0; level < 2; ++level) {
    o.cells_r = 4 << level;
    o.cells_zeta = 2;
    const auto r = sh::solve(o);
    INFO(r.message);
    REQUIRE(r.status == sh::Status::converged);
    double e = 0.0;
    for (std::size_t k = 0; k < r.field_r_m.size(); ++k) {
      const double x = r.field_r_m[k];
      const double exact = acoef * x + bcoef / x + w * x;
      e = std::max(e, std::abs(r.field_v_theta_m_s[k] - exact));
      CHECK(std::abs(r.field_v_z_m_s[k]) < 1e-9 * w * rb);
      CHECK(std::abs(r.field_v_r_m_s[k]) < 1e-9 * w * rb);
    }
    err[level] = e / (w * rb);
  }
  INFO("nodal errors " << err[0] << " " << err[1]);
  CHECK(err[1] < 5e-4);
  CHECK(err[0] / err[1] > 6.0);  // Q2: third order at the nodes or better
}

TEST_CASE("CircularCouetteFlowLoadsEveryWallAndTheSideFaceUniformly", "[sheared]") {
  // The Couette flow above carries a uniform pressure and no normal viscous stress (tau_rr =
  // tau_thetatheta = tau_zz = 0), so P_n = 1 on every wall and -sigma_thetatheta = 1 on the side face:
  // Pb_k = Ps_k = p^(k+1) / (k+1), Plw_k = Ptw_k = (r_b^(k+1) - r_s^(k+1)) / (k+1) and
  // P-bar = (r_b - r_s) p, per unit mean barrel stress.
  sh::Options o = couette_options();
  o.cells_r = 8;
  o.cells_zeta = 2;
  const auto r = sh::solve(o);
  REQUIRE(r.status == sh::Status::converged);
  const double rb = o.geometry.barrel_radius_m, rs = o.geometry.shaft_radius_m;
  const double p = o.geometry.pitch_m;
  const PressureMoments m = sh::wall_moments(o, r);
  const double tol = 1e-4;  // the Q2 field's error in the Couette profile (test above)
  CHECK(m.pb0 == Approx(p).epsilon(1e-12));  // the normalisation itself
  CHECK(m.pb1 == Approx(p * p / 2).epsilon(tol));
  CHECK(m.ps0 == Approx(p).epsilon(tol));
  CHECK(m.ps1 == Approx(p * p / 2).epsilon(tol));
  const double flight[3] = {rb - rs, (rb * rb - rs * rs) / 2, (rb * rb * rb - rs * rs * rs) / 3};
  const double leading[3] = {m.plw0, m.plw1, m.plw2}, trailing[3] = {m.ptw0, m.ptw1, m.ptw2};
  for (int k = 0; k < 3; ++k) {
    CHECK(leading[k] == Approx(flight[k]).epsilon(tol));
    CHECK(trailing[k] == Approx(flight[k]).epsilon(tol));
  }
  CHECK(m.pbar == Approx((rb - rs) * p).epsilon(tol));
  // The side face's shear: tau_rt = eta (dv/dr - v/r) = -2 eta B / r^2 for v = A r + B / r (screw
  // frame, v(r_s) = 0, v(r_b) = -omega r_b), tau_zt = 0; eta = viscosity / omega per unit stress.
  const double w = o.speed_rad_s;
  const double bcoef = w * rb * rb * rs * rs / (rb * rb - rs * rs);
  const double shear = o.viscosity / w * (-2.0 * bcoef) * (1.0 / rs - 1.0 / rb);
  const SideResultants& side = r.side_resultants;
  CHECK(side.pbar == Approx((rb - rs) * p).epsilon(tol));
  CHECK(side.zbar == Approx((rb - rs) * p * p / 2).epsilon(tol));
  CHECK(side.sr00 == Approx(p * shear).epsilon(1e-3));
  CHECK(side.sr01_sz10 == Approx(p * p / 2 * shear).epsilon(1e-3));
  const PressureProfiles pr = sh::wall_profiles(r);
  REQUIRE(pr.zeta_m.size() == pr.barrel.size());
  REQUIRE(pr.shaft.size() == pr.barrel.size());
  REQUIRE(pr.r_m.size() == pr.leading.size());
  REQUIRE(pr.trailing.size() == pr.leading.size());
  for (const auto* v : {&pr.barrel, &pr.shaft, &pr.leading, &pr.trailing})
    for (double x : *v) CHECK(x == Approx(1.0).epsilon(tol));
  CHECK(std::is_sorted(pr.zeta_m.begin(), pr.zeta_m.end()));
  CHECK(std::is_sorted(pr.r_m.begin(), pr.r_m.end()));
}

TEST_CASE("TheWallMomentsIntegratePolynomialsOnTheHelicalWallsExactly", "[sheared]") {
  // The wall quadrature (3 Gauss points per edge) is exact for polynomials of degree 5 per edge:
  // with P_n replaced by 1 + zeta / p on barrel and shaft and by r^2 / r_b^2 on the helicoids,
  // the moments are closed forms whatever the helix (the area element sqrt(r^2 + h^2) dr).
  sh::Options o = campaign(3.0, 0.5, 0.5, 0.36);
  auto r = sh::solve(o);
  REQUIRE(r.status == sh::Status::converged);
  const double rb = o.geometry.barrel_radius_m, rs = o.geometry.shaft_radius_m;
  const double p = o.geometry.pitch_m;
  for (auto& w : r.wall_points)
    w.normal_stress = w.wall < 2 ? 1.0 + w.zeta_m / p : w.r_m * w.r_m / (rb * rb);
  const PressureMoments m = sh::wall_moments(o, r);
  const auto pw = [](double a, int k) { return std::pow(a, k); };
  const double leading[3] = {m.plw0, m.plw1, m.plw2}, trailing[3] = {m.ptw0, m.ptw1, m.ptw2};
  CHECK(m.pb0 == Approx(1.5 * p).epsilon(1e-12));
  CHECK(m.pb1 == Approx(p * p / 2 + p * p / 3).epsilon(1e-12));
  CHECK(m.ps0 == Approx(1.5 * p).epsilon(1e-12));
  CHECK(m.ps1 == Approx(p * p / 2 + p * p / 3).epsilon(1e-12));
  for (int k = 0; k < 3; ++k) {
    const double exact = (pw(rb, k + 3) - pw(rs, k + 3)) / ((k + 3) * rb * rb);
    CHECK(leading[k] == Approx(exact).epsilon(1e-12));
    CHECK(trailing[k] == Approx(exact).epsilon(1e-12));
  }
}

TEST_CASE("AThinGapWideChannelGivesPlaneCouetteAndCouettePoiseuilleFlow", "[sheared]") {
  // H = r_b - r_s << r_b and << the channel width: mid-channel, with no slip at barrel and shaft
  // and frictionless flights, the down-channel velocity is plane Couette, u_t = -cos(a_b) y, and
  // the cross-channel one carries no net flux, u_n = sin(a_b) y (3 y - 2), y = (r - r_s) / H
  // (the classical drag flows of a screw channel, e.g. Tadmor and Klein). Curvature adds O(H/r_b).
  sh::Options o = campaign(1.0, 0.5, 0.0, 1.0);
  o.geometry.shaft_radius_m = 0.98 * o.geometry.barrel_radius_m;
  o.rheology = sh::Rheology::newtonian;
  o.barrel.law = sh::WallLaw::no_slip;
  o.shaft.law = sh::WallLaw::no_slip;
  o.cells_r = 4;
  o.cells_zeta = 24;
  o.grading = 8.0;
  const auto r = sh::solve(o);
  INFO(r.message);
  REQUIRE(r.status == sh::Status::converged);
  const double rb = o.geometry.barrel_radius_m, rs = o.geometry.shaft_radius_m;
  const double w = o.speed_rad_s, h = o.geometry.pitch_m / (2 * kPi);
  const int j = r.nodes_zeta / 2;  // mid-channel
  double worst = 0.0;
  for (int i = 0; i < r.nodes_r; ++i) {
    const int k = j * r.nodes_r + i;
    const double x = r.field_r_m[k], y = (x - rs) / (rb - rs);
    const double c = x / std::hypot(x, h), s = h / std::hypot(x, h);
    // Screw-frame helical components from the lab velocity.
    const double vt = r.field_v_theta_m_s[k] / (w * rb) - x / rb,
                 vz = r.field_v_z_m_s[k] / (w * rb);
    const double ut = c * vt - s * vz, un = -s * vt - c * vz;
    const double cb = rb / std::hypot(rb, h), sb = h / std::hypot(rb, h);
    worst = std::max(worst, std::abs(ut - (-cb * y)));
    worst = std::max(worst, std::abs(un - sb * y * (3 * y - 2)));
  }
  CHECK(worst < 0.01);  // half of H / r_b
}

TEST_CASE("MassIsConservedThroughEveryCylinderAndHelicoid", "[sheared]") {
  // The net flux through r = const and through zeta = const vanishes exactly; the discrete
  // (weakly incompressible) solution approaches it as the mesh is refined.
  double imbalance[2];
  for (int level = 0; level < 2; ++level) {
    auto o = campaign(2.0, 0.5, 0.3, 0.38);
    o.cells_r = 2 << level;
    o.cells_zeta = 4 << level;
    const auto r = sh::solve(o);
    REQUIRE(r.status == sh::Status::converged);
    imbalance[level] = r.mass_flux_imbalance;
  }
  CHECK(imbalance[1] < 0.005);
  CHECK(imbalance[1] < imbalance[0]);
}

TEST_CASE("TheDischargeConvergesUnderMeshRefinement", "[sheared]") {
  // A sheared case (bulk weaker than the walls): successive differences of V_a at 2x4, 4x8, 8x16
  // cells shrink, at an observed order log2(d1 / d2) of at least 0.7 (the yield surfaces and
  // shear layers are not resolved, so not the elements' third order), and the Richardson
  // estimate of the finest mesh's error is below 2 %.
  double va[3];
  for (int level = 0; level < 3; ++level) {
    auto o = campaign(2.0, 0.5, 0.3, 0.38);
    o.cells_r = 2 << level;
    o.cells_zeta = 4 << level;
    o.grading = 2.0;
    const auto r = sh::solve(o);
    INFO(r.message);
    REQUIRE(r.status == sh::Status::converged);
    va[level] = r.scaled_axial_velocity;
  }
  const double d1 = std::abs(va[1] - va[0]), d2 = std::abs(va[2] - va[1]);
  INFO("V_a " << va[0] << " " << va[1] << " " << va[2] << " order " << std::log2(d1 / d2));
  const double order = std::log2(d1 / d2);
  CHECK(order > 0.7);
  CHECK(d2 / (std::pow(2.0, order) - 1.0) < 0.02 * va[2]);
}

TEST_CASE("InvalidOptionsAreAFailedStatusNamingTheRule", "[sheared]") {
  auto o = campaign(2.0, 0.5, 0.3, 0.38);
  o.mu_2 = 0.2;
  auto r = sh::solve(o);
  CHECK(r.status == sh::Status::failed);
  CHECK(r.message.find("mu_2") != std::string::npos);
  o = campaign(2.0, 0.0, 0.3, 0.38);
  CHECK(sh::validate(o).find("barrel.friction") != std::string::npos);
  o = campaign(2.0, 0.5, 0.3, 0.38);
  o.geometry.shaft_radius_m = o.geometry.barrel_radius_m;
  CHECK(sh::validate(o).find("shaft_radius_m") != std::string::npos);
}

TEST_CASE("TheAssembledJacobianMatchesCentralDifferences", "[sheared]") {
  // A random state on a graded 2 x 3 mesh with friction on every wall and a rate-dependent bulk:
  // every entry of the Jacobian against (F(x + h e_c) - F(x - h e_c)) / 2h.
  namespace d = sh::detail;
  const d::Mesh m = graded_test_mesh();
  const d::WallSpec walls[4] = {
      {0.3, false, {}, {}}, {0.5, false, {}, {}}, {0.3, false, {}, {}}, {0.3, false, {}, {}}};
  const d::Problem p(m, 4.0 / (2 * kPi), walls, 4.0);
  d::Law law;
  law.mu_s = 0.38;
  law.mu_2 = 0.6;
  law.i_scale = 0.05;
  law.eps = 0.05;
  law.delta = 0.05;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> x(p.size());
  for (int k = 0; k < p.size(); ++k) x[k] = p.is_pressure(k) ? 1.0 + u(rng) : u(rng);
  p.apply_dirichlet(x);
  const JacobianCheck j = check_jacobian(p, x, law);
  CHECK(j.worst < 1e-7 * j.scale);
}

namespace {

// Every zero-gravity campaign geometry (r_b = 8 mm, r_s = 2.75 mm, barrel friction 0.5) at one
// screw friction, with the campaign particles' measured bulk (mu_s = 0.3562, quasi-static), on the
// default mesh and regularisation: each must converge and satisfy the exact power relation, with
// forward flow.
void campaign_grid_converges(double mu_screw) {
  for (double x : {1.0, 2.0, 3.0, 4.0, 5.0}) {
    sh::Options o;
    o.geometry = Geometry{0.008, 0.00275, 2 * 0.008 * x, 0.001, 0.0001};
    o.speed_rad_s = 20.0;
    o.barrel.friction = 0.5;
    o.shaft.friction = mu_screw;
    o.flight.friction = mu_screw;
    o.mu_s = 0.3562;
    o.mu_2 = 0.3562;
    const auto r = sh::solve(o);
    INFO("p/d " << x << ", screw friction " << mu_screw << ": " << r.message);
    CHECK(r.status == sh::Status::converged);
    // The exact relation: barrel + screw power terms = 0 (with a frictionless screw, the barrel
    // term alone is zero: its friction has no component along the helix).
    if (mu_screw == 0.0)
      CHECK(std::abs(r.barrel_power_term) < 1e-9);
    else
      CHECK(std::abs(r.barrel_power_term + r.screw_power_term) <=
            1e-8 * std::abs(r.barrel_power_term));
    // Forward flow, below the frictionless closed form sin(a_b) cos(a_b) only with screw friction.
    const double a = barrel_helix(o);
    CHECK(r.scaled_axial_velocity > 0.0);
    if (mu_screw > 0.0) CHECK(r.scaled_axial_velocity < std::sin(a) * std::cos(a));
  }
}

}  // namespace

TEST_CASE("EveryCampaignGeometryConvergesWithAFrictionlessScrew", "[sheared][robustness]") {
  campaign_grid_converges(0.0);
}

TEST_CASE("EveryCampaignGeometryConvergesWithScrewFriction03", "[sheared][robustness]") {
  campaign_grid_converges(0.3);
}

TEST_CASE("EveryCampaignGeometryConvergesWithScrewFriction05", "[sheared][robustness]") {
  campaign_grid_converges(0.5);
}

// The nonlocal granular fluidity (Options::nonlocal_amplitude, docs/sheared.md section 3).

TEST_CASE("TheNonlocalJacobianMatchesCentralDifferences", "[sheared][nonlocal]") {
  // The coupled problem with the fluidity field: every entry of the Jacobian against central
  // differences, at a random state with a positive fluidity and friction on every wall.
  namespace d = sh::detail;
  d::Mesh m;
  m.nr = 2;
  m.nz = 2;
  m.re = d::graded_edges(0.34, 1.0, 2, 2.0);
  m.ze = d::graded_edges(0.0, 4.0, 2, 2.0);
  const d::WallSpec walls[4] = {
      {0.3, false, {}, {}}, {0.5, false, {}, {}}, {0.3, false, {}, {}}, {0.3, false, {}, {}}};
  const d::Problem p(m, 4.0 / (2 * kPi), walls, 4.0, true);
  REQUIRE(p.components() == 4);
  d::Law law;
  law.mu_s = 0.38;
  law.eps = 0.05;
  law.delta = 0.05;
  law.nonlocal = true;
  law.a2 = 0.004;
  law.k_loc = 100.0;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> x(p.size());
  for (int k = 0; k < p.size(); ++k)
    x[k] = p.is_pressure(k) ? 1.0 + u(rng) : p.is_fluidity(k) ? 1.0 + u(rng) : u(rng);
  p.apply_dirichlet(x);
  const JacobianCheck j = check_jacobian(p, x, law);
  CHECK(j.worst < 1e-7 * j.scale);
}

TEST_CASE("TheFluidityEquationIsAScreenedPoissonEquationBelowYield", "[sheared][nonlocal]") {
  // At rest (a rigid rotation, gdot = 0, so mu = 0 < mu_s and g_loc = 0) the fluidity rows are the
  // weak form of sqrt(mu_s^2 + dmu^2) g - (A d)^2 lap g = 0, the creep equation of Kamrin and Koval
  // below yield (decay length xi = A d / sqrt(mu_s - mu)). With flat flights (h = 0) and a
  // zeta-independent g, lap g = g'' + g' / r, whose regular solution is the modified Bessel
  // function I_0(k r), k^2 = sqrt(mu_s^2 + dmu^2) / (A d)^2. The interior rows of that exact
  // profile vanish up to the discretisation error, which must fall with refinement.
  namespace d = sh::detail;
  const double a2 = 1e-3, mu_s = 0.38;
  d::Law law;
  law.mu_s = mu_s;
  law.eps = 1e-3;
  law.nonlocal = true;
  law.a2 = a2;
  law.k_loc = 100.0;
  law.dmu = 1e-2;
  const double k = std::sqrt(std::sqrt(mu_s * mu_s + law.dmu * law.dmu) / a2);
  std::vector<double> rel;
  for (int level = 0; level < 3; ++level) {
    d::Mesh m;
    m.nr = 4 << level;
    m.nz = 1;
    m.re = d::graded_edges(0.5, 1.0, m.nr, 1.0);
    m.ze = d::graded_edges(0.0, 0.1, 1, 1.0);
    const d::WallSpec walls[4] = {
        {0.0, false, {}, {}}, {0.5, false, {}, {}}, {0.0, false, {}, {}}, {0.0, false, {}, {}}};
    const d::Problem p(m, 0.0, walls, 0.1, true);
    std::vector<double> x(p.size(), 0.0), f;
    for (int j = 0; j < m.vz(); ++j)
      for (int i = 0; i < m.vr(); ++i) {
        // W = -1 with h = 0 is v = -r e_theta, a rigid rotation (zero strain rate).
        x[p.velocity_dof(i, j, 1)] = -1.0;
        x[p.velocity_dof(i, j, 3)] = std::cyl_bessel_i(0.0, k * m.node_r(i));
      }
    for (int j = 0; j < m.pz(); ++j)
      for (int i = 0; i < m.pr(); ++i) x[p.pressure_dof(i, j)] = 1.0;
    p.apply_dirichlet(x);
    p.assemble(x, law, f, nullptr);
    // Interior fluidity rows relative to the size of one of their terms at that node,
    // k^2 (A d)^2 g times the test function's integral (about h * 0.1 * r / 2).
    const double h = 0.5 / m.nr;
    double worst = 0.0;
    for (int j = 0; j < m.vz(); ++j)
      for (int i = 1; i + 1 < m.vr(); ++i) {
        const int dof = p.velocity_dof(i, j, 3);
        const double size = a2 * k * k * x[dof] * h * 0.1 * m.node_r(i) / 2.0;
        worst = std::max(worst, std::abs(f[dof]) / size);
      }
    INFO("level " << level << ": relative residual " << worst);
    rel.push_back(worst);
  }
  CHECK(rel[1] < rel[0] / 3.0);
  CHECK(rel[2] < rel[1] / 3.0);
  CHECK(rel[2] < 0.01);
}

TEST_CASE("AStrongBulkIsStillTheRigidPlugWithTheNonlocalLaw", "[sheared][nonlocal]") {
  // mu_s = 20 with a frictionless screw: the bulk does not yield, the fluidity decays to zero
  // (screened Poisson with zero flux at the walls) and the closed form of the rigid plug holds.
  auto o = campaign(2.0, 0.5, 0.0, 20.0);
  o.nonlocal_amplitude = 0.5;
  o.particle_diameter_m = 0.001;
  const auto r = sh::solve(o);
  INFO(r.message);
  REQUIRE(r.status == sh::Status::converged);
  const double a = barrel_helix(o);
  CHECK(r.scaled_axial_velocity == Approx(std::sin(a) * std::cos(a)).epsilon(2e-3));
}

TEST_CASE("TheNonlocalLawTendsToTheLocalOneAsTheAmplitudeVanishes", "[sheared][nonlocal]") {
  // A -> 0 (cooperativity length -> 0) with a stiff local penalty: the local law's V_a. The
  // nonlocal correction comes from shear layers of width of order xi, proportional to A, so the
  // difference must fall at least linearly as A is halved (0.6: first order with some margin;
  // A = 0.1 does not converge on this mesh, so the limit itself is not reached here).
  auto o = campaign(2.0, 0.5, 0.3, 0.38);
  const auto local = sh::solve(o);
  REQUIRE(local.status == sh::Status::converged);
  o.particle_diameter_m = 0.001;
  std::vector<double> diff;
  for (double a : {0.5, 0.25}) {
    o.nonlocal_amplitude = a;
    const auto r = sh::solve(o);
    INFO("A = " << a << ": " << r.message);
    REQUIRE(r.status == sh::Status::converged);
    diff.push_back(std::abs(r.scaled_axial_velocity / local.scaled_axial_velocity - 1.0));
  }
  INFO("relative differences from the local V_a at A = 0.5, 0.25: " << diff[0] << ", " << diff[1]);
  CHECK(diff[1] < 0.6 * diff[0]);
}

TEST_CASE("TheNonlocalLawNeedsTheParticleDiameter", "[sheared][nonlocal]") {
  auto o = campaign(2.0, 0.5, 0.3, 0.38);
  o.nonlocal_amplitude = 0.5;
  const auto r = sh::solve(o);
  CHECK(r.status == sh::Status::failed);
  CHECK(r.message.find("particle_diameter_m") != std::string::npos);
}

// The wall-layer law mu_w = smooth_min(mu_c, f(K)) (Wall::lateral, docs/sheared.md section 3).

namespace {

// The piecewise-linear interpolation of (k, f), constant outside: the unsmoothed law.
double linear_table(const std::vector<double>& k, const std::vector<double>& f, double x) {
  if (x <= k.front()) return f.front();
  if (x >= k.back()) return f.back();
  std::size_t i = 0;
  while (x > k[i + 1]) ++i;
  return f[i] + (f[i + 1] - f[i]) * (x - k[i]) / (k[i + 1] - k[i]);
}

SlipLimitCurve rising_curve() {
  // 0.2 up to K = 1, rising linearly to 0.4 at K = 2.5 (a provisional shape, not a measurement).
  return SlipLimitCurve{{1.0, 2.5}, {0.2, 0.4}};
}

}  // namespace

TEST_CASE("TheWallLayerCurveIsTheTableAwayFromItsKinksAndSmoothAtThem", "[sheared][wall-law]") {
  namespace d = sh::detail;
  const SlipLimitCurve c{{0.5, 1.0, 2.5, 3.0}, {0.3, 0.2, 0.4, 0.4}};
  const double w = 0.05;
  double slope_sum = 0.0;
  for (std::size_t i = 0; i + 1 < c.ratio.size(); ++i)
    slope_sum += std::abs((c.slip_limit[i + 1] - c.slip_limit[i]) / (c.ratio[i + 1] - c.ratio[i]));
  // Away from the kinks: within sum |m| w^2 / (4 d) of the linear table, d the distance to the
  // nearest kink; held constant (to the same bound) far outside the table.
  for (double x : {-3.0, 0.0, 0.3, 0.75, 1.4, 1.75, 2.2, 2.75, 4.0, 40.0}) {
    double dist = 1e300;
    for (double k : c.ratio) dist = std::min(dist, std::abs(x - k));
    INFO("K = " << x);
    CHECK(std::abs(d::curve_value(c, x, w) - linear_table(c.ratio, c.slip_limit, x)) <=
          slope_sum * w * w / (4 * dist) + 1e-15);
  }
  // At a kink: the rounding is (m_i - m_{i-1}) w / 2 (m the slopes either side), plus the other
  // kinks' tails (the nearest 0.5 away).
  CHECK(std::abs(d::curve_value(c, 1.0, w) - (0.2 + (0.4 / 3.0 + 0.2) * w / 2)) <=
        slope_sum * w * w / (4 * 0.5));
  // C1: the dual derivative against a central difference, at and next to every kink.
  for (double k : c.ratio)
    for (double x : {k - 0.01, k, k + 0.01}) {
      d::Dual<1> kk(x);
      kk.d[0] = 1.0;
      const double exact = d::curve_value(c, kk, w).d[0];
      const double fd = (d::curve_value(c, x + 1e-6, w) - d::curve_value(c, x - 1e-6, w)) / 2e-6;
      CHECK(exact == Approx(fd).margin(1e-7));
    }
  // The derivative is continuous across a kink: its jump over +-1e-4 is O(1e-4 / w).
  auto slope = [&](double x) {
    d::Dual<1> kk(x);
    kk.d[0] = 1.0;
    return d::curve_value(c, kk, w).d[0];
  };
  CHECK(std::abs(slope(1.0 + 1e-4) - slope(1.0 - 1e-4)) < 1e-2);
  // One point: a constant.
  const SlipLimitCurve one{{1.0}, {0.25}};
  CHECK(d::curve_value(one, 7.0, w) == 0.25);
  // The smooth minimum: below min(a, b) by w / 2 where they are equal, by w^2 / (4 |a - b|) away.
  const double wm = 0.01;
  CHECK(d::smooth_min(0.5, 0.5, wm) == Approx(0.5 - wm / 2).epsilon(1e-12));
  for (double b : {0.1, 0.3, 0.45, 0.55, 0.8}) {
    const double m = d::smooth_min(0.5, b, wm);
    CHECK(m <= std::min(0.5, b));
    CHECK(std::min(0.5, b) - m <= wm * wm / (4 * std::abs(0.5 - b)) + 1e-15);
  }
}

TEST_CASE("KAtTheWallIsTheLateralStressRatioOfTheStressField", "[sheared][wall-law]") {
  // A Newtonian field (tau = 2 D, eta = 1) of W = a zeta (a = -0.6, so that K spans the
  // curve's kinks and its crossing of the contact friction), u_r = u_n = 0, P = 1: at the barrel
  // (r = 1, n = e_r) D_rr = 0 so sigma_nn = 1, and with D_tt = -h a, D_zz = h a,
  // D_tz = a (h^2 - 1) / 2 and the slip s = (0, 1 + a zeta, -h a zeta) (the barrel moves at
  // -e_theta), s_hat = s / sqrt(|s|^2 + delta^2):
  //   K = 1 - 2 (s_t^2 D_tt + 2 s_t s_z D_tz + s_z^2 D_zz),   p = e_r x s_hat = (0, -s_z, s_t),
  //   K_perp = 1 - 2 (s_z^2 D_tt - 2 s_t s_z D_tz + s_t^2 D_zz)   (s_t, s_z those of s_hat),
  // and mu_w = smooth_min(0.5, f(K)), the friction traction mu_w P_n |s_hat|; the strain-rate
  // variable E = (s.D.s) d_p / (|s|^2 + delta^2)^(3/2) with the same D.
  namespace d = sh::detail;
  const d::Mesh m = graded_test_mesh();
  const double h = 4.0 / (2 * kPi), a = -0.6;
  d::WallSpec walls[4] = {
      {0.0, false, {}, {}}, {0.5, false, {}, {}}, {0.0, false, {}, {}}, {0.0, false, {}, {}}};
  walls[1].lateral = SlipLimitCurve{{0.5, 1.0, 1.6}, {0.1, 0.25, 0.7}};
  const d::Problem p(m, h, walls, 4.0);
  d::Law law;
  law.newtonian = true;
  law.eta = 1.0;
  law.delta = 0.05;
  law.dp = 0.1;  // d_p / r_b, for E
  std::vector<double> x(p.size(), 0.0);
  for (int j = 0; j < m.vz(); ++j)
    for (int i = 0; i < m.vr(); ++i) x[p.velocity_dof(i, j, 1)] = a * m.node_z(j);
  for (int j = 0; j < m.pz(); ++j)
    for (int i = 0; i < m.pr(); ++i) x[p.pressure_dof(i, j)] = 1.0;
  p.apply_dirichlet(x);
  const auto t = p.wall_terms(x, law);
  const double dtt = -h * a, dzz = h * a, dtz = 0.5 * a * (h * h - 1.0);
  int barrel_points = 0;
  double kmin = 1e300, kmax = -1e300;
  for (const auto& w : t.points) {
    if (w.wall != static_cast<int>(d::Side::barrel)) continue;
    ++barrel_points;
    const double st0 = 1.0 + a * w.zeta_m, sz0 = -h * a * w.zeta_m;
    const double nrm = std::sqrt(st0 * st0 + sz0 * sz0 + law.delta * law.delta);
    const double st = st0 / nrm, sz = sz0 / nrm;
    // sigma_nn enters as its smooth positive part (1 + sqrt(1 + f^2)) / 2, f = p_floor.
    const double pn_pos = 0.5 * (1.0 + std::sqrt(1.0 + law.p_floor * law.p_floor));
    const double k = (1.0 - 2.0 * (st * st * dtt + 2 * st * sz * dtz + sz * sz * dzz)) / pn_pos;
    const double kp = (1.0 - 2.0 * (sz * sz * dtt - 2 * st * sz * dtz + st * st * dzz)) / pn_pos;
    INFO("zeta " << w.zeta_m);
    CHECK(w.normal_stress == Approx(1.0).epsilon(1e-12));
    CHECK(w.k == Approx(k).epsilon(1e-10));
    CHECK(w.k_perp == Approx(kp).epsilon(1e-10));
    // E = (s.D.s) d_p / (|s|^2 + delta^2)^(3/2), s the unregularised slip.
    const double sds = st0 * st0 * dtt + 2 * st0 * sz0 * dtz + sz0 * sz0 * dzz;
    CHECK(w.e == Approx(law.dp * sds / (nrm * nrm * nrm)).epsilon(1e-10));
    const double mu = d::smooth_min(0.5, d::curve_value(walls[1].lateral, k, 0.05), 0.01);
    CHECK(w.friction == Approx(mu).epsilon(1e-10));
    CHECK(w.shear_stress == Approx(mu * pn_pos * std::hypot(st, sz)).epsilon(1e-10));
    kmin = std::min(kmin, k);
    kmax = std::max(kmax, k);
  }
  CHECK(barrel_points == 9);
  // The state spans the table's kinks and both sides of the minimum with the contact friction.
  INFO("K from " << kmin << " to " << kmax);
  CHECK(kmin < 0.5);
  CHECK(kmax > 1.6);
}

TEST_CASE("TheJacobianMatchesCentralDifferencesWithTheWallLayerLaw", "[sheared][wall-law]") {
  // The random state of the Jacobian test above, with a wall-layer curve on every wall whose K
  // range at the state's wall points covers its kinks and the crossings of the contact friction.
  namespace d = sh::detail;
  const d::Mesh m = graded_test_mesh();
  d::WallSpec walls[4] = {
      {0.3, false, {}, {}}, {0.5, false, {}, {}}, {0.3, false, {}, {}}, {0.3, false, {}, {}}};
  for (auto& w : walls) w.lateral = SlipLimitCurve{{0.8, 1.0, 1.2}, {0.1, 0.25, 0.7}};
  const d::Problem p(m, 4.0 / (2 * kPi), walls, 4.0);
  d::Law law;
  law.mu_s = 0.38;
  law.mu_2 = 0.6;
  law.i_scale = 0.05;
  law.eps = 0.05;
  law.delta = 0.05;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> x(p.size());
  for (int k = 0; k < p.size(); ++k) x[k] = p.is_pressure(k) ? 1.0 + u(rng) : u(rng);
  p.apply_dirichlet(x);
  const auto t = p.wall_terms(x, law);
  int below = 0, between = 0, above = 0, capped = 0;
  for (const auto& w : t.points) {
    below += w.k < 0.8;
    between += w.k > 0.8 && w.k < 1.2;
    above += w.k > 1.2;
    const double contact = w.wall == static_cast<int>(d::Side::barrel) ? 0.5 : 0.3;
    capped += w.friction > contact - 0.01;
  }
  INFO(below << " below, " << between << " inside, " << above << " above the table; " << capped
             << " at the contact friction");
  CHECK(below > 0);
  CHECK(between > 0);
  CHECK(above > 0);
  CHECK(capped > 0);
  const JacobianCheck j = check_jacobian(p, x, law);
  CHECK(j.worst < 1e-7 * j.scale);
}

TEST_CASE("TheJacobianMatchesCentralDifferencesWithTheStrainRateWallLaw", "[sheared][wall-law]") {
  // As above with f(E), E = (s_hat.D.s_hat) d_p / |s| (regularised), on every wall; the state's E spans the
  // curve's kinks and its crossings of the contact friction.
  namespace d = sh::detail;
  const d::Mesh m = graded_test_mesh();
  d::WallSpec walls[4] = {
      {0.3, false, {}, {}}, {0.5, false, {}, {}}, {0.3, false, {}, {}}, {0.3, false, {}, {}}};
  for (auto& w : walls) w.rate = SlipLimitCurve{{-0.1, 0.0, 0.1}, {0.1, 0.25, 0.7}};
  const d::Problem p(m, 4.0 / (2 * kPi), walls, 4.0);
  d::Law law;
  law.mu_s = 0.38;
  law.mu_2 = 0.6;
  law.i_scale = 0.05;
  law.eps = 0.05;
  law.delta = 0.05;
  law.dp = 0.125;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  std::vector<double> x(p.size());
  for (int k = 0; k < p.size(); ++k) x[k] = p.is_pressure(k) ? 1.0 + u(rng) : u(rng);
  p.apply_dirichlet(x);
  const auto t = p.wall_terms(x, law);
  int below = 0, between = 0, above = 0, capped = 0;
  for (const auto& w : t.points) {
    below += w.e < -0.1;
    between += w.e > -0.1 && w.e < 0.1;
    above += w.e > 0.1;
    const double contact = w.wall == static_cast<int>(d::Side::barrel) ? 0.5 : 0.3;
    capped += w.friction > contact - 0.01;
  }
  INFO(below << " below, " << between << " inside, " << above << " above the table; " << capped
             << " at the contact friction");
  CHECK(below > 0);
  CHECK(between > 0);
  CHECK(above > 0);
  CHECK(capped > 0);
  const JacobianCheck j = check_jacobian(p, x, law);
  CHECK(j.worst < 1e-7 * j.scale);
}

TEST_CASE("AConstantWallLayerCurveIsCoulombAtTheSmoothMinimum", "[sheared][wall-law]") {
  // f(K) = 0.3 on the 0.5 barrel and 0.2 on the 0.3 screw is Coulomb at smooth_min(mu_c, f) =
  // (mu_c + f - sqrt((mu_c - f)^2 + w^2)) / 2, w = 0.01: the same solution as the law off with
  // those coefficients, and the exact power relation holds.
  auto with_law = campaign(2.0, 0.5, 0.3, 0.38);
  with_law.barrel.lateral = SlipLimitCurve{{1.0}, {0.3}};
  with_law.shaft.lateral = SlipLimitCurve{{1.0}, {0.2}};
  with_law.flight.lateral = SlipLimitCurve{{1.0}, {0.2}};
  auto smin = [](double a, double b) {
    return 0.5 * (a + b - std::sqrt((a - b) * (a - b) + 1e-4));
  };
  auto coulomb = campaign(2.0, smin(0.5, 0.3), smin(0.3, 0.2), 0.38);
  const auto r1 = sh::solve(with_law), r0 = sh::solve(coulomb);
  INFO(r1.message << " / " << r0.message);
  REQUIRE(r1.status == sh::Status::converged);
  REQUIRE(r0.status == sh::Status::converged);
  CHECK(r1.scaled_axial_velocity == Approx(r0.scaled_axial_velocity).epsilon(1e-6));
  CHECK(r1.phi_b_layer_rad == Approx(r0.phi_b_layer_rad).epsilon(1e-6));
  CHECK(r1.mobilised_barrel == Approx(r0.mobilised_barrel).epsilon(1e-6));
  CHECK(r1.mobilised_shaft == Approx(r0.mobilised_shaft).epsilon(1e-6));
  CHECK(std::abs(r1.barrel_power_term + r1.screw_power_term) <=
        1e-8 * std::abs(r1.barrel_power_term));
}

TEST_CASE("AStrongBulkIsStillTheRigidPlugWithTheWallLayerLaw", "[sheared][wall-law]") {
  // A rigid plug slides at one velocity over the whole barrel, so with a frictionless screw the
  // barrel friction, whatever its distribution mu_w(K) P_n, can have no component along the helix:
  // cot(phi_b) = tan(alpha_b), V_a / (omega r_b) = sin(alpha_b) cos(alpha_b) still.
  for (double x : {1.0, 3.0}) {
    auto o = campaign(x, 0.5, 0.0, 20.0);
    o.barrel.lateral = rising_curve();
    o.rate_regularisation = 1e-3;
    o.slip_regularisation = 1e-3;
    const auto r = sh::solve(o);
    INFO("p/d " << x << ": " << r.message);
    REQUIRE(r.status == sh::Status::converged);
    const double a = barrel_helix(o);
    CHECK(r.scaled_axial_velocity == Approx(std::sin(a) * std::cos(a)).epsilon(1e-4));
    CHECK(1.0 / std::tan(r.phi_b_wall_rad) == Approx(std::tan(a)).epsilon(1e-4));
    // The law is active: the barrel mobilises the curve's 0.2 - 0.4, not the contact 0.5.
    CHECK(r.mobilised_barrel < 0.45);
  }
}

TEST_CASE("TheDischargeConvergesUnderMeshRefinementWithTheWallLayerLaw", "[sheared][wall-law]") {
  // As the mesh test above, with the provisional rising curve on every wall.
  double va[3];
  for (int level = 0; level < 3; ++level) {
    auto o = campaign(2.0, 0.5, 0.3, 0.38);
    o.barrel.lateral = o.shaft.lateral = o.flight.lateral = rising_curve();
    o.cells_r = 2 << level;
    o.cells_zeta = 4 << level;
    const auto r = sh::solve(o);
    INFO(r.message);
    REQUIRE(r.status == sh::Status::converged);
    va[level] = r.scaled_axial_velocity;
  }
  const double d1 = std::abs(va[1] - va[0]), d2 = std::abs(va[2] - va[1]);
  const double order = std::log2(d1 / d2);
  INFO("V_a " << va[0] << " " << va[1] << " " << va[2] << " order " << order);
  CHECK(order > 0.7);
  CHECK(d2 / (std::pow(2.0, order) - 1.0) < 0.02 * va[2]);
}

TEST_CASE("ABadWallLayerCurveIsAFailedStatusNamingTheRule", "[sheared][wall-law]") {
  auto o = campaign(2.0, 0.5, 0.3, 0.38);
  o.barrel.lateral = SlipLimitCurve{{1.0, 2.0}, {0.2}};
  CHECK(sh::validate(o).find("barrel.lateral") != std::string::npos);
  o.barrel.lateral = SlipLimitCurve{{1.0, 1.0}, {0.2, 0.3}};
  CHECK(sh::validate(o).find("strictly increasing") != std::string::npos);
  o.barrel.lateral = SlipLimitCurve{};
  o.flight.lateral = SlipLimitCurve{{1.0}, {-0.1}};
  CHECK(sh::validate(o).find("flight.lateral.slip_limit") != std::string::npos);
  o.flight.lateral = SlipLimitCurve{};
  o.shaft.strain_rate = SlipLimitCurve{{0.0}, {0.2}};
  CHECK(sh::validate(o).find("particle_diameter_m") != std::string::npos);
  o.particle_diameter_m = 0.001;
  CHECK(sh::validate(o).empty());
  o.shaft.lateral = SlipLimitCurve{{1.0}, {0.2}};
  CHECK(sh::validate(o).find("one wall-layer law per wall") != std::string::npos);
}
