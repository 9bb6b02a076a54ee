// solve(): dispatch to the closure asked for, then fill the common result fields.

#include "screwflow/model/solve.hpp"

#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "closures.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/model/balances.hpp"
#include "screwflow/model/closed_form.hpp"
#include "screwflow/model/pressure_field.hpp"
#include "sheared_kinematics.hpp"

namespace screwflow {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged:
      return "converged";
    case Status::stick:
      return "stick";
    case Status::infeasible:
      return "infeasible";
    case Status::failed:
      return "failed";
    case Status::not_converged:
      return "not_converged";
  }
  return "?";
}

namespace {

void fill_common(const CaseSpec& c, SolveResult& r) {
  const auto& g = c.geometry;
  const double omega = c.operation.speed_rad_s;
  r.kinematics = plug_kinematics(g, omega, r.phi_b_rad);
  r.discharge = discharge(g, c.material.solid_fraction, c.material.particle_density_kg_m3, omega,
                          r.kinematics.axial_velocity_m_s);
  // Drive torque on one pitch, per unit mean barrel pressure (Pb0 = p):
  //   T = 2 pi mu_b r_b^2 cos(phi_b) Pb0,
  // the barrel friction torque, which (Tz) equates to the screw's torque on the plug (the side
  // faces carry no axial torque). omega T is the whole dissipation: the barrel's
  // 2 pi mu_b r_b Pb0 |v_b| with |v_b| = Omega r_b / cos(phi_b), plus (omega - Omega) times the
  // exact relation's right-hand side on shaft and flights; the two add up to omega T because
  // Omega r_b tan(phi_b) = (omega - Omega) h. At stick (phi_b = 0) the plug co-rotates with the
  // screw and rubs the barrel at omega r_b: T = 2 pi mu_b r_b^2 p and the barrel takes all of
  // omega T (the screw slides nowhere). The same definition, integrated along the screw, is the
  // transport module's torque (transport.hpp). Infeasible or failed: no field, no torque.
  const double rb = g.barrel_radius_m;
  const double pb0 = r.status == Status::converged ? r.moments.pb0
                     : r.status == Status::stick   ? g.pitch_m
                                                   : 0.0;
  r.torque_per_pressure_m3 = 2 * kPi * c.friction.barrel * rb * rb * std::cos(r.phi_b_rad) * pb0;
  r.power_per_pressure_m3_s = omega * r.torque_per_pressure_m3;
  // The pressure: given, or the hydrostatic head of the bulk, P = nu rho_p g H.
  const auto& op = c.operation;
  if (op.barrel_pressure_pa)
    r.barrel_pressure_pa = *op.barrel_pressure_pa;
  else if (op.inlet_head_m)
    r.barrel_pressure_pa = c.material.solid_fraction * c.material.particle_density_kg_m3 *
                           kStandardGravity * *op.inlet_head_m;
  if (r.barrel_pressure_pa) {
    r.torque_n_m = r.torque_per_pressure_m3 * *r.barrel_pressure_pa;
    r.power_w = r.power_per_pressure_m3_s * *r.barrel_pressure_pa;
    if (op.length_m) {
      // n = L / p pitches at the same pressure; the drive supplies omega T / eta.
      r.pitches = *op.length_m / g.pitch_m;
      r.screw_torque_n_m = *r.torque_n_m * *r.pitches;
      r.drive_power_w = omega * *r.screw_torque_n_m / op.drive_efficiency;
    }
  }
}

void solve_closed(const CaseSpec& c, SolveResult& r, const ClosedForm& cf, PushShape push,
                  double lateral_ratio) {
  r.k = cf.k;
  r.m = cf.m;
  const auto phi = solve_closed_form(cf.k, cf.m);
  if (!phi) {
    r.status = Status::stick;
    r.phi_b_rad = 0.0;
    r.message = cf.self_locking ? "flights self-lock: the push cannot drive the plug (stick)"
                                : "M >= 1: no plug angle phi_b > 0 satisfies the balances (stick)";
    return;
  }
  r.status = Status::converged;
  r.phi_b_rad = *phi;
  r.moments = isotropic_moments(c.geometry, c.friction, push, lateral_ratio, *phi);
  // Corrected balances: the side resultants take up (Fr), (Ft), (Tr), (Tt); (Fz), (Tz) and the
  // exact relation are the real checks.
  r.residuals = corrected_residuals(c.geometry, c.friction, *phi, r.moments,
                                    side_resultants(c.geometry, c.friction, *phi, r.moments));
  if (push == PushShape::uniform) {
    // The field itself is representable on the nodes: P_b = P_s = 1, P_lw = lambda, P_tw = lambda +
    // q.
    const double H = c.geometry.gap_m();
    r.profiles = uniform_profiles(c.geometry, c.model.nodes, 1.0);
    const double lambda = r.moments.plw0 / H, q = (r.moments.ptw0 - r.moments.plw0) / H;
    r.profiles.leading.assign(r.profiles.leading.size(), lambda);
    r.profiles.trailing.assign(r.profiles.trailing.size(), lambda + q);
  }
  r.message = "closed form";
}

}  // namespace

SolveResult solve(const CaseSpec& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& f = c.friction;
  if (f.barrel == 0 && f.shaft == 0 && f.flight == 0)
    throw InputError(c.source, "friction", "all 0",
                     "at least one friction coefficient must be > 0 (with no friction at all "
                     "phi_b is undetermined)");
  SolveResult r;
  r.name = c.name;
  if (c.model.kinematics == Kinematics::sheared) {
    // The field model: no closure; phi_b and the discharge come out of the field solution.
    const model::ShearedTotals t = model::solve_sheared(c, r);
    fill_common(c, r);
    model::finish_sheared(c, t, r);
    return r;
  }
  const bool screw_frictionless = f.shaft == 0 && f.flight == 0;
  r.closure = screw_frictionless ? Closure::frictionless : c.model.closure;
  switch (r.closure) {
    case Closure::frictionless: {
      // cot(phi_b) = tan(alpha_b): K = tan(alpha_b), M = 0 (exact for any pressure shape).
      Friction frictionless_screw{f.barrel, 0.0, 0.0};
      solve_closed(c, r, isotropic_coefficients(c.geometry, frictionless_screw, PushShape::line),
                   PushShape::line, 1.0);
      if (f.barrel == 0) {
        r.status = Status::stick;
        r.phi_b_rad = 0;
        r.message = "no barrel friction: the plug co-rotates with the screw (stick)";
      } else {
        r.message = screw_frictionless ? "closed form, frictionless screw"
                                       : "closed form, screw friction ignored by this closure";
      }
      break;
    }
    case Closure::isotropic:
      solve_closed(c, r, isotropic_coefficients(c.geometry, f, c.model.push), c.model.push, 1.0);
      break;
    case Closure::lateral_stress:
      solve_closed(
          c, r, isotropic_coefficients(c.geometry, f, c.model.push, c.model.lateral_stress_ratio),
          c.model.push, c.model.lateral_stress_ratio);
      break;
    case Closure::darnell_mol:
      solve_closed(c, r, darnell_mol_coefficients(c.geometry, f), PushShape::line, 1.0);
      break;
    case Closure::least_squares:
      model::solve_least_squares(c, r);
      break;
    case Closure::bounds:
      model::solve_bounds(c, r);
      break;
    case Closure::paper:
      model::solve_paper(c, r);
      break;
  }
  if (c.model.closure == Closure::bounds && !r.bounds) {
    // Bounds asked for and a closed form answered (frictionless screw): the degenerate interval.
    const double w = c.operation.speed_rad_s;
    const double q =
        discharge(c.geometry, c.material.solid_fraction, c.material.particle_density_kg_m3, w,
                  plug_kinematics(c.geometry, w, r.phi_b_rad).axial_velocity_m_s)
            .bulk_m3_s;
    r.bounds = PhiBounds{r.phi_b_rad, r.phi_b_rad, q, q};
  }
  if (r.solver.name.empty()) r.solver.name = "closed form";
  fill_common(c, r);
  r.solver.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (r.solver.message.empty()) r.solver.message = r.message;
  model::rigid_plug_profiles(c, r);
  return r;
}

CapacitySolve solve_for_capacity(const CaseSpec& c, double target, bool volumetric) {
  CapacitySolve out;
  out.spec = c;
  const char* unit = volumetric ? "m^3/s" : "kg/s";
  if (!(target > 0) || !std::isfinite(target))
    throw InputError("(command line)", "--capacity", fmt::format("{} {}", target, unit),
                     "must be a finite number > 0");
  const auto flow = [&](const SolveResult& r) {
    return volumetric ? r.discharge.bulk_m3_s : r.discharge.mass_kg_s;
  };
  out.result = solve(c);
  // Discharge = omega * (its value per unit speed), so one rescale is exact when phi_b stays put;
  // up to three more guard against a closure whose solver lands elsewhere at the new speed.
  for (int k = 0; k < 4; ++k) {
    const SolveResult& r = out.result;
    const double q = flow(r);
    if (r.status != Status::converged || !(q > 0)) {
      out.met = false;
      out.message = fmt::format(
          "the capacity {:.6g} {} cannot be met: at {:.6g} rpm the {} closure gives status {} and "
          "a discharge of {:.6g} {} ({}); the discharge is proportional to the speed, so no speed "
          "delivers it",
          target, unit, out.spec.operation.speed_rad_s * 60 / (2 * kPi), to_string(r.closure),
          to_string(r.status), q, unit, r.message);
      return out;  // spec is the case result was solved for
    }
    if (std::abs(q - target) <= 1e-9 * target && k > 0) {
      out.met = true;
      out.message = fmt::format("speed {:.9g} rpm delivers {:.9g} {}",
                                out.spec.operation.speed_rad_s * 60 / (2 * kPi), q, unit);
      return out;
    }
    const double solved = out.spec.operation.speed_rad_s;  // the speed that gave q
    out.spec.operation.speed_rad_s *= target / q;
    // 1e308 t/h: no speed (in rad/s and in rpm) is a number.
    if (!std::isfinite(out.spec.operation.speed_rad_s * 60 / (2 * kPi))) {
      out.met = false;
      out.message = fmt::format(
          "the capacity {:.6g} {} cannot be met: at {:.6g} rpm the discharge is {:.6g} {}, and "
          "the speed that would deliver it is beyond the range of numbers",
          target, unit, solved * 60 / (2 * kPi), q, unit);
      out.spec.operation.speed_rad_s = solved;  // the case result was solved for
      return out;
    }
    out.result = solve(out.spec);
  }
  out.met = false;
  out.message = fmt::format(
      "the speed for {:.6g} {} did not settle: the {} closure's discharge is "
      "not proportional to the speed here ({:.9g} {} at {:.9g} rpm)",
      target, unit, to_string(out.result.closure), flow(out.result), unit,
      out.spec.operation.speed_rad_s * 60 / (2 * kPi));
  return out;
}

}  // namespace screwflow
