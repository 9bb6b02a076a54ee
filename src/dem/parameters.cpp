// Resolving the scaled DEM parameters of a case into SI contact parameters (see dem.hpp).

#include <cmath>
#include <cstdio>
#include <string>

#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "version.hpp"

namespace screwflow::dem {

namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Restitution of the paper's damping: gamma_n = 317 m sqrt(g / d_p) at k_n = 1e6 m g / d_p.
// With m_eff = m / 2: beta = gamma_n / (2 m_eff) = 317 sqrt(g / d_p), omega_0^2 = k_n / m_eff
// = 2e6 g / d_p, so beta / omega_0 = 317 / sqrt(2e6), independent of m, g and d_p.
double paper_restitution() {
  const double zeta = 317.0 / std::sqrt(2e6);
  return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
}

}  // namespace

ContactLaw contact_law(const ContactParameters& k, double mu) {
  ContactLaw l;
  l.kn = k.normal_stiffness_n_m;
  l.kt = k.tangential_stiffness_n_m;
  l.gn = k.normal_damping_n_s_m;
  l.gt = k.tangential_damping_n_s_m;
  l.mu = mu;
  return l;
}

ContactParameters contact_parameters(const CaseSpec& c) {
  const DemOptions& d = c.dem;
  auto fail = [&](const std::string& key, double value, const std::string& rule) {
    throw InputError(c.source, key, num(value), rule);
  };
  ContactParameters p;
  const double dp = d.particle_diameter_m;
  const double rho = c.material.particle_density_kg_m3;
  if (!(dp > 0)) fail("dem.particle_diameter", dp, "must be > 0");
  if (!(rho > 0)) fail("material.particle_density", rho, "must be > 0 for the DEM");
  p.reference_mass_kg = rho * kPi * dp * dp * dp / 6.0;
  const double m = p.reference_mass_kg;
  if (!(m > 0 && std::isfinite(m)))
    fail("dem.particle_diameter", dp,
         "gives a particle mass rho_p pi d_p^3 / 6 = " + num(m) +
             " kg (with material.particle_density): must give a finite mass > 0");
  const double m_eff = 0.5 * m;
  if (d.normal_stiffness_n_m) {
    p.normal_stiffness_n_m = *d.normal_stiffness_n_m;
  } else {
    const double k_scaled = d.normal_stiffness_mg_over_d.value_or(1e6);
    p.normal_stiffness_n_m = k_scaled * m * d.gravity_m_s2 / dp;
    if (!(d.gravity_m_s2 > 0))
      fail("dem.gravity_acceleration", d.gravity_m_s2,
           "must be > 0 when the stiffness is given as normal_stiffness_mg_over_d");
    // k_n = K m g / d_p: the factor that makes it infinite is named (g = 1e308 was blamed on the
    // damping it made infinite in turn).
    if (!std::isfinite(p.normal_stiffness_n_m) || !(p.normal_stiffness_n_m > 0)) {
      if (std::isfinite(k_scaled * m / dp) && k_scaled * m / dp > 0)
        fail("dem.gravity_acceleration", d.gravity_m_s2,
             "gives the normal stiffness k_n = K m g / d_p = " + num(p.normal_stiffness_n_m) +
                 " N/m (K = dem.normal_stiffness_mg_over_d): must give a finite k_n > 0");
      fail("dem.normal_stiffness_mg_over_d", k_scaled,
           "gives the normal stiffness k_n = K m g / d_p = " + num(p.normal_stiffness_n_m) +
               " N/m: must give a finite k_n > 0");
    }
  }
  if (!(p.normal_stiffness_n_m > 0) || !std::isfinite(p.normal_stiffness_n_m))
    fail("dem.normal_stiffness", p.normal_stiffness_n_m, "must be a finite number > 0 (N/m)");
  p.tangential_stiffness_n_m = d.tangential_stiffness_ratio * p.normal_stiffness_n_m;
  const double w0 = std::sqrt(p.normal_stiffness_n_m / m_eff);  // undamped angular frequency
  if (!std::isfinite(w0))
    fail(d.normal_stiffness_n_m ? "dem.normal_stiffness" : "dem.normal_stiffness_mg_over_d",
         d.normal_stiffness_n_m ? p.normal_stiffness_n_m
                                : d.normal_stiffness_mg_over_d.value_or(1e6),
         "gives an infinite contact frequency sqrt(k_n / m_eff) for the particle mass " + num(m) +
             " kg: must give a finite one");
  if (d.normal_damping_n_s_m) {
    p.normal_damping_n_s_m = *d.normal_damping_n_s_m;
  } else {
    const double e = d.restitution.value_or(paper_restitution());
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
  if (p.particle_friction < 0) fail("dem.particle_friction", p.particle_friction, "must be >= 0");
  if (p.barrel_friction < 0) fail("friction.barrel", p.barrel_friction, "must be >= 0");
  if (p.shaft_friction < 0) fail("friction.shaft", p.shaft_friction, "must be >= 0");
  if (p.flight_friction < 0) fail("friction.flight", p.flight_friction, "must be >= 0");
  return p;
}

namespace {
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
  }
  void d(double v) { bytes(&v, sizeof v); }
  void i(long long v) { bytes(&v, sizeof v); }
};
}  // namespace

std::uint64_t case_hash(const CaseSpec& c) {
  Fnv f;
  f.i(kCheckpointVersion);
  const Geometry& g = c.geometry;
  f.d(g.barrel_radius_m), f.d(g.shaft_radius_m), f.d(g.pitch_m), f.d(g.flight_thickness_m);
  f.d(g.clearance_m);
  f.d(c.material.particle_density_kg_m3);
  f.d(c.friction.barrel), f.d(c.friction.shaft), f.d(c.friction.flight);
  f.d(c.operation.speed_rad_s);
  const DemOptions& d = c.dem;
  f.d(d.particle_diameter_m);
  for (const auto& [a, b] : d.size_distribution) f.d(a), f.d(b);
  f.d(d.normal_stiffness_n_m.value_or(-1)), f.d(d.normal_stiffness_mg_over_d.value_or(-1));
  f.d(d.tangential_stiffness_ratio), f.d(d.normal_damping_n_s_m.value_or(-1));
  f.d(d.restitution.value_or(-1)), f.d(d.tangential_damping_ratio), f.d(d.particle_friction);
  f.d(d.time_step_s.value_or(-1)), f.d(d.time_step_fraction), f.d(d.solid_fraction_target);
  f.i(d.gravity), f.d(d.gravity_m_s2), f.d(d.turns_startup), f.d(d.turns_average);
  f.i(d.radial_bins), f.i(d.azimuthal_bins), f.i(static_cast<long long>(d.seed));
  return f.h;
}

}  // namespace screwflow::dem
