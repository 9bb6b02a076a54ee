#pragma once
// The fully developed rigid-plug model: CaseSpec in, SolveResult out.
// solve() never throws for a case that passed validate_case(); failure is a status and a message.
// solve() is thread-safe and never forks: the closed forms and the QP closures share no state; the
// Ipopt closures (paper, and model.solver = "ipopt") hold one process-wide lock
// while Ipopt runs (its MUMPS is not thread-safe), so concurrent Ipopt solves run one at a time.

#include <optional>
#include <string>
#include <vector>

#include "screwflow/case/case.hpp"
#include "screwflow/core/kinematics.hpp"
#include "screwflow/core/moments.hpp"

namespace screwflow {

enum class Status {
  converged,      // a plug angle phi_b > 0 was found
  stick,          // no solution with phi_b > 0: the plug co-rotates, zero discharge
  infeasible,     // the posed problem has no solution (e.g. the printed balances)
  failed,         // the numerical solver failed; see message
  not_converged,  // kinematics = sheared: the iteration limits were reached (last iterate kept)
};
const char* to_string(Status s);

// The six balances of the wedge element and the exact relation (Tz) - h (Fz), per unit dtheta.
// kinematics = sheared solves the field's own equations instead: only the exact relation is
// formed (the field's barrel plus screw power terms), the six balances are not (formed = false).
struct BalanceResiduals {
  double fr = 0, ft = 0, fz = 0;
  double tr = 0, tt = 0, tz = 0;
  double exact = 0;
  bool formed = true;
};

// kinematics = sheared: per wall, the mobilised friction (total tangential over total normal
// traction, as the DEM reports it) and the area-mean normal stress over the mean barrel one.
struct WallLoad {
  double mobilised_friction = 0.0;
  double mean_normal_stress = 0.0;
  double axial_friction =
      0.0;  // e_z component of the friction on the material over the normal force
};
struct WallLoads {
  WallLoad barrel, shaft, leading, trailing;
};

struct SolverInfo {
  std::string name;    // "qp", "ipopt" or "closed form": what solved the closure
  int iterations = 0;  // Ipopt iterations, or QP active-set changes over all fixed-phi_b solves
  double seconds = 0.0;
  std::string message;
};

struct PhiBounds {
  double phi_b_min_rad = 0.0;
  double phi_b_max_rad = 0.0;
  double discharge_min_m3_s = 0.0;  // bulk
  double discharge_max_m3_s = 0.0;
};

// Radial profiles of the lab-frame velocity: the sheared field averaged over the channel (zeta),
// or the rigid plug's Omega r and V_a.
struct FlowProfiles {
  std::vector<double> r_m, v_theta_m_s, v_z_m_s;
};

// kinematics = sheared: the (r, zeta) maps at the velocity nodes, index j * nodes_r + i (i along r,
// j along zeta = the axial depth below the leading flight), lab frame; pressure scaled by the mean
// barrel normal stress.
struct FlowFields {
  int nodes_r = 0, nodes_zeta = 0;
  std::vector<double> r_m, zeta_m, v_r_m_s, v_theta_m_s, v_z_m_s, pressure;
};

struct SolveResult {
  std::string name;
  Closure closure = Closure::frictionless;  // the closure actually used
  Status status = Status::failed;
  std::string message;

  double phi_b_rad = 0.0;
  PlugKinematics kinematics;
  Discharge discharge;

  std::optional<double> k;  // closed forms: cos(phi) - K sin(phi) = M; +inf when the flights
                            // self-lock (K, M) or without barrel friction (M): stick
  std::optional<double> m;
  std::optional<PhiBounds> bounds;

  // Normalised: mean barrel pressure = 1. kinematics = sheared: the field's wall normal stress
  // P_n, the profiles sampled at its wall quadrature points, the moments by that quadrature.
  PressureMoments moments;
  PressureProfiles profiles;
  BalanceResiduals residuals;
  SolverInfo solver;

  // Drive torque on one pitch of screw, and omega times it, per unit mean barrel pressure:
  // T = 2 pi mu_b r_b^2 cos(phi_b) Pb0, the barrel friction torque, also at stick (phi_b = 0: the
  // co-rotating plug rubs the barrel at omega r_b); 0 when infeasible or failed.
  double torque_per_pressure_m3 = 0.0;
  double power_per_pressure_m3_s = 0.0;
  std::optional<double> torque_n_m;  // when a barrel pressure is known (below)
  std::optional<double> power_w;

  // The barrel pressure P that scales them: operation.barrel_pressure_pa, or the fill head's
  // nu rho_p g H (operation.inlet_head_m, g = 9.80665 m/s^2).
  std::optional<double> barrel_pressure_pa;
  // With operation.length_m and a pressure, the whole screw of n = L / p pitches, the pressure
  // uniform along it (the fully developed plug): shaft torque n T P, and the drive's input power
  // omega n T P / eta (eta = operation.drive_efficiency).
  std::optional<double> pitches;
  std::optional<double> screw_torque_n_m;
  std::optional<double> drive_power_w;

  Kinematics kinematics_used = Kinematics::rigid_plug;  // model.kinematics
  FlowProfiles flow_profiles;
  FlowFields flow_fields;               // kinematics = sheared only
  std::optional<WallLoads> wall_loads;  // kinematics = sheared only
  // kinematics = sheared: the side-face resultants integrated over the field (the rigid plug's
  // are inferred from its balances when reported).
  std::optional<SideResultants> side_resultants;
  // kinematics = sheared: the pressure scale (mean barrel normal stress, Pa) behind the inertial
  // number, and how it was estimated (docs/sheared.md); 0 when the bulk is quasi-static.
  double inertial_pressure_scale_pa = 0.0;

  bool usable() const { return status == Status::converged || status == Status::stick; }
};

SolveResult solve(const CaseSpec& c);

// The screw speed that delivers a target capacity: a mass flow (kg/s) or a bulk volume flow
// (m^3/s, as SolveResult::discharge.bulk_m3_s). No closure's phi_b depends on omega (the balances
// carry no inertia), so the discharge is V_a A = omega r_b A V_a/(omega r_b)(phi_b), linear in
// omega at a fixed closure: solve at the case's speed, rescale omega by target / discharge, solve
// again there and check (rescaling again if a closure's solver moved phi_b). met = false with a
// message when the case cannot deliver (stick, zero discharge, failed, infeasible), or the check
// misses 1e-9 relative.
struct CapacitySolve {
  bool met = false;
  std::string message;
  CaseSpec spec;  // the case result was solved for: at the solved speed, or the last one tried
  SolveResult result;
};
CapacitySolve solve_for_capacity(const CaseSpec& c, double target, bool volumetric);

}  // namespace screwflow
