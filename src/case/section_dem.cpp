// [dem]: parameters of the reference DEM. Keys documented in cases/README.md.

#include <cmath>
#include <limits>

#include "sections.hpp"

namespace screwflow::detail {

void read_dem_section(Section& s, DemOptions& d) {
  d.particle_diameter_m = s.number_or("particle_diameter", d.particle_diameter_m);
  s.require_positive("particle_diameter", d.particle_diameter_m);
  if (auto dist = s.opt_pairs("size_distribution")) {
    if (dist->empty())
      s.fail("size_distribution", "[]", "must have at least one [diameter / d_p, fraction] pair");
    double total = 0;
    for (const auto& [dia, frac] : *dist) {
      // A ratio of 1e300 (or 1e-300) made the fill's particle count 0 (or inf) and was blamed on
      // dem.solid_fraction_target (or dem.particle_diameter).
      if (!(dia >= 0.1 && dia <= 10) || !(frac >= 0 && frac <= 1))
        s.fail("size_distribution", "[" + format_number(dia) + ", " + format_number(frac) + "]",
               "needs diameter ratios (diameter / particle_diameter) in [0.1, 10] and number "
               "fractions in [0, 1]");
      total += frac;
    }
    if (std::abs(total - 1.0) > 1e-6)
      s.fail("size_distribution", "(fractions sum to " + format_number(total) + ")",
             "number fractions must sum to 1");
    d.size_distribution = *dist;
  }
  d.normal_stiffness_n_m = s.opt_number("normal_stiffness");
  d.normal_stiffness_mg_over_d = s.opt_number("normal_stiffness_mg_over_d");
  if (d.normal_stiffness_n_m && d.normal_stiffness_mg_over_d)
    s.fail("normal_stiffness_mg_over_d", format_number(*d.normal_stiffness_mg_over_d),
           "contradicts dem.normal_stiffness: give one of them");
  if (!d.normal_stiffness_n_m && !d.normal_stiffness_mg_over_d) d.normal_stiffness_mg_over_d = 1e6;
  if (d.normal_stiffness_n_m) s.require_positive("normal_stiffness", *d.normal_stiffness_n_m);
  if (d.normal_stiffness_mg_over_d)
    s.require_positive("normal_stiffness_mg_over_d", *d.normal_stiffness_mg_over_d);
  d.tangential_stiffness_ratio =
      s.number_or("tangential_stiffness_ratio", d.tangential_stiffness_ratio);
  // The time step is set by the normal contact; a tangential spring or dashpot stiffer than the
  // normal one (1e308 was accepted) makes the integration unstable.
  s.require_range("tangential_stiffness_ratio", d.tangential_stiffness_ratio, 0.0, 1.0, false,
                  false);
  d.normal_damping_n_s_m = s.opt_number("normal_damping");
  d.restitution = s.opt_number("restitution");
  if (d.normal_damping_n_s_m && d.restitution)
    s.fail("restitution", format_number(*d.restitution),
           "contradicts dem.normal_damping: give one of them");
  if (d.normal_damping_n_s_m) s.require_non_negative("normal_damping", *d.normal_damping_n_s_m);
  if (d.restitution) s.require_range("restitution", *d.restitution, 0.0, 1.0, true, false);
  d.tangential_damping_ratio = s.number_or("tangential_damping_ratio", d.tangential_damping_ratio);
  s.require_range("tangential_damping_ratio", d.tangential_damping_ratio, 0.0, 1.0, false, false);
  d.particle_friction = s.number_or("particle_friction", d.particle_friction);
  s.require_non_negative("particle_friction", d.particle_friction);
  d.time_step_s = s.opt_number("time_step");
  if (d.time_step_s) s.require_positive("time_step", *d.time_step_s);
  if (s.has("time_step_fraction") && d.time_step_s)
    s.fail("time_step_fraction", format_number(s.number("time_step_fraction")),
           "contradicts dem.time_step: give one of them");
  d.time_step_fraction = s.number_or("time_step_fraction", d.time_step_fraction);
  s.require_range("time_step_fraction", d.time_step_fraction, 0.0, 0.5, true, false);
  d.solid_fraction_target = s.number_or("solid_fraction_target", d.solid_fraction_target);
  s.require_range("solid_fraction_target", d.solid_fraction_target, 0.0, 0.74, true, true);
  d.gravity = s.boolean_or("gravity", d.gravity);
  d.gravity_m_s2 = s.number_or("gravity_acceleration", d.gravity_m_s2);
  s.require_non_negative("gravity_acceleration", d.gravity_m_s2);
  auto whole = [&](const char* key, int& out, long long lo, long long hi) {
    const long long v = s.integer_or(key, out);
    if (v < lo || v > hi)
      s.fail(key, std::to_string(v),
             "must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    out = static_cast<int>(v);
  };
  // Turns need not be whole: the fields are measured in the screw's frame, so an average over a
  // fraction of a turn is still an average (with gravity on it sees only part of the screw angles).
  d.turns_startup = s.number_or("turns_startup", d.turns_startup);
  s.require_range("turns_startup", d.turns_startup, 0.0, 1000.0, false, false);
  d.turns_average = s.number_or("turns_average", d.turns_average);
  s.require_range("turns_average", d.turns_average, 0.0, 1000.0, true, false);
  whole("radial_bins", d.radial_bins, 1, 10000);
  whole("azimuthal_bins", d.azimuthal_bins, 1, 10000);
  whole("threads", d.threads, 0, 1024);
  const long long seed = s.integer_or("seed", static_cast<long long>(d.seed));
  if (seed < 0) s.fail("seed", std::to_string(seed), "must be >= 0");
  d.seed = static_cast<unsigned long long>(seed);
}

}  // namespace screwflow::detail
