#include <cmath>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"

namespace screwflow {

// Rules across sections, checked after parsing (and by library users who build a CaseSpec in code).
void validate_case(const CaseSpec& c) {
  const auto& g = c.geometry;
  const auto bad = [&](const char* key, double v, const std::string& rule) {
    throw InputError(c.source.empty() ? "(case)" : c.source, key, fmt::format("{}", v), rule);
  };
  const auto finite = [&](const char* key, double v) {
    if (!std::isfinite(v)) bad(key, v, "must be a finite number");
  };
  finite("geometry.barrel_diameter", 2 * g.barrel_radius_m);
  finite("geometry.shaft_diameter", 2 * g.shaft_radius_m);
  finite("geometry.pitch", g.pitch_m);
  if (!(g.barrel_radius_m > 0))
    bad("geometry.barrel_diameter", 2 * g.barrel_radius_m, "must be > 0");
  if (!(g.shaft_radius_m >= 0))
    bad("geometry.shaft_diameter", 2 * g.shaft_radius_m, "must be >= 0");
  if (!(g.shaft_radius_m < g.barrel_radius_m))
    bad("geometry.shaft_diameter", 2 * g.shaft_radius_m,
        "must be smaller than geometry.barrel_diameter");
  if (!(g.pitch_m > 0)) bad("geometry.pitch", g.pitch_m, "must be > 0");
  const auto& m = c.material;
  if (!(m.solid_fraction > 0 && m.solid_fraction <= 1))
    bad("material.solid_fraction", m.solid_fraction, "must be in (0, 1]");
  if (!(m.particle_density_kg_m3 > 0) || !std::isfinite(m.particle_density_kg_m3))
    bad("material.particle_density", m.particle_density_kg_m3, "must be a finite number > 0");
  const auto& f = c.friction;
  for (auto [key, v] :
       {std::pair{"friction.barrel", f.barrel}, std::pair{"friction.shaft", f.shaft},
        std::pair{"friction.flight", f.flight}})
    if (!(v >= 0) || !std::isfinite(v)) bad(key, v, "must be a finite number >= 0");
  if (f.barrel == 0 && f.shaft == 0 && f.flight == 0)
    throw InputError(c.source.empty() ? "(case)" : c.source, "friction", "all 0",
                     "at least one friction coefficient must be > 0 (with no friction at all "
                     "phi_b is undetermined)");
  if (!(c.operation.speed_rad_s > 0) || !std::isfinite(c.operation.speed_rad_s))
    bad("operation.speed_rad_s", c.operation.speed_rad_s, "must be a finite number > 0");
  // Finite sizes whose products are not: a barrel of 1e308 m has an infinite pitch volume
  // pi r_b^2 p (m^3) and barrel speed omega r_b (m/s), which solve reported as a failed computation
  // and the DEM as "-nan particles".
  {
    const double rb = g.barrel_radius_m;
    const bool barrel = 2 * rb >= g.pitch_m;
    if (!std::isfinite(kPi * rb * rb * g.pitch_m) || !std::isfinite(c.operation.speed_rad_s * rb))
      bad(barrel ? "geometry.barrel_diameter" : "geometry.pitch", barrel ? 2 * rb : g.pitch_m,
          "gives an infinite pitch volume pi r_b^2 p or barrel speed omega r_b: must give "
          "finite ones");
    // And their products: the mass discharge omega r_b pi r_b^2 nu rho_p (in t/h, x 3.6) and the
    // power per unit pressure omega 2 pi r_b^3 p of the results; finite factors can overflow here.
    const double flow = c.operation.speed_rad_s * rb * kPi * rb * rb * m.solid_fraction *
                        m.particle_density_kg_m3 * 3.6;
    const double power = c.operation.speed_rad_s * 2 * kPi * rb * rb * rb * g.pitch_m;
    if (!std::isfinite(flow) || !std::isfinite(power))
      bad("operation.speed_rad_s", c.operation.speed_rad_s,
          "with the case's geometry.barrel_diameter and pitch gives an infinite discharge or "
          "drive power scale: must give finite ones");
  }
  const auto& o = c.operation;
  if (o.inlet_head_m && !(*o.inlet_head_m > 0 && std::isfinite(*o.inlet_head_m)))
    bad("operation.inlet_head", *o.inlet_head_m, "must be a finite number > 0 (m)");
  // The head's pressure nu rho_p g H (g = kStandardGravity, as in solve): a finite head can give an
  // infinite pressure (1e308 m), which every result would then hold.
  if (o.inlet_head_m && !std::isfinite(m.solid_fraction * m.particle_density_kg_m3 *
                                       kStandardGravity * *o.inlet_head_m))
    bad("operation.inlet_head", *o.inlet_head_m,
        "gives an infinite barrel pressure nu rho_p g H: must give a finite one");
  if (o.barrel_pressure_pa && !(*o.barrel_pressure_pa > 0 && std::isfinite(*o.barrel_pressure_pa)))
    bad("operation.barrel_pressure", *o.barrel_pressure_pa, "must be a finite number > 0 (Pa)");
  if (o.inlet_head_m && o.barrel_pressure_pa)
    bad("operation.inlet_head", *o.inlet_head_m,
        "contradicts operation.barrel_pressure: give one pressure model, not both");
  if (o.length_m && !(*o.length_m > 0 && std::isfinite(*o.length_m)))
    bad("operation.length", *o.length_m, "must be a finite number > 0 (m)");
  if (!(o.drive_efficiency > 0 && o.drive_efficiency <= 1))
    bad("operation.drive_efficiency", o.drive_efficiency, "must be in (0, 1]");
}

// docs/sheared.md section 1: the sheared model's (r, zeta) rectangle has the shaft for its inner
// wall, and the barrel's friction is the flow's only drive.
void validate_sheared_channel(const CaseSpec& c) {
  const std::string file = c.source.empty() ? "(case)" : c.source;
  if (!(c.geometry.shaft_radius_m > 0))
    throw InputError(
        file, "geometry.shaft_diameter", fmt::format("{}", 2 * c.geometry.shaft_radius_m),
        "model.kinematics = \"sheared\" solves the channel between the shaft and the "
        "barrel: needs shaft_diameter > 0 (a shaftless screw runs with the rigid plug or "
        "the DEM)");
  if (!(c.friction.barrel > 0))
    throw InputError(file, "friction.barrel", fmt::format("{}", c.friction.barrel),
                     "model.kinematics = \"sheared\" needs barrel friction > 0: the barrel's "
                     "friction is what drives the flow (a frictionless barrel conveys nothing)");
}

void check_dem_step_counts(const CaseSpec& c, double dt, double contact_time_s) {
  const bool given = c.dem.time_step_s.has_value();
  const std::string key = given ? "dem.time_step" : "dem.time_step_fraction";
  const std::string value =
      fmt::format("{}", given ? *c.dem.time_step_s : c.dem.time_step_fraction);
  // What the time step is made of, for the message.
  const std::string step =
      given ? fmt::format("a time step of {:.4g} s against a contact time of {:.4g} s", dt,
                          contact_time_s)
            : fmt::format(
                  "times the contact time {:.4g} s (of dem.normal_stiffness and the "
                  "particle mass) gives a time step of {:.4g} s",
                  contact_time_s, dt);
  const std::string file = c.source.empty() ? "(case)" : c.source;
  const double omega = c.operation.speed_rad_s;
  const double per_turn = 2 * kPi / (omega * dt);
  if (!(per_turn <= kMaxDemStepsPerTurn))
    throw InputError(
        file, key, value,
        fmt::format("{}, and at operation.speed = {:.4g} rad/s ({:.4g} rpm) that is {:.3g} steps "
                    "a screw turn; at most {:.0e} are allowed",
                    step, omega, omega * 60 / (2 * kPi), per_turn, kMaxDemStepsPerTurn));
  const double per_contact = contact_time_s / dt;
  if (!(per_contact <= kMaxDemStepsPerContact))
    throw InputError(file, key, value,
                     fmt::format("{}: {:.3g} steps a contact time, at most {:.0e} are allowed",
                                 step, per_contact, kMaxDemStepsPerContact));
}

}  // namespace screwflow
