#pragma once
// The sheared-flow model of the fully developed screw channel (docs/sheared.md has the derivation
// in full, with its sources).
//
// Frame and symmetry. In the frame that turns with the screw (omega about +e_z) the flights are
// the fixed helicoids z = -h theta + const and the barrel slides at -omega r_b e_theta. The flow is
// taken steady, slow (no inertia, no centrifugal or Coriolis force, no gravity) and helically
// symmetric: in the cylindrical basis every component depends on (r, zeta) only, with
//   zeta = -(z + h theta) + const,   d/dtheta = -h d/dzeta,   d/dz = -d/dzeta,
// zeta in [0, p] the axial depth below the leading flight (zeta = 0) down to the trailing, pushing
// flight (zeta = p), r in [r_s, r_b]. The velocity is written in the helical basis of the flights,
//   v = u_r e_r + u_t t + u_n n,  t = cos(a) e_theta - sin(a) e_z,  n = -sin(a) e_theta - cos(a) e_z,
// tan(a) = h / r, with u_t = sqrt(r^2 + h^2) W(r, zeta): W is the unknown, so that the rigid plug
// (a rotation about e_z plus the axial translation that keeps it sliding along the flights) is
// W = const exactly, with zero strain rate in the discrete model too.
//
// Balances (per unit volume, stress sigma = -P I + tau):
//   div sigma = 0 (all three components),   div v = (1/r) d(r u_r)/dr + (1/cos a) du_n/dzeta = 0,
// incompressible at the case's solid fraction (which only scales the solids discharge).
// Rheology (Jop, Forterre and Pouliquen 2006): tau = mu(I) P gdot / |gdot|, gdot = 2 D_dev,
//   |gdot| = sqrt(2 D_dev : D_dev) regularised to sqrt(|gdot|^2 + eps^2),
//   mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I),   I = |gdot| d_p / sqrt(P / rho_p).
// Walls: no penetration (u_r = 0 on barrel and shaft, u_n = 0 on the flights) and Coulomb slip
//   t_tangential = -mu_w P_n s / sqrt(|s|^2 + delta^2),  P_n = P - n.tau.n,  s the slip velocity
// of the material against the wall. The problem is homogeneous of degree one in the stress when
// mu does not depend on I, so the stress scale is set by the normalisation: mean barrel normal
// stress = 1 (as the rigid-plug model). The drive is the barrel's slide; the plug angle and the
// discharge are outcomes of the field solution.
//
// Discretisation: Taylor-Hood Q2-Q1 finite elements on a structured mesh of the (r, zeta)
// rectangle, Newton's method with a backtracking line search on the regularised problem (exact
// Jacobian by forward-mode differentiation of the pointwise laws), continuation in eps and delta
// (and in the bulk friction from a strong bulk where Newton fails at the bulk asked for), the
// pressure scale fixed by a bordering multiplier.
// Units: inputs in SI; results in SI and scaled by omega r_b (velocity) and the mean barrel
// normal stress (stress).

#include <string>
#include <vector>

#include "screwflow/core/geometry.hpp"
#include "screwflow/core/moments.hpp"
#include "screwflow/core/slip_limit_curve.hpp"

namespace screwflow::sheared {

enum class Rheology {
  mu_i,       // the regularised mu(I) law above (quasi-static when mu_2 = mu_s)
  newtonian,  // tau = 2 eta D with constant eta: a test limit with closed-form solutions
};

enum class WallLaw {
  coulomb,  // regularised Coulomb slip with the wall's friction coefficient
  no_slip,  // the material moves with the wall (a test limit)
};

struct Wall {
  double friction = 0.0;  // mu_c >= 0, the Coulomb limit |t_tangential| <= mu_w P_n
  WallLaw law = WallLaw::coulomb;
  // The wall-layer law (coulomb walls with friction > 0): mu_w = smooth min(friction, f(K)) at
  // every wall point, K = sigma_ss / sigma_nn the lateral stress ratio along the slip direction s
  // of the compressive stress sigma = P I - tau (n the wall normal); docs/sheared.md section 3.
  // f is the curve's table with its kinks rounded over Options::wall_ratio_width. Empty:
  // mu_w = friction.
  SlipLimitCurve lateral;
  // Or (not both on one wall) the same law in the wall layer's in-plane strain rate along the
  // slip, E = (s_hat.D.s_hat) d_p / |s|, s the slip velocity, D the strain rate, compression negative
  // (ratio = E); needs particle_diameter_m.
  SlipLimitCurve strain_rate;
};

struct Options {
  Geometry geometry;         // r_b, r_s, p (clearance and flight thickness are not modelled)
  double lead_m = -1.0;      // h; negative: p / (2 pi), one start. 0: flat disc flights (a limit)
  double speed_rad_s = 1.0;  // omega > 0
  double solid_fraction = 0.56;         // nu: solids discharge = nu * bulk discharge
  double particle_density_kg_m3 = 0.0;  // rho_p; for I and the mass flow (0: quasi-static)
  double particle_diameter_m = 0.0;     // d_p; for I (0: quasi-static)
  double pressure_scale_pa = 0.0;       // mean barrel normal stress in Pa; for I (0: quasi-static)
  // Instead of pressure_scale_pa: the centrifugal load of the flow itself, the barrel stress that
  // holds the rotating bulk, P_b = nu rho_p int_{r_s}^{r_b} <v_theta^2>_zeta / r dr (radial
  // momentum with an isotropic stress and an unloaded shaft; docs/sheared.md section 4), iterated
  // to a fixed point from the quasi-static solution.
  bool pressure_scale_from_flow = false;

  Wall barrel{0.5, WallLaw::coulomb, {}, {}};
  Wall shaft{0.0, WallLaw::coulomb, {}, {}};
  Wall flight{0.0, WallLaw::coulomb, {}, {}};  // both flight faces

  Rheology rheology = Rheology::mu_i;
  double mu_s = 0.38;        // quasi-static bulk friction
  double mu_2 = 0.38;        // limiting friction at large I (mu_2 >= mu_s)
  double inertial_i0 = 0.3;  // I_0 > 0
  double viscosity = 1.0;    // newtonian: eta in units of (mean barrel stress) / omega
  // Nonlocal granular fluidity (Kamrin and Koval 2012; Henann and Kamrin 2013) in its
  // quasi-static limit: tau = P gdot / g, g = g_loc(mu) + xi^2 lap g, xi = A d_p / sqrt(|mu - mu_s|),
  // zero fluidity flux through the walls (docs/sheared.md section 3). A > 0 switches it on (needs
  // particle_diameter_m); 0 is the local law. The quasi-static limit needs no pressure in Pa and no
  // b: g_loc = fluidity_penalty (mu - mu_s)_+ / mu_s with the penalty in units of omega (its limit
  // infinity is the quasi-static law; mu_2 and I_0 are not used when nonlocal).
  double nonlocal_amplitude = 0.0;  // A, dimensionless
  double fluidity_penalty = 1e3;

  int cells_r = 6;      // Q2 elements across the gap
  int cells_zeta = 12;  // Q2 elements across the channel
  // Mesh grading: ratio of the largest to the smallest cell, the small cells at the walls (1 =
  // uniform).
  double grading = 2.0;

  // eps, in units of omega, and delta, in units of omega r_b: 2e-2 (V_a within 1 % of 1e-2 over the
  // campaign grid; below about 1.1e-2 Newton stalls at p/d 2 with screw friction 0.3).
  double rate_regularisation = 2e-2;
  double slip_regularisation = 2e-2;
  // The wall-layer law's smoothing (Newton needs it C1): the kinks of f(K) rounded over
  // wall_ratio_width in K, the minimum with the contact friction over wall_min_width in friction
  // (the smooth value lies below min(mu_c, f) by wall_min_width / 2 where the two are equal).
  double wall_ratio_width = 0.05;
  double wall_min_width = 0.01;
  double start_mu = 5.0;           // strong bulk of the fallback continuation (docs/sheared.md 5)
  int max_newton_iterations = 40;  // per continuation step
  int max_steps = 60;              // continuation steps in all
  // Converged when the scaled residual's max-norm is below tolerance and the last Newton step
  // moved no velocity by more than 10 tolerance (units of omega r_b).
  double tolerance = 1e-9;
  double barrel_layer_fraction = 0.1;  // phi_b layer: outer fraction of the gap (the DEM's bin)
};

// Empty when valid, else the first broken rule ("field = value: rule").
std::string validate(const Options& o);

enum class Status {
  converged,      // tolerances met
  not_converged,  // the iteration limits were reached; the last iterate is returned
  failed,         // invalid options or a singular linear system; see message
};
const char* to_string(Status s);

struct Result {
  Status status = Status::failed;
  std::string message;

  double scaled_axial_velocity = 0.0;  // V_a / (omega r_b), V_a the cross-section mean of v_z
  double axial_velocity_m_s = 0.0;
  double phi_b_wall_rad = 0.0;         // atan(<v_z> / <v_theta>) of the lab velocity at r = r_b
  double phi_b_layer_rad = 0.0;        // the same, averaged over the barrel layer (DEM-like)
  double bulk_discharge_m3_s = 0.0;    // V_a pi (r_b^2 - r_s^2)
  double solids_discharge_m3_s = 0.0;  // nu times the bulk discharge
  double mass_discharge_kg_s = 0.0;    // rho_p times the solids discharge
  double pressure_scale_pa = 0.0;      // the mean barrel normal stress behind I (0: quasi-static)

  // Per unit mean barrel normal stress, one pitch of screw: drive torque and omega times it.
  double torque_per_pressure_m3 = 0.0;
  double power_per_pressure_m3_s = 0.0;
  // The exact relation (power balance of a rigid virtual motion, PHYSICS "exact relation"), per
  // unit dtheta, scaled: barrel term and shaft + flight term; their sum is zero at convergence.
  double barrel_power_term = 0.0;
  double screw_power_term = 0.0;
  // Largest net flux through a cylinder r = const or a helicoid zeta = const, over the largest
  // down-channel flux |int v_theta dr dzeta| (zero for the exact solution).
  double mass_flux_imbalance = 0.0;
  // Mobilised friction per wall, total tangential traction over total normal traction (as the DEM
  // reports it): barrel, shaft, leading flight (zeta = 0), trailing flight (zeta = p).
  double mobilised_barrel = 0.0, mobilised_shaft = 0.0;
  double mobilised_leading = 0.0, mobilised_trailing = 0.0;
  // Mean normal stress per wall (area weighted), scaled by the mean barrel normal stress.
  // (barrel: 1 up to the smooth positive part where P_n falls to its floor, p_floor)
  double mean_pressure_barrel = 0.0;
  double mean_pressure_shaft = 0.0, mean_pressure_leading = 0.0, mean_pressure_trailing = 0.0;
  // Per wall, the axial (e_z) component of the friction on the material over the total normal
  // traction (as the DEM's friction_axial; negative holds the conveying back).
  double axial_friction_barrel = 0.0, axial_friction_shaft = 0.0;
  double axial_friction_leading = 0.0, axial_friction_trailing = 0.0;
  // Per wall, normal-force weighted means of the lateral stress ratios at the wall points,
  // K = sigma_ss / sigma_nn (s the slip direction) and K_perp = sigma_pp / sigma_nn (p = n x s),
  // sigma = P I - tau compressive positive. Barrel, shaft, leading, trailing.
  double mean_k_barrel = 0.0, mean_k_shaft = 0.0, mean_k_leading = 0.0, mean_k_trailing = 0.0;
  double mean_k_perp_barrel = 0.0, mean_k_perp_shaft = 0.0;
  double mean_k_perp_leading = 0.0, mean_k_perp_trailing = 0.0;
  // The same for E = (s_hat.D.s_hat) d_p / |s| (0 without particle_diameter_m).
  double mean_e_barrel = 0.0, mean_e_shaft = 0.0, mean_e_leading = 0.0, mean_e_trailing = 0.0;
  // The tractions on a side face theta = const of the channel, per unit mean barrel normal stress,
  // integrated over the cross-section (screwflow/core/moments.hpp; m^2 and m^3).
  SideResultants side_resultants;
  // Every wall quadrature point (3 per element edge), for profiles along the walls.
  struct WallPoint {
    int wall = 0;  // 0 shaft, 1 barrel, 2 leading flight, 3 trailing flight
    double r_m = 0.0, zeta_m = 0.0;
    double area_m2 = 0.0;          // quadrature weight of the wall area, per radian of theta
    double normal_stress = 0.0;    // P_n, scaled by the mean barrel normal stress (not clipped)
    double shear_stress = 0.0;     // |friction traction|, same scale
    double friction = 0.0;         // mu_w of the wall law at the point
    double k = 0.0, k_perp = 0.0;  // sigma_ss / sigma_nn, sigma_pp / sigma_nn
    double e = 0.0;                // (s_hat.D.s_hat) d_p / |s| (0 without particle_diameter_m)
    double axial_friction = 0.0;   // e_z component of the friction traction on the material
  };
  std::vector<WallPoint> wall_points;

  // Radial profiles at the velocity nodes, averaged over zeta, lab frame.
  std::vector<double> r_m, v_theta_m_s, v_z_m_s, v_r_m_s;
  // Fields at the velocity nodes (index j * nodes_r + i, i along r, j along zeta), lab frame.
  int nodes_r = 0, nodes_zeta = 0;
  std::vector<double> field_r_m, field_zeta_m;
  std::vector<double> field_v_r_m_s, field_v_theta_m_s, field_v_z_m_s;
  std::vector<double> field_pressure;  // scaled by the mean barrel normal stress

  int iterations = 0;          // Newton iterations in all
  int continuation_steps = 0;  // continuation steps taken
  double residual = 0.0;       // final scaled residual max-norm
  double seconds = 0.0;

  bool usable() const { return status == Status::converged; }
};

Result solve(const Options& o);

// The field's wall loads in the rigid-plug model's terms (docs/physics.md "Pressure moments"), per
// unit mean barrel normal stress: the ten wall moments of its wall normal stress P_n by its own wall
// quadrature (dzeta = dA / r on barrel and shaft, dr = dA / sqrt(r^2 + h^2) on the flights), and
// P-bar = side_resultants.pbar. Profiles: P_n at the wall quadrature points, in order along
// each wall (barrel and shaft share the zeta points, the two flights the r points).
PressureMoments wall_moments(const Options& o, const Result& r);
PressureProfiles wall_profiles(const Result& r);

}  // namespace screwflow::sheared
