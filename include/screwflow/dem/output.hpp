#pragma once
// The three result files of a DEM run, whoever produced it (screwflow dem, or an importer of
// LIGGGHTS dumps), and readers for them.
//
//   summary.json  one object: the keys of DemSummary (below), "moments" {pb0, pb1, ps0, ps1, plw0,
//                 plw1, plw2, ptw0, ptw1, ptw2, pbar} normalised so that the mean barrel pressure
//                 is 1, "friction" {barrel, shaft, flight}, "mobilised_friction" {barrel, shaft,
//                 leading, trailing}.
//   profiles.csv  r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa   (one row per radial bin)
//   walls.csv     surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples
//                 surface in {barrel, shaft, leading, trailing}; coordinate_m is zeta (axial depth
//                 below the leading flight, 0 ... p, screw frame) on barrel and shaft, r on the
//                 flights. Format and rules: screwflow/case/walls_csv.hpp.
// Every file is written atomically, summary.json last: it is the completion marker.

#include <array>
#include <string>
#include <vector>

#include "screwflow/case/case.hpp"
#include "screwflow/core/moments.hpp"
#include "screwflow/dem/measure.hpp"

namespace screwflow::dem {

struct MobilisedFriction {
  double barrel = 0, shaft = 0, leading = 0, trailing = 0;
};

struct DemSummary {
  std::string name;
  std::string producer = "screwflow-dem";  // or e.g. "liggghts"
  std::string status = "completed";        // completed, interrupted, failed
  std::string message;
  double pitch_ratio = 0;  // p / D_b
  Friction friction;       // wall friction of the case (barrel, shaft, flight)
  double particle_friction = 0;
  bool gravity = false;
  double speed_rad_s = 0;
  unsigned long long seed = 0;
  long long particles = 0;
  long long steps = 0;  // all phases
  double time_step_s = 0;
  double scaled_axial_velocity = 0;
  double scaled_axial_velocity_stderr = 0;
  std::vector<double>
      scaled_axial_velocity_blocks;  // block means in time order (optional in files)
  double predicted_frictionless_scaled_axial_velocity = 0;  // pi x / (x^2 + pi^2), x = p / D_b
  double phi_b_deg = 0;
  double solid_fraction = 0;
  PressureMoments moments;  // normalised: mean barrel pressure = 1
  double mean_barrel_pressure_pa = 0;
  double mean_pressure_pa = 0;
  MobilisedFriction mobilised_friction;
  // Per wall over its normal force: the friction's magnitude, its axial component and the axial
  // component of its part against the particles' motion (WallProfile; optional in files: 0).
  MobilisedFriction friction_magnitude, friction_axial, friction_axial_along_motion;
  bool has_friction_components = false;  // the three above were measured (written only then)
  long long samples = 0;
  double particle_steps_per_second = 0;
  int threads = 1;
  double wall_seconds = 0;
};

// Fills the measured parts of a summary (V_a, phi_b, moments, mobilised friction, ...) from fields.
void fill_summary(DemSummary& s, const MeasuredFields& f);

// Fills the case parts of a summary (name, pitch ratio, friction, gravity, speed, seed).
void fill_summary(DemSummary& s, const CaseSpec& c);

// Writes dir/profiles.csv, dir/walls.csv and last dir/summary.json (creating dir). Throws
// std::runtime_error naming the path when a file cannot be written.
void write_dem_files(const std::string& dir, const DemSummary& s, const MeasuredFields& f);

// Readers. Throw InputError for a missing or unreadable file, std::runtime_error naming the file and
// the problem for a malformed summary.json or profiles.csv (a key missing, a bad number); walls.csv
// is read by the one walls.csv reader (screwflow/case/walls_csv.hpp), so every broken rule of it is
// an InputError.
DemSummary read_dem_summary(const std::string& dir);  // dir/summary.json

struct WallRow {
  Surface surface = Surface::barrel;
  WallBin bin;
};
std::vector<WallRow> read_dem_walls(const std::string& dir);       // dir/walls.csv, in file order
std::vector<RadialBin> read_dem_profiles(const std::string& dir);  // dir/profiles.csv

// Surface from its name in walls.csv; throws std::invalid_argument for another name.
Surface surface_from_string(const std::string& name);

// The radial profile (the rows of profiles.csv) as a VTK XML rectilinear grid (.vtr): one cell per
// radial bin along x = r over [r_s, r_b] (bin edges as coordinates), y = z = 0; cell data r_m,
// solid_fraction, v_r_m_s, v_theta_m_s, v_z_m_s, pressure_pa, sigma_theta_theta_pa (ASCII, 17
// significant digits). Written atomically; throws std::runtime_error when it cannot be.
void write_profiles_vtr(const std::string& path, const Geometry& g, const MeasuredFields& f);

// The (r, zeta) maps (MeasuredFields::map, the rows of fields.csv) as a VTK XML rectilinear grid:
// one cell per bin, x = r over [r_s, r_b], y = zeta over [t/2, p - t/2] (the screw frame's depth
// below the leading flight), z = 0; cell data named as the columns of fields.csv. Nothing is
// written when there is no map. Written atomically; throws std::runtime_error when it cannot be.
void write_fields_vtr(const std::string& path, const Geometry& g, const MeasuredFields& f);

// What the rigid-plug model predicts for the radial profiles (screwflow solve of the same case):
// a uniform solid fraction nu, a uniform axial velocity V_a, a rigid rotation v_theta = Omega r,
// and, when the closure gives a pressure shape, the mean of the flight pressures (P_lw + P_tw) / 2
// at r_m (Pa: the model's shape, normalised to a mean barrel pressure of 1, times the DEM's
// measured mean barrel pressure; the model sets no level of its own).
struct ProfilePrediction {
  std::string label;  // e.g. "rigid plug (isotropic, converged)"
  double solid_fraction = 0;
  double axial_velocity_m_s = 0;
  double plug_angular_velocity_rad_s = 0;
  std::vector<double> r_m, pressure_pa;
};

// A self-contained gnuplot script (inline data) drawing solid fraction, V_z, V_theta and pressure
// against r (four panels, DEM bins as points, the prediction as lines when given) to output_path
// with terminal "svg", "png" or "pdf" (cairo).
std::string profile_plot_script(const std::string& title, const Geometry& g,
                                const std::vector<RadialBin>& profile,
                                const ProfilePrediction* prediction, const std::string& terminal,
                                const std::string& output_path);

}  // namespace screwflow::dem
