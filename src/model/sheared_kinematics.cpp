// model.kinematics = "sheared": CaseSpec -> sheared::Options, sheared::Result -> SolveResult.

#include "sheared_kinematics.hpp"

#include <algorithm>
#include <cmath>

#include "screwflow/sheared/sheared.hpp"

namespace screwflow::model {

namespace {

sheared::Options options_of(const CaseSpec& c) {
  sheared::Options o;
  o.geometry = c.geometry;
  o.speed_rad_s = c.operation.speed_rad_s;
  o.solid_fraction = c.material.solid_fraction;
  o.particle_density_kg_m3 = c.material.particle_density_kg_m3;
  // Walls: Coulomb slip limited by the particle-wall contact friction of [friction]; the bulk's
  // own yielding next to a wall gives the lower friction the DEM mobilises (docs/sheared.md 3).
  o.barrel.friction = c.friction.barrel;
  o.shaft.friction = c.friction.shaft;
  o.flight.friction = c.friction.flight;
  const BulkRheology& b = c.model.rheology;
  // model.wall_law = "layer" ("layer-rate"): mu_w = min(contact friction, f(K)) (f(E)) with the
  // curves resolved from [material] or the rheology table (empty: Coulomb at the contact friction).
  if (c.model.wall_layer_law) {
    SlipLimitCurve sheared::Wall::*var =
        c.model.wall_layer_rate ? &sheared::Wall::strain_rate : &sheared::Wall::lateral;
    o.barrel.*var = b.barrel_layer;
    o.shaft.*var = b.shaft_layer;
    o.flight.*var = b.flight_layer;
  }
  o.mu_s = b.mu_s;
  o.mu_2 = std::max(b.mu_2, b.mu_s);
  o.inertial_i0 = b.inertial_i0;
  o.particle_diameter_m = b.particle_diameter_m;
  o.nonlocal_amplitude = c.model.nonlocal_amplitude;
  if (o.nonlocal_amplitude > 0) return o;  // the nonlocal law is quasi-static (no mu_2, I_0)
  if (o.mu_2 > o.mu_s && o.particle_diameter_m > 0) {
    // The inertial number needs the pressure in Pa: the centrifugal load of the flow when asked
    // for, else the case's barrel pressure; without either the bulk is quasi-static (mu = mu_s),
    // docs/sheared.md section 4.
    if (c.model.centrifugal_pressure_scale)
      o.pressure_scale_from_flow = true;
    else if (c.operation.barrel_pressure_pa)
      o.pressure_scale_pa = *c.operation.barrel_pressure_pa;
  }
  return o;
}

// The field's wall loads: moments and profiles (sheared::wall_moments), and per wall the
// mobilised friction and mean normal stress.
void wall_loads_of(const sheared::Options& o, const sheared::Result& s, SolveResult& r) {
  r.moments = sheared::wall_moments(o, s);
  r.profiles = sheared::wall_profiles(s);
  WallLoads loads;
  loads.barrel = {s.mobilised_barrel, s.mean_pressure_barrel, s.axial_friction_barrel};
  loads.shaft = {s.mobilised_shaft, s.mean_pressure_shaft, s.axial_friction_shaft};
  loads.leading = {s.mobilised_leading, s.mean_pressure_leading, s.axial_friction_leading};
  loads.trailing = {s.mobilised_trailing, s.mean_pressure_trailing, s.axial_friction_trailing};
  r.wall_loads = loads;
  r.side_resultants = s.side_resultants;
}

}  // namespace

ShearedTotals solve_sheared(const CaseSpec& c, SolveResult& r) {
  r.kinematics_used = Kinematics::sheared;
  r.closure = c.model.closure;
  const sheared::Options o = options_of(c);
  const sheared::Result s = sheared::solve(o);
  switch (s.status) {
    case sheared::Status::converged:
      r.status = Status::converged;
      break;
    case sheared::Status::not_converged:
      r.status = Status::not_converged;
      break;
    case sheared::Status::failed:
      r.status = Status::failed;
      break;
  }
  r.message = "sheared flow, bulk from " + c.model.rheology.source + ", walls: " +
              (c.model.rheology.wall_source.empty() ? std::string("contact friction")
                                                    : c.model.rheology.wall_source) +
              ": " + s.message;
  r.phi_b_rad = std::clamp(s.phi_b_layer_rad, 0.0, kPi / 2);
  if (s.status != sheared::Status::failed) wall_loads_of(o, s, r);  // a failed solve has no field
  // The field solves its own equations: of the plug's balances only the exact relation is formed.
  r.residuals = BalanceResiduals{};
  r.residuals.formed = false;
  // (Tz) - h (Fz) per unit dtheta, in m^3 per unit mean barrel stress (the terms are scaled by r_b).
  const double rb = c.geometry.barrel_radius_m;
  r.residuals.exact = (s.barrel_power_term + s.screw_power_term) * rb * rb * rb;
  r.solver.name = "sheared";
  r.solver.iterations = s.iterations;
  r.solver.message = s.message;
  r.inertial_pressure_scale_pa = s.pressure_scale_pa;

  r.flow_profiles.r_m = s.r_m;
  r.flow_profiles.v_theta_m_s = s.v_theta_m_s;
  r.flow_profiles.v_z_m_s = s.v_z_m_s;
  FlowFields& f = r.flow_fields;
  f.nodes_r = s.nodes_r;
  f.nodes_zeta = s.nodes_zeta;
  f.r_m = s.field_r_m;
  f.zeta_m = s.field_zeta_m;
  f.v_r_m_s = s.field_v_r_m_s;
  f.v_theta_m_s = s.field_v_theta_m_s;
  f.v_z_m_s = s.field_v_z_m_s;
  f.pressure = s.field_pressure;
  return {s.axial_velocity_m_s, s.torque_per_pressure_m3, s.seconds};
}

void finish_sheared(const CaseSpec& c, const ShearedTotals& t, SolveResult& r) {
  const auto& g = c.geometry;
  const double omega = c.operation.speed_rad_s;
  const auto& p = r.flow_profiles;
  // Omega: the angular-momentum mean int v_theta r^2 dr / int r^3 dr of the zeta-averaged profile
  // (trapezoidal on the nodes); for a rigid plug it is the plug's Omega exactly.
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i + 1 < p.r_m.size(); ++i) {
    const double r0 = p.r_m[i], r1 = p.r_m[i + 1], dr = r1 - r0;
    num += 0.5 * dr * (p.v_theta_m_s[i] * r0 * r0 + p.v_theta_m_s[i + 1] * r1 * r1);
    den += 0.5 * dr * (r0 * r0 * r0 + r1 * r1 * r1);
  }
  const double vtb = p.r_m.empty() ? 0.0 : p.v_theta_m_s.back();
  const double vzb = p.r_m.empty() ? 0.0 : p.v_z_m_s.back();
  PlugKinematics& k = r.kinematics;
  k.phi_b_rad = r.phi_b_rad;
  k.axial_velocity_m_s = t.axial_velocity_m_s;
  k.scaled_axial_velocity = t.axial_velocity_m_s / (omega * g.barrel_radius_m);
  k.plug_angular_velocity_rad_s = den > 0 ? num / den : 0.0;
  k.barrel_azimuthal_velocity_m_s = vtb;
  k.barrel_slip_speed_m_s = std::hypot(vtb, vzb);
  k.screw_slip_rate_rad_s = omega - k.plug_angular_velocity_rad_s;
  r.discharge = discharge(g, c.material.solid_fraction, c.material.particle_density_kg_m3, omega,
                          t.axial_velocity_m_s);
  // Torque and power per unit mean barrel pressure: the field's barrel friction torque.
  r.torque_per_pressure_m3 = t.torque_per_pressure_m3;
  r.power_per_pressure_m3_s = omega * t.torque_per_pressure_m3;
  if (r.barrel_pressure_pa) {
    r.torque_n_m = r.torque_per_pressure_m3 * *r.barrel_pressure_pa;
    r.power_w = r.power_per_pressure_m3_s * *r.barrel_pressure_pa;
    if (r.pitches) {
      r.screw_torque_n_m = *r.torque_n_m * *r.pitches;
      r.drive_power_w = omega * *r.screw_torque_n_m / c.operation.drive_efficiency;
    }
  }
  r.solver.seconds = t.seconds;
}

void rigid_plug_profiles(const CaseSpec& c, SolveResult& r) {
  if (!r.usable()) return;
  const auto& g = c.geometry;
  constexpr int kPoints = 11;
  r.flow_profiles = FlowProfiles{};
  for (int i = 0; i < kPoints; ++i) {
    const double rr = g.shaft_radius_m + (g.barrel_radius_m - g.shaft_radius_m) * i / (kPoints - 1);
    r.flow_profiles.r_m.push_back(rr);
    r.flow_profiles.v_theta_m_s.push_back(r.kinematics.plug_angular_velocity_rad_s * rr);
    r.flow_profiles.v_z_m_s.push_back(r.kinematics.axial_velocity_m_s);
  }
}

}  // namespace screwflow::model
