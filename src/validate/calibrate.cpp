// The calibrated closure: the lateral-stress ratio K_w fitted to DEM wall pressures with NLopt.

#include <cmath>
#include <stdexcept>

#include <nlopt.hpp>

#include "screwflow/closed_form.hpp"
#include "screwflow/validate.hpp"

namespace screwflow {

namespace {

struct FitData {
  const std::vector<CaseSpec>* cases;
  const std::vector<PressureMoments>* measured;
  int evaluations = 0;
};

// Mean flight pressures (leading, trailing) of the lateral-stress closure at its own plug angle,
// mean barrel pressure 1.
std::pair<double, double> model_flight_means(const CaseSpec& c, double kw) {
  const Geometry& g = c.geometry;
  const ClosedForm cf = isotropic_coefficients(g, c.friction, c.model.push, kw);
  const double phi = cf.self_locking ? 0.0 : solve_closed_form(cf.k, cf.m).value_or(0.0);
  const PressureMoments m = isotropic_moments(g, c.friction, c.model.push, kw, phi);
  const double H = g.barrel_radius_m - g.shaft_radius_m;
  return {m.plw0 / H, m.ptw0 / H};
}

double misfit(const std::vector<double>& x, std::vector<double>& grad, void* data) {
  auto* d = static_cast<FitData*>(data);
  ++d->evaluations;
  if (!grad.empty()) throw std::logic_error("calibrate: derivative-free algorithm expected");
  const double kw = std::exp(x[0]);
  double sum = 0;
  for (std::size_t i = 0; i < d->cases->size(); ++i) {
    const CaseSpec& c = (*d->cases)[i];
    const PressureMoments& m = (*d->measured)[i];
    const double H = c.geometry.barrel_radius_m - c.geometry.shaft_radius_m;
    const auto [lw, tw] = model_flight_means(c, kw);
    sum += std::pow(lw - m.plw0 / H, 2) + std::pow(tw - m.ptw0 / H, 2);
  }
  return sum;
}

}  // namespace

CalibrationResult calibrate_lateral_stress(const std::vector<CaseSpec>& cases,
                                           const std::vector<PressureMoments>& measured) {
  if (cases.empty() || cases.size() != measured.size())
    throw std::invalid_argument("calibrate_lateral_stress: need one measurement per case");
  FitData data{&cases, &measured};
  // A global pass over log K_w (DIRECT-L) and a local polish (BOBYQA): the misfit is smooth but
  // may have a stick kink.
  const double lo = std::log(0.05), hi = std::log(20.0);
  nlopt::opt global(nlopt::GN_DIRECT_L, 1);
  global.set_lower_bounds(lo);
  global.set_upper_bounds(hi);
  global.set_min_objective(misfit, &data);
  global.set_maxeval(200);
  global.set_xtol_abs(1e-4);
  std::vector<double> x{0.0};
  double f = 0;
  try {
    global.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
  }
  nlopt::opt local(nlopt::LN_BOBYQA, 1);
  local.set_lower_bounds(lo);
  local.set_upper_bounds(hi);
  local.set_min_objective(misfit, &data);
  local.set_xtol_rel(1e-10);
  local.set_maxeval(200);
  try {
    local.optimize(x, f);
  } catch (const nlopt::roundoff_limited&) {
  }
  CalibrationResult r;
  r.lateral_stress_ratio = std::exp(x[0]);
  r.misfit = std::sqrt(f / (2.0 * static_cast<double>(cases.size())));
  r.evaluations = data.evaluations;
  return r;
}

}  // namespace screwflow
