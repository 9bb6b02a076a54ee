// The Ipopt-backed closures (least-squares, bounds, paper) against independent values: the
// closed-form upper bound, a feasible prior that must be recovered, the frictionless limit,
// sticking.

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include "model/nlp.hpp"
#include "model/plug_nlp.hpp"
#include "screwflow/model/balances.hpp"
#include "screwflow/model/closed_form.hpp"
#include "screwflow/model/pressure_field.hpp"
#include "screwflow/model/solve.hpp"

using namespace screwflow;

namespace {

constexpr double kDeg = 180.0 / kPi;

CaseSpec make_case(double pitch_ratio, Closure closure, double mub, double mus, double muw,
                   double shaft_ratio = 13.0 / 38.0) {
  CaseSpec c;
  c.name = "t";
  c.source = "test";
  c.geometry = Geometry{0.019, 0.019 * shaft_ratio, 0.038 * pitch_ratio, 0, 0};
  c.material.solid_fraction = 0.6;
  c.material.particle_density_kg_m3 = 2500;
  c.friction = {mub, mus, muw};
  c.operation.speed_rad_s = 2.0;
  c.model.closure = closure;
  return c;
}

// The checks every converged corrected-form solution must pass.
void check_solution(const CaseSpec& c, const SolveResult& r) {
  const auto& g = c.geometry;
  REQUIRE(r.status == Status::converged);
  CHECK(std::abs(r.residuals.fz) < 1e-8);
  CHECK(std::abs(r.residuals.exact) < 1e-8);
  CHECK(r.phi_b_rad > 0);
  CHECK(r.phi_b_rad <= 0.5 * kPi - g.barrel_helix_angle_rad() + 1e-12);
  CHECK(r.phi_b_rad <= phi_upper_bound_rad(g, c.friction) + 1e-9);
  CHECK(mean_barrel_pressure(g, r.profiles) == Approx(1.0).epsilon(1e-9));
  for (const auto* v :
       {&r.profiles.barrel, &r.profiles.shaft, &r.profiles.leading, &r.profiles.trailing})
    for (double x : *v) CHECK(x >= 0.0);
  const SideSignMargins s =
      side_sign_margins(g, side_resultants(g, c.friction, r.phi_b_rad, r.moments));
  const double scale = g.barrel_radius_m * g.pitch_m * g.pitch_m;
  CHECK(s.satisfied(1e-9 * scale));
}

}  // namespace

TEST_CASE("LeastSquaresSatisfiesFzTheExactRelationAndTheSideConditions", "[model][closures]") {
  // (p/d, mu_s = mu_w) pairs where the closure conveys (with more flight friction it predicts
  // sticking).
  const std::initializer_list<std::pair<double, double>> cases = {
      {0.25, 0.1}, {1.0, 0.1}, {1.0, 0.5}, {2.0, 0.3}, {4.0, 0.3}, {6.0, 0.1}};
  for (auto [x, mu] : cases) {
    for (ModelSolver solver : {ModelSolver::qp, ModelSolver::ipopt}) {
      CaseSpec c = make_case(x, Closure::least_squares, 0.5, mu, mu);
      c.model.solver = solver;
      const SolveResult r = solve(c);
      check_solution(c, r);
      CHECK(r.solver.iterations > 0);
      CHECK_THAT(r.solver.message, Catch::Contains(solver == ModelSolver::qp ? "Goldfarb-Idnani"
                                                                             : "Solve_Succeeded"));
    }
  }
}

TEST_CASE("LeastSquaresOnTheDocumentedCaseLiesBetweenIsotropicAndTheBound", "[model][closures]") {
  // PHYSICS.md: mu_b = 0.5, mu_s = mu_w = 0.3, p/d = 2 (cases/friction_isotropic.toml): isotropic
  // near 22, least squares 35.0340 (N = 41, both solvers), the feasible set [0, 41.0089] degrees
  // (the closed-form upper bound 41.0089).
  for (ModelSolver solver : {ModelSolver::qp, ModelSolver::ipopt}) {
    CaseSpec c = make_case(2.0, Closure::least_squares, 0.5, 0.3, 0.3);
    c.model.solver = solver;
    const SolveResult r = solve(c);
    check_solution(c, r);
    CHECK(r.phi_b_rad * kDeg == Approx(35.0340).margin(1e-4));
    CHECK(phi_upper_bound_rad(c.geometry, c.friction) * kDeg == Approx(41.0089).margin(1e-4));
    c.model.closure = Closure::bounds;
    const SolveResult b = solve(c);
    check_solution(c, b);
    REQUIRE(b.bounds);
    CHECK(b.bounds->phi_b_min_rad == 0.0);
    CHECK(b.bounds->phi_b_max_rad * kDeg == Approx(41.0089).margin(1e-4));
  }
}

TEST_CASE("LeastSquaresRecoversAFeasiblePriorExactly", "[model][closures]") {
  // The isotropic field with a uniform push is feasible at its closed-form angle; as the prior it
  // is at zero distance from itself, so least squares must return that field and that angle.
  CaseSpec c = make_case(2.0, Closure::isotropic, 0.5, 0.3, 0.3);
  c.model.push = PushShape::uniform;
  const SolveResult iso = solve(c);
  REQUIRE(iso.status == Status::converged);
  REQUIRE(side_sign_margins(c.geometry,
                            side_resultants(c.geometry, c.friction, iso.phi_b_rad, iso.moments))
              .satisfied());
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("screwflow_prior_isotropic_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  {
    std::ofstream out(path);
    out << "surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples\n";
    const auto& p = iso.profiles;
    for (std::size_t i = 0; i < p.zeta_m.size(); ++i) {
      out << "barrel," << p.zeta_m[i] << "," << 2000 * p.barrel[i] << ",1,0,10\n";
      out << "shaft," << p.zeta_m[i] << "," << 2000 * p.shaft[i] << ",1,0,10\n";
    }
    for (std::size_t i = 0; i < p.r_m.size(); ++i) {
      out.precision(17);
      out << "leading," << p.r_m[i] << "," << 2000 * p.leading[i] << ",1,0,10\n";
      out << "trailing," << p.r_m[i] << "," << 2000 * p.trailing[i] << ",1,0,10\n";
    }
  }
  c.model.closure = Closure::least_squares;
  c.model.prior_path = path;
  const SolveResult ls = solve(c);
  check_solution(c, ls);
  CHECK(ls.phi_b_rad == Approx(iso.phi_b_rad).margin(1e-7));
  CHECK(ls.moments.ptw0 == Approx(iso.moments.ptw0).epsilon(1e-6));
  std::remove(path.c_str());
}

TEST_CASE("LeastSquaresConvergesInTheNumberOfNodes", "[model][closures]") {
  CaseSpec c = make_case(2.0, Closure::least_squares, 0.5, 0.3, 0.3);
  std::vector<double> phi;
  for (int n : {11, 21, 41, 81}) {
    c.model.nodes = n;
    const SolveResult r = solve(c);
    REQUIRE(r.status == Status::converged);
    phi.push_back(r.phi_b_rad);
  }
  const double d1 = std::abs(phi[1] - phi[0]), d2 = std::abs(phi[2] - phi[1]),
               d3 = std::abs(phi[3] - phi[2]);
  CHECK(d2 < 0.6 * d1);
  CHECK(d3 < 0.6 * d2);
  CHECK(d3 * kDeg < 0.01);
}

TEST_CASE("BoundsReachTheClosedFormUpperBoundAndContainTheOtherClosures", "[model][closures]") {
  for (double x : {0.25, 1.0, 2.0, 4.0, 6.0})
    for (double muw : {0.1, 0.3, 0.8}) {
      const CaseSpec c = make_case(x, Closure::bounds, 0.5, 0.3, muw);
      const double ub = phi_upper_bound_rad(c.geometry, c.friction);
      const SolveResult r = solve(c);
      if (ub == 0) {
        CHECK(r.status == Status::stick);
        continue;
      }
      check_solution(c, r);
      REQUIRE(r.bounds);
      CHECK(r.bounds->phi_b_max_rad * kDeg == Approx(ub * kDeg).margin(0.01));
      CHECK(r.bounds->phi_b_max_rad <= ub + 1e-9);
      CHECK(r.bounds->phi_b_min_rad >= 0.0);
      CHECK(r.bounds->discharge_min_m3_s <= r.bounds->discharge_max_m3_s);
      CaseSpec ls = c;
      ls.model.closure = Closure::least_squares;
      const SolveResult rl = solve(ls);
      REQUIRE(rl.usable());
      if (rl.status == Status::stick) {
        CHECK(r.bounds->phi_b_min_rad == 0.0);  // least squares chose the lower end
      } else {
        CHECK(rl.phi_b_rad >= r.bounds->phi_b_min_rad - 1e-7);
        CHECK(rl.phi_b_rad <= r.bounds->phi_b_max_rad + 1e-7);
      }
    }
}

TEST_CASE("EveryClosureReachesTheFrictionlessLimit", "[model][closures]") {
  // Screw friction 1e-11: each closure's phi_b within 1e-9 rad of pi/2 - alpha_b.
  for (double x : {0.5, 2.0, 5.0})
    for (Closure cl : {Closure::isotropic, Closure::darnell_mol, Closure::lateral_stress,
                       Closure::least_squares, Closure::bounds, Closure::paper}) {
      const CaseSpec c = make_case(x, cl, 0.5, 1e-11, 1e-11);
      const SolveResult r = solve(c);
      INFO(to_string(cl) << " p/d = " << x << ": " << r.message);
      // Only the printed balances may have no solution.
      if (cl == Closure::paper)
        CHECK((r.status == Status::converged || r.status == Status::infeasible));
      else
        CHECK(r.status == Status::converged);
      CHECK(r.phi_b_rad == Approx(0.5 * kPi - c.geometry.barrel_helix_angle_rad()).margin(1e-9));
    }
}

TEST_CASE("LeastSquaresStickIsTheGlobalMinimumOverPhi", "[model][closures]") {
  // p/d = 0.25, mu_s = 0.3, mu_w = 0.5: feasible fields exist up to phi_UB = 74 degrees, but the
  // one closest to the uniform prior has phi_b = 0. Checked by brute force over fixed phi.
  const CaseSpec c = make_case(0.25, Closure::least_squares, 0.5, 0.3, 0.5);
  const SolveResult r = solve(c);
  CHECK(r.status == Status::stick);
  CHECK(r.discharge.bulk_m3_s == 0.0);
  CHECK_THAT(r.message, Catch::Contains("predicts sticking"));
  // The least-squares value at fixed phi (a convex QP) is smallest at phi = 0 on a grid of phi.
  const double ub = phi_upper_bound_rad(c.geometry, c.friction);
  const PressureProfiles prior = uniform_profiles(c.geometry, 41, 1.0);
  model::IpoptSolver solver;
  std::vector<double> value;
  for (int i = 0; i < 10; ++i) {
    const double phi = 0.9 * ub * i / 9;
    model::PlugNlp nlp(c.geometry, c.friction, 41, model::PlugObjective::least_squares, prior, phi);
    nlp.x_lower[0] = nlp.x_upper[0] = phi;
    const model::NlpSolution s = solver.solve(nlp);
    REQUIRE(s.status == model::NlpStatus::solved);
    value.push_back(s.objective);
  }
  for (std::size_t i = 1; i < value.size(); ++i) CHECK(value[i] > value[0]);
}

TEST_CASE("LeastSquaresFindsTheInteriorMinimumWhenPhiZeroIsOnlyLocal", "[model][closures]") {
  // p/d = 6, mu_b = mu_s = 0.8, mu_w = 0.1: V(phi) has a local minimum at phi = 0 and a lower one
  // near 20 degrees (found by a scan of fixed-phi solves); a single Ipopt start ends at phi = 0.
  const CaseSpec c = make_case(6.0, Closure::least_squares, 0.8, 0.8, 0.1);
  const SolveResult r = solve(c);
  check_solution(c, r);
  const PressureProfiles prior = uniform_profiles(c.geometry, 41, 1.0);
  model::IpoptSolver solver;
  auto value_at = [&](double phi) {
    model::PlugNlp nlp(c.geometry, c.friction, 41, model::PlugObjective::least_squares, prior, phi);
    nlp.x_lower[0] = nlp.x_upper[0] = phi;
    const model::NlpSolution s = solver.solve(nlp);
    REQUIRE(s.status == model::NlpStatus::solved);
    return s.objective;
  };
  const double v = value_at(r.phi_b_rad);
  CHECK(v < value_at(0.0));
  for (double d : {-0.01, 0.01}) CHECK(v <= value_at(r.phi_b_rad + d) + 1e-9);
}

TEST_CASE("SelfLockingFlightsAndNoBarrelFrictionAreReportedAsStick", "[model][closures]") {
  // p/d = 6, mu_w = 0.8: mu_w h > r_b, the flights self-lock at every radius.
  for (Closure cl : {Closure::isotropic, Closure::darnell_mol, Closure::least_squares,
                     Closure::bounds, Closure::paper}) {
    const CaseSpec c = make_case(6.0, cl, 0.5, 0.3, 0.8);
    const SolveResult r = solve(c);
    INFO(to_string(cl) << ": " << r.message);
    CHECK(r.status == Status::stick);
    CHECK(r.phi_b_rad == 0.0);
    CHECK(r.discharge.bulk_m3_s == 0.0);
    // The co-rotating plug rubs the barrel: T = 2 pi mu_b r_b^2 p per unit mean barrel pressure.
    const double rb = c.geometry.barrel_radius_m;
    CHECK(r.torque_per_pressure_m3 == Approx(2 * kPi * 0.5 * rb * rb * c.geometry.pitch_m));
  }
  for (Closure cl : {Closure::least_squares, Closure::bounds, Closure::paper}) {
    const SolveResult r = solve(make_case(1.0, cl, 0.0, 0.3, 0.3));
    CHECK(r.status == Status::stick);
    CHECK(r.discharge.bulk_m3_s == 0.0);
  }
}

TEST_CASE("PaperClosureHoldsFzAndTzButReportsTheNonzeroPrintedResidual", "[model][closures]") {
  const CaseSpec c = make_case(2.0, Closure::paper, 0.5, 0.3, 0.3);
  const SolveResult r = solve(c);
  CHECK(r.status == Status::infeasible);
  CHECK_THAT(r.message, Catch::Contains("no non-negative solution"));
  CHECK(std::abs(r.residuals.fz) < 1e-8);
  CHECK(std::abs(r.residuals.tz) < 1e-8);
  CHECK(std::abs(r.residuals.exact) < 1e-8);
  const double scale =
      c.friction.barrel * std::pow(c.geometry.barrel_radius_m, 2) * c.geometry.pitch_m;
  CHECK(std::hypot(r.residuals.tr, r.residuals.tt) > 1e-3 * scale);
  CHECK(r.phi_b_rad > 0);
  CHECK(r.phi_b_rad <= 0.5 * kPi - c.geometry.barrel_helix_angle_rad());
}

TEST_CASE("TorqueFromTheBarrelEqualsTheScrewTorqueAndPowerIsOmegaTimesIt", "[model][closures]") {
  CaseSpec c = make_case(2.0, Closure::least_squares, 0.5, 0.3, 0.3);
  c.operation.barrel_pressure_pa = 2000.0;
  const SolveResult r = solve(c);
  REQUIRE(r.status == Status::converged);
  const auto& g = c.geometry;
  const auto& m = r.moments;
  const double rs = g.shaft_radius_m, h = g.lead_m(), cos_as = rs / std::hypot(rs, h);
  // The screw's torque on the plug about e_z per unit dtheta: shaft friction, flight push, flight
  // friction (the (Tz) terms other than the barrel's).
  const double screw = c.friction.shaft * rs * rs * cos_as * m.ps0 + h * (m.ptw1 - m.plw1) +
                       c.friction.flight * (m.plw2 + m.ptw2);
  CHECK(r.torque_per_pressure_m3 == Approx(2 * kPi * screw).epsilon(1e-7));
  CHECK(r.power_per_pressure_m3_s == Approx(c.operation.speed_rad_s * r.torque_per_pressure_m3));
  REQUIRE(r.torque_n_m);
  CHECK(*r.torque_n_m == Approx(2000.0 * r.torque_per_pressure_m3));
}

TEST_CASE("SolvesFromTwoThreadsGiveTheSerialResults", "[model][closures]") {
  // QP: no shared state at all. Ipopt: each thread has its own Ipopt application; the MUMPS calls
  // are serialised inside the adapter.
  std::vector<CaseSpec> cases;
  for (ModelSolver solver : {ModelSolver::qp, ModelSolver::ipopt})
    for (Closure cl : {Closure::least_squares, Closure::bounds})
      for (double x : {0.5, 1.0, 2.0, 3.0}) {
        cases.push_back(make_case(x, cl, 0.5, 0.2, 0.2));
        cases.back().model.solver = solver;
      }
  std::vector<double> serial, parallel(cases.size());
  for (const auto& c : cases) serial.push_back(solve(c).phi_b_rad);
  auto work = [&](std::size_t first) {
    for (std::size_t i = first; i < cases.size(); i += 2) parallel[i] = solve(cases[i]).phi_b_rad;
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (std::size_t i = 0; i < cases.size(); ++i) CHECK(parallel[i] == serial[i]);
}

TEST_CASE("solve_for_capacity returns the case its result was solved for", "[model][capacity]") {
  const CaseSpec c = make_case(2.0, Closure::least_squares, 0.5, 0.3, 0.3);
  const SolveResult at_case = solve(c);
  REQUIRE(at_case.status == Status::converged);
  const double q0 = at_case.discharge.mass_kg_s;
  REQUIRE(q0 > 0);
  // Met: the discharge is linear in omega (no closure's phi_b depends on it).
  const CapacitySolve met = solve_for_capacity(c, 3 * q0, false);
  CHECK(met.met);
  CHECK(met.spec.operation.speed_rad_s == Approx(3 * c.operation.speed_rad_s).epsilon(1e-9));
  CHECK(met.result.discharge.mass_kg_s == Approx(3 * q0).epsilon(1e-9));
  // Not met (no speed is a number): the speed in the message and in spec is the one that gave
  // the result's discharge.
  const CapacitySolve huge = solve_for_capacity(c, 1e308, false);
  CHECK_FALSE(huge.met);
  CHECK_THAT(huge.message, Catch::Contains("beyond the range of numbers"));
  const SolveResult again = solve(huge.spec);
  CHECK(again.discharge.mass_kg_s == Approx(huge.result.discharge.mass_kg_s).epsilon(1e-12));
  CHECK_THAT(huge.message, Catch::Contains(fmt::format(
                               "at {:.6g} rpm", huge.spec.operation.speed_rad_s * 60 / (2 * kPi))));
}
