#pragma once
// DEM rheometry of a case's particles: the steady friction coefficient mu = tau / P and the solid
// fraction phi against the inertial number I = gamma_dot d_p / sqrt(P / rho_p) in a periodic
// simple-shear cell, and the slip limit of the same bulk on a flat wall.
//
// Shear cell (run_shear_point): Lx x Ly x Lz, periodic in x (flow) and z (vorticity), Lees-Edwards
// in y (gradient): the image of a particle across y = Ly is shifted by +Delta(t) = int gamma_dot Ly
// dt in x and moves at +gamma_dot Ly (Lees and Edwards 1972). The height Ly follows the imposed
// normal stress P with a first-order (overdamped) law applied as an affine scaling of every y,
//   d ln Ly / dt = (Pi_yy - P) d_p / (S k_n dt),  S = kBarostatSteps,
// i.e. each step strains the cell by the stress excess over S times the contact modulus k_n / d_p:
// the affine uniaxial modulus of the packing is about 3 z phi k_n / (5 pi d_p) ~ 0.6 k_n / d_p, so
// the loop gain per step is about 0.6 / S (stable), and a collisional excess of order P relaxes
// within about S k_n / (P d_p) steps. It is an overdamped form of the pressure-controlled wall of
// da Cruz et al., Phys. Rev. E 72, 021309 (2005).
// Particles: the case's size mix, density, contact law (src/dem/contact.hpp, resolved by
// dem::contact_parameters), time step. The stress is the virial over the cell volume V (compression
// positive):  Pi_ab = (1/V) [ sum_contacts f_a l_b + sum_i m_i v'_a v'_b ], f the force on i from j,
// l = x_i - x_j (nearest image), v' = v - gamma_dot (y - Ly/2) e_x the peculiar velocity;
// tau = -Pi_xy, P = Pi_yy (the normal stress on the shear plane, the one imposed), mu = tau / P.
// Protocol: a random lattice start grown frictionless at fixed volume to solid fraction
// kStartSolidFraction, then sheared at the imposed gamma_dot = I sqrt(P / rho_p) / d_p; the first
// transient_strain (default 1) is discarded, longer when the barostat is slow (stiff particles at
// high I: CellResult::transient_strain), the average is over average_strain (strain units).
//
// Wall cell (run_wall_point): periodic in x and z; a flat wall at y = 0 with the particle-wall law
// (the DEM's wall law with the given friction), a rough top made of the particles that were in the
// top layer of the grown packing, frozen and moving rigidly at V in x, its height following the
// imposed normal stress with the same barostat. It measures the wall shear and normal stress (the
// force on the flat wall over its area), the velocity profile in bins of d_p from the wall and the
// slip velocity (mean x velocity of the particles touching the wall and mean sliding velocity of
// their contact points).
//
// Lateral stress (CellOptions::lateral): the wall cell's stress is the virial over Lx Lz h (h the
// force-weighted height of the top's particles that touch mobile ones; the flat wall's contacts
// counted with the branch from the contact point to the centre; then sigma_yy = the wall normal
// stress in a steady state by the virial theorem of the mobile particles), the kinetic part about
// the mean velocity of each layer. Uncontrolled (Lateral::none) the periods Lx, Lz keep the
// grown packing's and sigma_xx, sigma_zz are what the shear leaves (reported as K, K_perp). With
// Lateral::slip (transverse) a second overdamped barostat scales x (z) of every particle, the
// frozen top included, and the period, so that the mean sigma_xx (sigma_zz) is lateral_ratio P:
//   d ln L / dt = (sigma_aa - K P) d_p / (S k_n dt),  |d ln L / dt| <= c V / H,
// c = CellOptions::lateral_rate_cap (default kLateralRateCap).
// The cap bounds a bulk that cannot carry K P (Rankine: a cohesionless bulk of friction angle phi
// carries sigma_xx / sigma_yy only within [(1 - sin phi) / (1 + sin phi), (1 + sin phi) /
// (1 - sin phi)]): it then yields and flows at the capped rate, the measured K is what it carries
// there, and CellResult::lateral_strain says how far the period moved over the average.

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "screwflow/case/case.hpp"
#include "screwflow/dem/dem.hpp"

namespace screwflow::rheometry {

inline constexpr double kBarostatSteps = 5.0;
inline constexpr double kStartSolidFraction = 0.60;
// Largest lateral strain rate of the wall cell's lateral barostat, in units of V / H.
inline constexpr double kLateralRateCap = 0.05;

// The wall cell's lateral stress: uncontrolled, or sigma_xx (slip direction) or sigma_zz
// (transverse) held at CellOptions::lateral_ratio times the imposed normal stress.
enum class Lateral { none, slip, transverse };
const char* to_string(Lateral l);
// "none", "slip" or "transverse"; anything else is InputError(source, key, text, rule).
Lateral lateral_from_string(const std::string& text, const std::string& source,
                            const std::string& key);

// The DEM's run status: completed; interrupted (stop requested: the point is not measured); failed
// (blew up: overlap above 20 % of a diameter, NaN, or the cell collapsed; see the message).
using RunStatus = dem::RunStatus;
using dem::to_string;

struct CellOptions {
  int particles = 300;
  double pressure_pa = 0;         // imposed normal stress P; 0: kDefaultStiffnessNumber
  double inertial_number = 1e-2;  // imposed I (sets gamma_dot, or the top wall speed)
  double transient_strain = 1.0;  // discarded
  double average_strain = 2.0;    // averaged
  double aspect_y = 1.0;          // Ly / Lx at the start (Lz = Lx)
  std::uint64_t seed = 1;
  int slabs = 0;                    // > 0: stress and velocity in this many slabs across y
  double wall_friction = 0;         // wall cell: particle-wall Coulomb coefficient
  Lateral lateral = Lateral::none;  // wall cell: lateral stress control
  double lateral_ratio = 1.0;       // imposed K = sigma_aa / P, in [0.1, 10]
  double lateral_rate_cap = kLateralRateCap;  // in units of V / H, in (0, 1]
  std::function<bool()> stop_requested;       // polled about every 1000 steps
  std::function<void(double strain_done, double strain_total)> progress;  // about every 2 s
};

// P = k_n / (d_p kappa) when CellOptions::pressure_pa is 0: the stiffness number kappa = k_n / (P
// d_p) of the measurement (overlaps about 1 / kappa of a diameter).
inline constexpr double kDefaultStiffnessNumber = 1000.0;
// The stiffness numbers a cell may be run at: below 10 the overlaps are not small against a
// diameter; above 1e7 a unit of strain takes millions of steps.
inline constexpr double kMinStiffnessNumber = 10.0;
inline constexpr double kMaxStiffnessNumber = 1e7;
// The most time steps of one cell (1e10 steps of a 500-particle cell are weeks of CPU): a cell
// that would take more fails at once (run_shear_point, run_wall_point), and the command line
// refuses such options before any cell runs.
inline constexpr double kMaxCellSteps = 1e10;

struct CellResult {
  RunStatus status = RunStatus::completed;
  std::string message;
  int particles = 0;
  double pressure_pa = 0;                           // imposed
  double shear_rate_s = 0;                          // gamma_dot (wall cell: the nominal V / H)
  double cell_x_m = 0, cell_y_m = 0, cell_z_m = 0;  // Lx, mean Ly (or H), Lz
  long long steps = 0;
  double cpu_seconds = 0;
  // Averages over the averaging window, with the standard error of 8 blocks of it.
  double inertial_number = 0, inertial_number_se = 0;  // with the measured mean P
  double mu = 0, mu_se = 0;                            // tau / P
  double phi = 0, phi_se = 0;                          // solid fraction
  double normal_stress_pa = 0, normal_stress_se = 0;   // Pi_yy (shear cell) or the wall's
  double shear_stress_pa = 0;                          // tau
  double mean_pressure_pa = 0;                         // trace / 3
  double kinetic_fraction = 0;                         // kinetic part of Pi_yy
  double max_overlap_ratio = 0;
  // Strain discarded: the larger of CellOptions::transient_strain and 0.2 barostat strains
  // S kappa gamma_dot dt (shear.cpp: the strain over which the barostat relaxes a stress excess).
  double transient_strain = 0;
  // slabs > 0: per slab (bottom to top) the shear stress and mean x velocity.
  std::vector<double> slab_shear_stress_pa, slab_shear_stress_se, slab_velocity_m_s;
  // Wall cell only.
  double wall_mu = 0, wall_mu_se = 0;  // wall shear / wall normal stress
  double slip_velocity_m_s = 0;        // mean x velocity of the particles touching the wall
  double sliding_velocity_m_s = 0;     // mean |contact-point velocity| of the wall contacts
  double top_velocity_m_s = 0;         // V
  double bulk_shear_rate_s = 0;        // slope of u_x(y) over the middle half of the height
  std::vector<double> profile_y_d, profile_u_m_s;  // u_x in bins of d_p from the wall
  // Wall cell: the mean stress of the cell (see Lateral above), the lateral ratios to the wall
  // normal stress with their block errors, and ln(L_end / L_start) of the controlled period over
  // the average (0 when uncontrolled); cell_x_m, cell_z_m are then the mean periods.
  double stress_xx_pa = 0, stress_yy_pa = 0, stress_zz_pa = 0;
  double slip_ratio = 0, slip_ratio_se = 0;              // K = sigma_xx / wall normal stress
  double transverse_ratio = 0, transverse_ratio_se = 0;  // K_perp = sigma_zz / wall normal
  double lateral_strain = 0;
};

// One simple-shear point (Lees-Edwards). Throws InputError for a bad case or option.
CellResult run_shear_point(const CaseSpec& c, const CellOptions& o);
// One wall-shear point against a flat wall of friction o.wall_friction.
CellResult run_wall_point(const CaseSpec& c, const CellOptions& o);

// mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I) (GDR MiDi 2004; Jop, Forterre and Pouliquen 2006),
// weighted least squares (weights 1 / se^2) by Levenberg-Marquardt on Eigen, parameters mu_s,
// mu_2 - mu_s and ln I_0. Standard errors from the covariance (J^T W J)^-1 at the optimum; chi2 =
// sum ((mu_i - fit) / se_i)^2 over dof = n - 3. It needs kMinMuFitPoints distinct inertial numbers
// (three parameters and at least one degree of freedom: with three the curve passes through every
// point, chi2 = 0 and the standard errors mean nothing); with fewer it is not fitted (ok false, a
// message saying so, no values) and rheology.toml holds no mu_s, mu_2, I_0.
inline constexpr int kMinMuFitPoints = 4;
struct Fit {
  bool ok = false;
  std::string message;
  std::vector<double> value, se;  // mu(I): mu_s, mu_2, I_0; phi(I): phi_0, b
  double chi2 = 0;
  int dof = 0;
  double rms_residual = 0;  // unweighted
};
struct Point {
  double inertial_number = 0;
  double value = 0, se = 0;
};
Fit fit_mu_of_i(const std::vector<Point>& pts);
// phi(I) = phi_0 - b I, weighted linear least squares.
Fit fit_phi_of_i(const std::vector<Point>& pts);

// One finished (point, replica): a row of points.csv.
struct Row {
  std::string kind = "bulk";  // "bulk" (shear cell) or "wall" (wall cell)
  std::string surface;        // wall: barrel, shaft or flight
  double wall_friction = 0;
  double target_inertial_number = 0;
  int replica = 0;
  std::uint64_t seed = 0;
  Lateral lateral = Lateral::none;  // wall: the lateral control and its imposed K
  double lateral_target = 0;
  CellResult r;
};
// The seed of a replica: a different random packing for every (kind, point, replica).
std::uint64_t replica_seed(std::uint64_t case_seed, const std::string& kind, double inertial_number,
                           int replica);
std::string csv_header();
std::string csv_row(const Row& row);
// Reads points.csv back (for --resume; also the files written before the lateral columns were
// added). Throws InputError naming path, line and column.
std::vector<Row> parse_csv(const std::string& text, const std::string& path);

// The replicas of one point: means, and standard errors: the larger of the replica scatter
// s / sqrt(n) (n >= 2) and the block standard errors of the runs combined, sqrt(sum se_i^2) / n.
struct PointSummary {
  double target_inertial_number = 0;
  int replicas = 0;
  double inertial_number = 0, inertial_number_se = 0;
  double mu = 0, mu_se = 0, phi = 0, phi_se = 0;
  double slip_velocity_m_s = 0, sliding_velocity_m_s = 0, bulk_shear_rate_s = 0,
         top_velocity_m_s = 0;
  std::vector<double> profile_y_d, profile_u_m_s;  // first replica's
  Lateral lateral = Lateral::none;
  double lateral_target = 0;
  double slip_ratio = 0, slip_ratio_se = 0, transverse_ratio = 0, transverse_ratio_se = 0;
  double lateral_strain = 0;
};
// One imposed lateral ratio on one wall: its points (one per wall inertial number) and their
// inverse-variance means.
struct LateralSummary {
  Lateral lateral = Lateral::slip;
  double target = 0;
  std::vector<PointSummary> points;
  double slip_limit = 0, slip_limit_se = 0;
  double slip_ratio = 0, slip_ratio_se = 0, transverse_ratio = 0, transverse_ratio_se = 0;
  double speed_ratio = 0;     // mean over the points of wall-layer speed / V
  double lateral_strain = 0;  // largest |ln(L_end / L_start)| over the points' replicas' means
};
// Inverse-variance mean (weights 1 / se^2) and its standard error; unweighted when an se is 0.
std::pair<double, double> weighted_mean(const std::vector<std::pair<double, double>>& values);
struct WallSummary {
  std::string surface;
  double friction = 0;
  bool simulated = false;  // false: frictionless wall, slip limit 0 exactly
  std::vector<PointSummary> points;
  double slip_limit = 0, slip_limit_se = 0;  // replica-weighted mean of wall_mu over its points
  // The uncontrolled cells' K and K_perp (inverse-variance means over the points).
  double natural_slip_ratio = 0, natural_slip_ratio_se = 0;
  double natural_transverse_ratio = 0, natural_transverse_ratio_se = 0;
  std::vector<LateralSummary> lateral;  // the imposed ratios, ascending
};
struct Summary {
  std::vector<PointSummary> bulk;
  Fit mu, phi;
  std::vector<WallSummary> walls;
  double cpu_seconds = 0;
};
PointSummary summarize_point(const std::vector<const Row*>& replicas);

struct Protocol {
  double pressure_pa = 0;
  double stiffness_number = 0;                             // k_n / (P d_p)
  double wall_pressure_pa = 0, wall_stiffness_number = 0;  // of the wall cells
  double wall_lateral_rate_cap = kLateralRateCap;          // V / H
  int particles = 0, wall_particles = 0, replicas = 0;
  double transient_strain = 0, average_strain = 0;
};
// rheology.toml: the fits and wall slip limits with standard errors, the particle parameters, the
// protocol, the screwflow version and commit.
std::string rheology_toml(const CaseSpec& c, const Protocol& p, const Summary& s);
// A self-contained gnuplot script (data inline) drawing mu(I) and phi(I) with error bars and the
// fits into out_path with the given terminal (e.g. "pngcairo size 900,420").
std::string gnuplot_script(const Summary& s, const std::string& terminal,
                           const std::string& out_path);
}  // namespace screwflow::rheometry
