// The contact parameters of a case in SI (see ContactSet in include/screwflow/liggghts/export.hpp).
// Same formulas as issue 9's screwflow::dem::contact_parameters; replace this function by a call to
// it once that is committed, so both codes are guaranteed to mean the same thing.

#include <cmath>
#include <cstdio>
#include <string>

#include "screwflow/case_io.hpp"
#include "screwflow/liggghts/export.hpp"

namespace screwflow::liggghts {

namespace {
std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

ContactSet contact_set(const CaseSpec& c) {
  const DemOptions& d = c.dem;
  auto fail = [&](const std::string& key, double value, const std::string& rule) {
    throw InputError(c.source, key, num(value), rule);
  };
  const double dp = d.particle_diameter_m;
  const double rho = c.material.particle_density_kg_m3;
  if (!(dp > 0)) fail("dem.particle_diameter", dp, "must be > 0");
  if (!(rho > 0)) fail("material.particle_density", rho, "must be > 0 for the DEM");
  ContactSet p;
  p.reference_mass_kg = rho * kPi * dp * dp * dp / 6.0;
  const double m_eff = 0.5 * p.reference_mass_kg;
  if (d.normal_stiffness_n_m) {
    p.normal_stiffness_n_m = *d.normal_stiffness_n_m;
  } else {
    if (!(d.gravity_m_s2 > 0))
      fail("dem.gravity_acceleration", d.gravity_m_s2,
           "must be > 0 when the stiffness is given as normal_stiffness_mg_over_d");
    p.normal_stiffness_n_m =
        d.normal_stiffness_mg_over_d.value_or(1e6) * p.reference_mass_kg * d.gravity_m_s2 / dp;
  }
  if (!(p.normal_stiffness_n_m > 0))
    fail("dem.normal_stiffness", p.normal_stiffness_n_m, "must be > 0");
  p.tangential_stiffness_n_m = d.tangential_stiffness_ratio * p.normal_stiffness_n_m;
  const double w0 = std::sqrt(p.normal_stiffness_n_m / m_eff);
  if (d.normal_damping_n_s_m) {
    p.normal_damping_n_s_m = *d.normal_damping_n_s_m;
  } else {
    // The paper's gamma_n = 317 m sqrt(g / d_p) at k_n = 1e6 m g / d_p has the damping ratio
    // beta / omega_0 = 317 / sqrt(2e6) whatever m, g, d_p; its restitution is kept at any
    // stiffness.
    const double zeta = 317.0 / std::sqrt(2e6);
    const double e = d.restitution.value_or(std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta)));
    if (!(e > 0 && e <= 1)) fail("dem.restitution", e, "must be in (0, 1]");
    const double le = std::log(e);
    p.normal_damping_n_s_m =
        -2.0 * le * std::sqrt(m_eff * p.normal_stiffness_n_m) / std::sqrt(kPi * kPi + le * le);
  }
  const double beta = p.normal_damping_n_s_m / (2.0 * m_eff);
  if (!(beta < w0))
    fail("dem.normal_damping", p.normal_damping_n_s_m,
         "must be below the critical damping 2 sqrt(m_eff k_n) of a d_p pair");
  p.contact_time_s = kPi / std::sqrt(w0 * w0 - beta * beta);
  p.restitution = std::exp(-beta * p.contact_time_s);
  p.tangential_damping_n_s_m = d.tangential_damping_ratio * p.normal_damping_n_s_m;
  p.time_step_s = d.time_step_s ? *d.time_step_s : d.time_step_fraction * p.contact_time_s;
  if (!(p.time_step_s > 0)) fail("dem.time_step", p.time_step_s, "must be > 0");
  if (p.time_step_s > 0.5 * p.contact_time_s)
    fail("dem.time_step", p.time_step_s,
         "must not exceed half the contact time " + num(p.contact_time_s) + " s");
  p.particle_friction = d.particle_friction;
  p.barrel_friction = c.friction.barrel;
  p.shaft_friction = c.friction.shaft;
  p.flight_friction = c.friction.flight;
  return p;
}

}  // namespace screwflow::liggghts
