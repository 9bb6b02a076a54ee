// The least-squares closure: the feasible pressure field closest (area-weighted L2) to a prior
// shape.

#include <cmath>
#include <utility>

#include <fmt/format.h>

#include "model/closure_common.hpp"
#include "model/closures.hpp"

namespace screwflow::model {

void solve_least_squares(const CaseSpec& c, SolveResult& r) {
  const double phi_ub = phi_upper_bound_rad(c.geometry, c.friction);
  if (auto why = stick_reason(c, phi_ub)) return set_stick(r, *why);
  const PressureProfiles prior = case_prior(c);
  PlugNlp nlp(c.geometry, c.friction, c.model.nodes, PlugObjective::least_squares, prior,
              start_phi(c, phi_ub));
  if (c.model.prior_path.empty()) start_isotropic(c, nlp);
  NlpSolution s = thread_ipopt_solver().solve(nlp);
  int iterations = s.iterations;
  // The problem is convex in the pressures for fixed phi_b but not jointly: the least-squares value
  // V(phi_b) can have a local minimum at phi_b = 0 besides a lower interior one (1 case in 168 of a
  // scan against 41 fixed-phi solves). When the first solve ends at phi_b = 0 or fails, restart
  // from 0.85 and 0.5 phi_UB with the uniform start and keep the lowest objective.
  auto ok = [](const NlpSolution& t) {
    return t.status == NlpStatus::solved || t.status == NlpStatus::acceptable;
  };
  if (!ok(s) || s.x[0] < kStickPhiRad) {
    for (double frac : {0.85, 0.5}) {
      const PlugNlp alt(c.geometry, c.friction, c.model.nodes, PlugObjective::least_squares, prior,
                        frac * phi_ub);
      NlpSolution t = thread_ipopt_solver().solve(alt);
      iterations += t.iterations;
      if (ok(t) && (!ok(s) || t.objective < s.objective - 1e-9 * (1 + std::abs(s.objective))))
        s = std::move(t);
    }
  }
  r.solver.message = describe(s);
  if (iterations != s.iterations)
    r.solver.message += fmt::format(" (restarted: {} iterations in all)", iterations);
  const std::string what =
      fmt::format("least squares to a {} prior, N = {}",
                  c.model.prior_path.empty() ? "uniform" : "measured", c.model.nodes);
  switch (s.status) {
    case NlpStatus::solved:
    case NlpStatus::acceptable:
      fill_from_solution(c, nlp, s, BalanceForm::corrected, r);
      if (r.phi_b_rad < kStickPhiRad) {
        set_stick(r, fmt::format("{}: the feasible field closest to the prior has phi_b = 0: the "
                                 "closure predicts sticking (feasible phi_b reach {:.4g} deg)",
                                 what, phi_ub * 180 / kPi));
      } else {
        r.status = Status::converged;
        r.message = what + (s.status == NlpStatus::acceptable ? " (acceptable level)" : "");
      }
      break;
    case NlpStatus::infeasible:
      set_stick(r, what + ": no non-negative pressure field satisfies the balances (stick)");
      break;
    case NlpStatus::iteration_limit:
    case NlpStatus::failed:
      r.status = Status::failed;
      r.message = what + ": " + describe(s);
      break;
  }
  r.solver.iterations = iterations;
}

}  // namespace screwflow::model
