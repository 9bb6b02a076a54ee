#pragma once
// Import of a LIGGGHTS run of an exported deck (issue 7): the same summary.json / profiles.csv /
// walls.csv as `screwflow dem`.
//
// What is measured, and from what (all averaged over the particle snapshots of the averaging phase,
// i.e. dumps with step >= average_start_step of screwflow_export.json):
// - particles, solid fraction: count and sum of sphere volumes of each snapshot / free volume.
// - V_a / (omega r_b): mass-weighted mean v_z of each snapshot, standard error from block averages.
// - radial profiles: bins r_s..r_b (dem.radial_bins); solid fraction by centre over the free volume
// of
//   the bin (flight slab removed), mass-weighted v_z and v_theta, pressure = one third of the trace
//   of the particle-particle contact virial (compute stress/atom pair) plus the kinetic part
//   (velocity fluctuations about the bin mean), over the free bin volume. Wall contacts are not in
//   the virial.
// - phi_b = atan(v_z / v_theta) of the outermost bin.
// - barrel: exact, from each particle's barrel force (fix wall/gran store_force): normal = -F .
// e_r,
//   shear = the tangential force along the particle's slip at its contact point (spin included).
// - shaft and flights: from the per-triangle normal and shear stresses of fix mesh/surface/stress
//   (dump mesh/vtk), area-weighted per bin. The flight faces are told apart by the helical phase of
//   the triangle centroid in the frame of the screw; the tip triangles are not part of P_lw, P_tw.
//   LIGGGHTS gives the shear magnitude only, so the shear there (and its mobilised friction) is
//   |tau|, not tau along the slip: an upper bound that is equal for sliding contacts.
// - zeta (barrel, shaft) is the axial depth below the mid-surface of the leading flight, in [0, p].
// - moments: sums over the bins (Pb_k = sum zeta^k P_b dzeta, Plw_k = sum r^k P_lw dr, ...);
//   pbar = (1 / 2 pi) sum_i sigma_theta_theta,i V_i / r_i from the contact virial only.
// What cannot be reconstructed from the dumps: tangential spring history, per-contact forces,
// the wall contributions to the bulk stress, and any quantity between snapshots.

#include <string>
#include <vector>

#include "screwflow/case.hpp"

namespace screwflow::liggghts {

struct WallBinOut {
  double coordinate_m = 0;
  double pressure_pa = 0;
  double pressure_stderr_pa = 0;
  double shear_pa = 0;
  long long samples = 0;  // contacts (barrel) or loaded triangles (mesh) over all snapshots
};

struct WallOut {
  std::vector<WallBinOut> bins;
  double mean_normal_pa = 0;
  double mean_shear_pa = 0;
  double mobilised_friction = 0;
};

struct RadialOut {
  double r_m = 0, solid_fraction = 0, v_z_m_s = 0, v_theta_m_s = 0, pressure_pa = 0;
};

struct ImportResult {
  long long particles = 0;           // in the last snapshot
  long long particles_exported = 0;  // in the deck
  long long snapshots = 0;
  long long steps = 0;  // all phases
  double time_step_s = 0;
  double solid_fraction = 0;  // mean over snapshots
  double solid_fraction_exported = 0;
  double scaled_axial_velocity = 0, scaled_axial_velocity_stderr = 0;
  double phi_b_deg = 0;
  std::vector<RadialOut> profile;
  WallOut barrel, shaft, leading, trailing;
  double pb0 = 0, pb1 = 0, ps0 = 0, ps1 = 0, plw0 = 0, plw1 = 0, plw2 = 0, ptw0 = 0, ptw1 = 0,
         ptw2 = 0, pbar = 0;
  double mean_barrel_pressure_pa = 0;
  double particle_steps_per_second = 0;           // over every run of the log (all ranks together)
  double rotating_particle_steps_per_second = 0;  // over the rotating phases only
  int ranks = 0;
  double mesh_phase_error_m = 0;    // max |s - (+-t/2)| of flight face centroids: checks the phase
  double flight_axial_force_n = 0;  // mean f_flight[3] (fix print)
  double flight_axial_force_from_mesh_n = 0;  // sum of per-triangle normal stress x area x n_z
};

// Reads DIR (screwflow_export.json, post/*.dump, post/screw_*.vtk, post/flight_force.txt,
// log.screwflow). Throws InputError for a missing or inconsistent run, std::runtime_error for I/O.
ImportResult import_liggghts(const CaseSpec& c, const std::string& dir);

// Writes dir/summary.json, dir/profiles.csv and dir/walls.csv atomically.
void write_import_outputs(const CaseSpec& c, const ImportResult& r, const std::string& dir);

}  // namespace screwflow::liggghts
