// The least-squares closure: the feasible pressure field closest (area-weighted L2) to a prior
// shape.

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
  const NlpSolution s = thread_ipopt_solver().solve(nlp);
  r.solver.message = describe(s);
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
}

}  // namespace screwflow::model
