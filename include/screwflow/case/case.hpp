#pragma once
// CaseSpec: one screw-conveyor case as plain data in SI units. It is what a case file (TOML) says,
// after defaults and command-line overrides; every module reads its part of it.

#include <optional>
#include <string>
#include <vector>

#include "screwflow/core/geometry.hpp"
#include "screwflow/core/slip_limit_curve.hpp"

namespace screwflow {

struct Material {
  double solid_fraction = 0.0;          // nu, in (0, 1]
  double particle_density_kg_m3 = 0.0;  // rho_p of the grains (not the bulk density)
};

// [material] mu_s, mu_2, I_0, particle_diameter: the bulk rheology for model.kinematics =
// "sheared" (docs/sheared.md), mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I). Unset: looked up in
// cases/rheology.toml by the [dem] particle parameters.
struct MaterialRheology {
  std::optional<double> mu_s, mu_2, inertial_i0;
  std::optional<double> particle_diameter_m;  // d_p for the inertial number (else dem's)
  // [material] wall_lateral_slip_limit (every wall) and barrel_, shaft_, flight_lateral_slip_limit
  // (that wall): [[K, f], ...] for model.wall_law = "layer"; *_strain_rate_slip_limit: [[E, f], ...]
  // for "layer-rate".
  SlipLimitCurve wall_lateral, barrel_lateral, shaft_lateral, flight_lateral;
  SlipLimitCurve wall_rate, barrel_rate, shaft_rate, flight_rate;
};

// Coulomb coefficients of the material on each surface (for the DEM: particle-wall contact
// friction).
struct Friction {
  double barrel = 0.0;  // mu_b
  double shaft = 0.0;   // mu_s
  double flight = 0.0;  // mu_w
};

struct Operation {
  double speed_rad_s = 0.0;                  // omega > 0
  std::optional<double> barrel_pressure_pa;  // mean barrel pressure; scales torque and power
  // Or the pressure from a fill head H (m): P = nu rho_p g H (hydrostatic; not with
  // barrel_pressure_pa).
  std::optional<double> inlet_head_m;
  std::optional<double> length_m;  // screw length for whole-screw torque and drive power
  double drive_efficiency = 1.0;   // eta in (0, 1]: drive power = omega T / eta
};

enum class Closure {
  frictionless,    // closed form cot(phi_b) = tan(alpha_b)
  isotropic,       // P = 1 on barrel, shaft, leading flight; push on trailing flight
  darnell_mol,     // the textbook Darnell-Mol form of the isotropic closure
  lateral_stress,  // isotropic with barrel and shaft pressure K_w times the flight pressure
  least_squares,   // closest feasible field to a prior shape (QP or Ipopt, model.solver)
  bounds,          // feasible range of phi_b (QP or Ipopt, model.solver)
  paper,           // the six printed balances as a least-squares residual (Ipopt)
};

enum class PushShape { line, uniform };

// How the least-squares and bounds closures are solved: a QP at fixed phi_b inside a 1-D search
// over phi_b (thread-safe), or Ipopt on the joint problem (one solve at a time per process).
// automatic: the QP for both (Ipopt fails at a dominant barrel friction, mu_b = 1e6, where the
// QP's bounds agree with the feasibility LP). The paper closure always uses Ipopt.
enum class ModelSolver { automatic, qp, ipopt };

// What moves: the rigid plug of the closures, or the sheared-flow field model (docs/sheared.md).
enum class Kinematics { rigid_plug, sheared };

// The bulk rheology the sheared model uses, resolved when the case is read: from [material]
// mu_s, mu_2, I_0, or from the rheology table entry of the case's [dem] particles.
struct BulkRheology {
  bool present = false;
  double mu_s = 0.0, mu_2 = 0.0, inertial_i0 = 1.0;
  double particle_diameter_m = 0.0;  // d_p for the inertial number (0: quasi-static)
  std::string source;                // "[material]" or "<table file>: <entry name>"
  // model.wall_law = "layer" or "layer-rate": each wall's curve f(K) or f(E) (empty: Coulomb at its
  // contact friction) and where the curves came from.
  SlipLimitCurve barrel_layer, shaft_layer, flight_layer;
  std::string wall_source;
};

struct ModelOptions {
  Closure closure = Closure::frictionless;
  PushShape push = PushShape::line;   // isotropic / lateral-stress: where the extra push acts
  std::string prior_path;             // least-squares: walls.csv prior; empty = uniform prior
  int nodes = 41;                     // pressure nodes per surface
  double lateral_stress_ratio = 1.0;  // K_w of the lateral-stress closure
  ModelSolver solver = ModelSolver::automatic;  // least-squares and bounds: "qp" or "ipopt"
  Kinematics kinematics = Kinematics::rigid_plug;
  BulkRheology rheology;  // kinematics = sheared only
  // kinematics = sheared: the pressure (Pa) behind the inertial number of mu(I). false: the case's
  // operation.barrel_pressure when given, else a quasi-static bulk (mu = mu_s); true
  // ([model] pressure_scale = "centrifugal"): the centrifugal load of the flow (docs/sheared.md).
  bool centrifugal_pressure_scale = false;
  // kinematics = sheared: the amplitude A of the nonlocal granular fluidity (cooperativity length
  // A d_p / sqrt|mu - mu_s|); 0 = the local law (docs/sheared.md).
  double nonlocal_amplitude = 0.0;
  // kinematics = sheared, [model] wall_law: false ("contact"): Coulomb walls at the [friction]
  // coefficients; true ("layer"): the wall-layer law mu_w = min(contact, f(K)) (docs/sheared.md);
  // with wall_layer_rate ("layer-rate") f(E) of the wall layer's strain rate E instead.
  bool wall_layer_law = false;
  bool wall_layer_rate = false;
};

// A piecewise-linear profile value(z): table of (z_m, value) pairs, z increasing.
struct AxialProfile {
  std::vector<double> z_m;
  std::vector<double> value;
  bool empty() const { return z_m.empty(); }
};

// [conveyor]: the screw along its length (the transport module).
struct ConveyorOptions {
  bool present = false;
  double length_m = 0.0;  // or turns * pitch
  double inlet_pressure_pa = 0.0;
  double outlet_pressure_pa = 0.0;
  AxialProfile pitch_profile;           // pitch_m(z)
  AxialProfile shaft_diameter_profile;  // D_s(z)
  // nu(P) = nu_0 + C ln(P / P_0) when compressibility != 0 (nu_0 = material.solid_fraction).
  double compressibility = 0.0;        // C
  double reference_pressure_pa = 1.0;  // P_0
};

// [dem]: the reference DEM (src/dem). Defaults are the paper's where it gives them.
struct DemOptions {
  bool present = false;
  double particle_diameter_m = 1e-3;  // mean d_p
  // [diameter / d_p, number fraction]; the paper's 0.9 / 1.0 / 1.1 at 30 / 40 / 30 %.
  std::vector<std::pair<double, double>> size_distribution{{0.9, 0.3}, {1.0, 0.4}, {1.1, 0.3}};
  std::optional<double> normal_stiffness_n_m;        // k_n
  std::optional<double> normal_stiffness_mg_over_d;  // K in k_n = K m g / d_p
  double tangential_stiffness_ratio = 2.0 / 7.0;     // k_t / k_n
  std::optional<double> normal_damping_n_s_m;        // gamma_n (absolute, per pair)
  std::optional<double> restitution;                 // e, sets gamma_n for a d_p pair
  double tangential_damping_ratio = 0.5;             // gamma_t / gamma_n
  double particle_friction = 0.5;
  std::optional<double> time_step_s;
  double time_step_fraction = 0.1;  // dt = fraction * contact time
  double solid_fraction_target = 0.56;
  bool gravity = false;  // along -y when on
  double gravity_m_s2 = 9.81;
  double turns_startup = 1;  // screw turns; need not be whole
  double turns_average = 2;
  int radial_bins = 10;
  int azimuthal_bins = 1;
  unsigned long long seed = 1;
  int threads = 0;  // 0 = OpenMP default
};

struct CaseSpec {
  std::string name;
  std::string source;  // file the case came from (for messages)
  Geometry geometry;
  Material material;
  MaterialRheology material_rheology;
  Friction friction;
  Operation operation;
  ModelOptions model;
  ConveyorOptions conveyor;
  DemOptions dem;
};

const char* to_string(Closure c);
std::vector<std::string> closure_names();  // every closure's name, in declaration order
std::optional<Closure> closure_from_name(const std::string& name);  // empty: no such closure
const char* to_string(PushShape s);
const char* to_string(Kinematics k);

}  // namespace screwflow
