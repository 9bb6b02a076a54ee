// The bounds closure: the smallest and largest phi_b over every non-negative piecewise-linear field
// that satisfies (Fz), the exact relation, the normalisation and the side-face sign conditions.

#include <cmath>

#include <fmt/format.h>

#include "model/closure_common.hpp"
#include "model/closures.hpp"

namespace screwflow::model {

void solve_bounds(const CaseSpec& c, SolveResult& r) {
  const double phi_ub = phi_upper_bound_rad(c.geometry, c.friction);
  const double omega = c.operation.speed_rad_s;
  PhiBounds b;
  if (auto why = stick_reason(c, phi_ub)) {
    r.bounds = b;
    return set_stick(r, *why);
  }
  const PressureProfiles prior =
      graded_uniform_prior(c.geometry, c.model.nodes, bound_radius_m(c.geometry, c.friction));
  const double phi0 = start_phi(c, phi_ub);
  // A 1e-9 weight of the L2 distance to the uniform field makes the pressure unique (the problem is
  // otherwise a degenerate LP in the pressures, on which Ipopt can stall); its effect on phi_b is
  // far below the solver tolerance.
  constexpr double kRegularisation = 1e-9;
  const PlugNlp lo(c.geometry, c.friction, c.model.nodes, PlugObjective::min_phi, prior, phi0,
                   kRegularisation);
  const PlugNlp hi(c.geometry, c.friction, c.model.nodes, PlugObjective::max_phi, prior, phi0,
                   kRegularisation);
  const NlpSolution smin = thread_ipopt_solver().solve(lo);
  const NlpSolution smax = thread_ipopt_solver().solve(hi);
  r.solver.message = "max: " + describe(smax) + "; min: " + describe(smin);
  auto ok = [](const NlpSolution& s) {
    return s.status == NlpStatus::solved || s.status == NlpStatus::acceptable;
  };
  if (smax.status == NlpStatus::infeasible) {
    r.bounds = b;
    return set_stick(r, "no non-negative pressure field satisfies the balances (stick)");
  }
  if (!ok(smax) || !ok(smin)) {
    r.status = Status::failed;
    r.message = "bounds: " + r.solver.message;
    return;
  }
  fill_from_solution(c, lo, smin, BalanceForm::corrected, r);
  b.phi_b_min_rad = r.phi_b_rad < kStickPhiRad ? 0.0 : r.phi_b_rad;
  fill_from_solution(c, hi, smax, BalanceForm::corrected, r);  // the result is the upper end
  b.phi_b_max_rad = r.phi_b_rad;
  auto q = [&](double phi) {
    const PlugKinematics k = plug_kinematics(c.geometry, omega, phi);
    return discharge(c.geometry, c.material.solid_fraction, c.material.particle_density_kg_m3,
                     omega, k.axial_velocity_m_s)
        .bulk_m3_s;
  };
  b.discharge_min_m3_s = q(b.phi_b_min_rad);
  b.discharge_max_m3_s = q(b.phi_b_max_rad);
  r.bounds = b;
  if (b.phi_b_max_rad < kStickPhiRad)
    return set_stick(r, "the feasible set has phi_b = 0 only (stick)");
  r.status = Status::converged;
  constexpr double deg = 180.0 / kPi;
  r.message = fmt::format(
      "feasible phi_b in [{:.4f}, {:.4f}] deg (N = {}); closed-form upper bound {:.4f} deg; "
      "phi_b reported is the upper end",
      b.phi_b_min_rad * deg, b.phi_b_max_rad * deg, c.model.nodes, phi_ub * deg);
}

}  // namespace screwflow::model
