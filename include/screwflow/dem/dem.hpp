#pragma once
// The reference DEM of screwflow: one pitch of the conveyor, particle by particle.
//
// run_dem() takes a CaseSpec (geometry, friction, material, speed and its [dem] section) and
// returns a DemResult: the measured kinematics (V_a, phi_b), radial profiles, wall tractions in the
// frame of the screw and their moments as the model's PressureMoments. The contact law and the
// walls are defined in src/dem/contact.hpp and src/dem/walls.hpp; every measured quantity in
// screwflow/dem/measure.hpp.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "screwflow/case/case.hpp"
#include "screwflow/core/moments.hpp"
#include "screwflow/dem/contact.hpp"
#include "screwflow/dem/measure.hpp"
#include "screwflow/dem/output.hpp"

namespace screwflow::dem {

// The contact parameters after the scaled forms of the case have been resolved.
//   m      = rho_p pi d_p^3 / 6, the mass of a sphere of the mean diameter d_p;
//   k_n    = dem.normal_stiffness (N/m), or K m g / d_p with K = dem.normal_stiffness_mg_over_d and
//            g = dem.gravity_acceleration (used as a scale even when gravity is off);
//   k_t    = dem.tangential_stiffness_ratio * k_n;
//   gamma_n= dem.normal_damping (N s/m, the same for every pair and for walls, as LIGGGHTS'
//            absolute_damping on), or from the restitution e of a d_p-d_p pair (m_eff = m / 2):
//            e = exp(-gamma_n t_c / (2 m_eff)),  t_c = pi / sqrt(k_n / m_eff - (gamma_n / (2
//            m_eff))^2), i.e. gamma_n = -2 ln(e) sqrt(m_eff k_n) / sqrt(pi^2 + ln(e)^2). When
//            neither is given, e is the restitution of the paper's gamma_n = 317 m sqrt(g / d_p) at
//            K = 1e6 (e = 0.4856), so the paper's damping ratio is kept at any stiffness;
//   gamma_t= dem.tangential_damping_ratio * gamma_n;
//   dt     = dem.time_step, or dem.time_step_fraction * t_c.
struct ContactParameters {
  double reference_mass_kg = 0;         // m
  double normal_stiffness_n_m = 0;      // k_n
  double tangential_stiffness_n_m = 0;  // k_t
  double normal_damping_n_s_m = 0;      // gamma_n
  double tangential_damping_n_s_m = 0;  // gamma_t
  double restitution = 0;               // e of a d_p-d_p pair
  double contact_time_s = 0;            // t_c of a d_p-d_p pair
  double time_step_s = 0;               // dt
  double particle_friction = 0;         // mu particle-particle
  double barrel_friction = 0;           // mu particle-barrel ([friction] barrel)
  double shaft_friction = 0;            // [friction] shaft
  double flight_friction = 0;           // [friction] flight
};

// Resolves and checks the DEM parameters of a case. Throws InputError (file, key, value, rule).
ContactParameters contact_parameters(const CaseSpec& c);

// The contact law (screwflow/dem/contact.hpp) of these parameters with Coulomb coefficient mu.
ContactLaw contact_law(const ContactParameters& k, double mu);

// A stable hash of everything in the case that changes the simulation (geometry, material,
// friction, speed, [dem]) and of the checkpoint format version; a checkpoint carries it.
std::uint64_t case_hash(const CaseSpec& c);

struct Progress {
  const char* phase = "";  // fill, settle, startup, average
  long long step = 0;      // steps done (all phases)
  long long total_steps = 0;
  double elapsed_s = 0;  // wall clock of this process
  double eta_s = 0;      // estimated wall clock to the end
  double particle_steps_per_second = 0;
};

// The most particles one run may hold (one pitch filled to dem.solid_fraction_target); a case
// that needs more is bad input, refused before anything is allocated.
inline constexpr long long kMaxParticles = 5'000'000;

// The largest thread count a run accepts (--threads, dem.threads).
inline constexpr int kMaxThreads = 1024;

// What a run will do, known before it starts (RunOptions::on_plan).
struct RunPlan {
  long long particles = 0;
  long long total_steps = 0;  // all phases
  long long first_step = 0;   // 0, or the step of the checkpoint resumed from
  long long steps_per_turn = 0;
  double time_step_s = 0;
  int threads = 1;
};

struct RunOptions {
  int threads = 0;          // 0: dem.threads, and if that is 0 the OpenMP default; on --resume, the
                            // checkpoint's count (another count is bad input: the trajectory
                            // would not be bit-identical)
  std::string output_dir;   // where checkpoint.bin and vtk/ go; empty: no files at all. An
                            // output_dir/summary.json (the completion marker) is removed at the
                            // start, after a checkpoint to resume has been read and checked
  std::string resume_from;  // a checkpoint file (or its directory) to continue from; empty: fresh
  int vtk_every = 0;        // VTK XML frames in output_dir/vtk every N steps (0: never), and one
                            // at step 0 of a fresh run (src/dem/vtk.hpp lists the files)
  int dump_lammps_every = 0;  // LAMMPS dump custom text in output_dir/lammps every N steps (0:
                              // never), and at step 0 of a fresh run
  double checkpoint_every_s = 120;  // wall-clock seconds between periodic checkpoints (<= 0: never)
  long long stop_after_steps = -1;  // stop (as if interrupted, with a checkpoint) after this many
                                    // steps in total; -1: run to the end. For tests of --resume.
  std::function<bool()> stop_requested;           // polled every step: true = checkpoint, return
  std::function<void(const Progress&)> progress;  // called about once a second
  // Called once the particle count and the steps are known (a checkpoint to resume read and
  // checked), before the particles are built or any file is written; returning false ends the run
  // there (a dry run: status interrupted, no fields).
  std::function<bool(const RunPlan&)> on_plan;
};

enum class RunStatus {
  completed,    // every phase ran; the fields are averages over dem.turns_average turns
  interrupted,  // stopped on request (signal, stop_after_steps) after writing a checkpoint
  failed,       // the run blew up (overlap, escape or energy growth); see message
};
const char* to_string(RunStatus s);

struct DemResult {
  RunStatus status = RunStatus::completed;
  std::string message;
  ContactParameters contact;
  std::uint64_t case_hash = 0;
  long long steps_per_turn = 0;
  double simulated_time_s = 0;
  long long escaped = 0;         // particles found outside the free space (must be 0)
  double max_overlap_ratio = 0;  // largest overlap / (smaller diameter) seen during rotation
  DemSummary summary;            // what summary.json holds
  MeasuredFields fields;         // what profiles.csv and walls.csv hold
};

// Runs the DEM (fresh or resumed). Throws InputError for a bad case, more than kMaxParticles
// particles, or a checkpoint that is missing, corrupt, truncated, of another case, version or
// thread count; std::runtime_error when a file cannot be written. A blow-up is a result with
// status failed and a message.
DemResult run_dem(const CaseSpec& c, const RunOptions& options);

// Writes dir/profiles.csv, dir/walls.csv and then dir/summary.json, each atomically: summary.json
// is the completion marker (a directory without it holds an unfinished or failed-to-write run).
void write_dem_outputs(const DemResult& r, const std::string& dir);

}  // namespace screwflow::dem
