// run_dem(): filling, rotation and measurement of one pitch, with checkpoints (see dem.hpp).
//
// Phases, by the global step index k (steps done so far):
//   grow     [0, G)            radius scale s0 -> 1 linearly, no gravity, screw at rest
//   settle   [G, G + S)        full size; gravity on if dem.gravity; screw at rest
//   startup  next round(dem.turns_startup * n_turn) steps, the screw turning at omega
//   average  next round(dem.turns_average * n_turn) steps, sampled every n_turn / 200 steps
// with G = 100 and S = 50 contact times, n_turn = ceil(2 pi / (omega dt0)) and the time step
// reduced to dt = 2 pi / (omega n_turn) <= dt0 so that a turn is a whole number of steps.
//
// run_dem() is a phase runner: it checks the case and plans the schedule, opens a checkpoint to
// resume from (run_checkpoint.cpp), builds the system, prepares the output directory and frames
// (run_output.cpp), then runs the phases in order, each step's state set from its index alone (so
// that a resumed run does the same), and reduces the measurement to the result.

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <stdexcept>

#include "fill.hpp"
#include "run_steps.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "version.hpp"

namespace screwflow::dem {

const char* to_string(RunStatus s) {
  switch (s) {
    case RunStatus::completed:
      return "completed";
    case RunStatus::interrupted:
      return "interrupted";
    case RunStatus::failed:
      return "failed";
  }
  return "?";
}

namespace {

using run_detail::CheckpointHeader;
using run_detail::Phase;
using run_detail::Resume;
using run_detail::Schedule;

// Overlap / smaller diameter that counts as a blow-up. Soft (k_n = 1e4 m g / d_p), jammed packings
// with screw friction reach 0.2 d transiently without any instability; a real blow-up grows past
// 0.5.
constexpr double kMaxOverlapRatio = 0.5;
// Overlap / d_p of the elastic energy scale of the blow-up test (see kinetic_energy_scale).
constexpr double kExpectedOverlapRatio = 0.01;

using Clock = std::chrono::steady_clock;

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// The schedule of the case: a whole number of steps per turn, the phases' lengths, the sampling.
// The counts are checked before they are cast (the CLI's own check is not the only caller's): at
// most kMaxDemStepsPerTurn steps a turn, kMaxDemStepsPerContact a contact time and turns in
// [0, 1000] keep every count below 1e14, far inside a long long.
Schedule make_schedule(const CaseSpec& c, const ContactParameters& k, double omega) {
  check_dem_step_counts(c, k.time_step_s, k.contact_time_s);
  const auto turns = [&](const char* key, double v, bool zero_ok) {
    if (!(v <= 1000 && (zero_ok ? v >= 0 : v > 0)))
      throw InputError(
          c.source, key, num(v),
          std::string("must be a number of turns in ") + (zero_ok ? "[0" : "(0") + ", 1000]");
  };
  turns("dem.turns_startup", c.dem.turns_startup, true);
  turns("dem.turns_average", c.dem.turns_average, false);
  Schedule sch;
  sch.steps_per_turn = static_cast<long long>(std::ceil(2.0 * kPi / (omega * k.time_step_s)));
  const double dt = 2.0 * kPi / (omega * static_cast<double>(sch.steps_per_turn));
  const long long tc_steps = std::max(1LL, std::llround(k.contact_time_s / dt));
  sch.grow = 100 * tc_steps;
  sch.settle = 50 * tc_steps;
  const double spt = static_cast<double>(sch.steps_per_turn);
  sch.startup = std::llround(c.dem.turns_startup * spt);
  sch.average = std::llround(c.dem.turns_average * spt);
  sch.sample_every = std::max(1LL, sch.steps_per_turn / 200);
  sch.samples = sch.average / sch.sample_every;
  sch.blocks = std::max(2, static_cast<int>(std::lround(4.0 * c.dem.turns_average)));
  // A turn of fewer than 200 steps has fewer samples than the 1/200-turn rule gives: a screw too
  // fast for the time step (1e308 rad/s turned it in one step) is named as such, not the turns.
  if (sch.samples < sch.blocks && sch.steps_per_turn < 200)
    throw InputError(c.source, "operation.speed", num(omega) + " rad/s",
                     "turns the screw in " + std::to_string(sch.steps_per_turn) +
                         " time step(s) of " + num(k.time_step_s) + " s, which gives " +
                         std::to_string(sch.samples) +
                         " sample(s) over dem.turns_average = " + num(c.dem.turns_average) +
                         " turns; at least " + std::to_string(sch.blocks) +
                         " are needed for an error estimate: a slower screw, a shorter time "
                         "step or more turns");
  if (sch.samples < sch.blocks)
    throw InputError(c.source, "dem.turns_average", num(c.dem.turns_average),
                     "gives " + std::to_string(sch.samples) + " sample(s) (one every 1/200 turn, " +
                         std::to_string(sch.sample_every) + " steps); at least " +
                         std::to_string(sch.blocks) + " are needed for an error estimate");
  return sch;
}

// A geometry too large for its pitch volume to be a number (pi r_b^2 p overflows: a barrel of
// 1e308 m gave "-nan particles") is bad input naming the larger of barrel diameter and pitch; a
// finite volume with too many particles is refused by the fill, naming dem.particle_diameter.
void check_fill_size(const CaseSpec& c) {
  const Geometry& g = c.geometry;
  const bool barrel = g.barrel_radius_m * 2 >= g.pitch_m;
  const double volume = kPi * g.barrel_radius_m * g.barrel_radius_m * g.pitch_m;
  if (!std::isfinite(volume))
    throw InputError(c.source, barrel ? "geometry.barrel_diameter" : "geometry.pitch",
                     num(barrel ? 2 * g.barrel_radius_m : g.pitch_m),
                     "gives an infinite pitch volume pi r_b^2 p (m^3): the DEM fills one pitch "
                     "with at most " +
                         std::to_string(kMaxParticles) + " particles");
}

MeasureOptions measure_options(const CaseSpec& c, const Schedule& sch, double omega) {
  MeasureOptions mo;
  mo.radial_bins = c.dem.radial_bins;
  mo.azimuthal_bins = c.dem.azimuthal_bins;
  mo.axial_wall_bins = std::clamp(
      static_cast<int>(std::lround(c.geometry.pitch_m / c.dem.particle_diameter_m)), 4, 400);
  mo.blocks = sch.blocks;
  mo.speed_rad_s = omega;
  return mo;
}

// The particles of the fill plan, with a small random velocity (seeded by the case), at the plan's
// start radius scale.
void add_particles(System& sys, const CaseSpec& c, const ContactParameters& k,
                   const FillPlan& plan) {
  const double rho = c.material.particle_density_kg_m3;
  Rng vrng(c.dem.seed ^ 0xD1B54A32D192ED03ull);
  const double v_jitter = 1e-3 * c.dem.particle_diameter_m / k.contact_time_s;
  sys.reserve(static_cast<int>(plan.x.size()));
  for (std::size_t i = 0; i < plan.x.size(); ++i) {
    const double dd = plan.diameter_m[i];
    const int id =
        sys.add_particle(plan.x[i], plan.y[i], plan.z[i], 0.5 * dd, rho * kPi * dd * dd * dd / 6.0);
    const double v[3] = {v_jitter * (2 * vrng.uniform() - 1), v_jitter * (2 * vrng.uniform() - 1),
                         v_jitter * (2 * vrng.uniform() - 1)};
    const double wz[3] = {0, 0, 0};
    sys.set_velocity(id, v, wz);
  }
  sys.set_radius_scale(plan.start_scale);
}

// Energy scale of the blow-up test, the sum of what can set the particles moving:
//   rotational     1/2 M (omega r_b)^2  (the screw drives the material at most at omega r_b),
//   gravitational  M g r_b              (a fall through the barrel radius),
//   elastic        N 1/2 k_n delta^2    (one contact a particle at delta = 0.01 d_p, the overlap
//                                        a DEM stiffness is chosen to keep below; growing the
//                                        fill to full size releases about this much, and at the
//                                        paper's k_n = 1e6 m g / d_p and a slow screw it is by
//                                        far the largest term).
// Kinetic energy above 100 times the scale came from nowhere: the integration is unstable.
double kinetic_energy_scale(const System& sys, const CaseSpec& c, const ContactParameters& k,
                            double omega, double gmag) {
  double total_mass = 0;
  for (int i = 0; i < sys.size(); ++i) total_mass += sys.mass(i);
  const double delta_e = kExpectedOverlapRatio * c.dem.particle_diameter_m;
  const double rb = c.geometry.barrel_radius_m;
  return 0.5 * total_mass * std::pow(omega * rb, 2) + total_mass * gmag * rb +
         static_cast<double>(sys.size()) * 0.5 * k.normal_stiffness_n_m * delta_e * delta_e;
}

// The phases of a run, step by step, from a first step k0 (0, or a checkpoint's).
class PhaseRunner {
 public:
  PhaseRunner(const RunOptions& opt, const Schedule& sch, System& sys, Measurement& meas,
              std::optional<FrameWriter>& frames, DemResult& res, double start_scale, double gmag,
              double ke_ref, Clock::time_point t_start)
      : opt_(opt),
        sch_(sch),
        sys_(sys),
        meas_(meas),
        frames_(frames),
        res_(res),
        s0_(start_scale),
        gmag_(gmag),
        ke_ref_(ke_ref),
        t_start_(t_start),
        files_(!opt.output_dir.empty()),
        ck_path_(files_ ? opt.output_dir + "/checkpoint.bin" : "") {}

  // Where the run starts: step k0 with samples_taken samples, after prior_wall_s seconds of earlier
  // runs, on threads threads (the checkpoint's header).
  void start_at(long long k0, long long samples_taken, double prior_wall_s, int threads) {
    k0_ = k0;
    samples_taken_ = samples_taken;
    prior_wall_s_ = prior_wall_s;
    threads_ = threads;
  }

  // Runs the phases in order from k0 to the end, a failure or a stop; returns the steps done.
  long long run() {
    last_progress_ = last_checkpoint_ = t_loop_ = Clock::now();
    long long k = k0_;
    for (const Phase& ph : sch_.phases()) {
      for (k = std::max(k, ph.begin); k < ph.end; ++k)
        if (!step(ph, k)) return k + 1;
    }
    return k;
  }

  double loop_seconds() const {
    return std::chrono::duration<double>(Clock::now() - t_loop_).count();
  }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t_start_).count(); }

 private:
  // One step k of phase ph; false when the run ends here (failure or stop).
  bool step(const Phase& ph, long long k) {
    if (ph.growing) {
      sys_.set_radius_scale(s0_ + (1.0 - s0_) * static_cast<double>(k + 1) /
                                      static_cast<double>(sch_.grow));
      sys_.set_gravity(0, 0, 0);
    } else {
      sys_.set_radius_scale(1.0);
      sys_.set_gravity(0, -gmag_, 0);
    }
    sys_.set_rotating(ph.rotating);
    const long long ka = k - sch_.average_start();
    const bool record = ph.sampling && (ka + 1) % sch_.sample_every == 0 &&
                        (ka + 1) / sch_.sample_every <= sch_.samples;
    sys_.step(record);
    if (record) sample();

    const std::string failure = blow_up(k);
    if (ph.rotating) res_.max_overlap_ratio = std::max(res_.max_overlap_ratio, last_max_overlap_);
    if (!failure.empty()) {
      res_.status = RunStatus::failed;
      res_.message = "step " + std::to_string(k + 1) + " (" + ph.name + "): " + failure;
      return false;
    }
    if (frames_ && frames_->due(k + 1)) frames_->write(sys_, k + 1);
    const auto now = Clock::now();
    if (opt_.progress && std::chrono::duration<double>(now - last_progress_).count() >= 1.0) {
      last_progress_ = now;
      report_progress(ph, k, now);
    }
    const long long total = sch_.total();
    const bool stop_now =
        (opt_.stop_requested && opt_.stop_requested()) ||
        (opt_.stop_after_steps >= 0 && k + 1 >= opt_.stop_after_steps && k + 1 < total);
    if (stop_now) {
      checkpoint(k + 1);
      res_.status = RunStatus::interrupted;
      res_.message = "stopped at step " + std::to_string(k + 1) + " of " + std::to_string(total) +
                     (files_ ? "; checkpoint " + ck_path_ : "");
      return false;
    }
    if (files_ && opt_.checkpoint_every_s > 0 &&
        std::chrono::duration<double>(now - last_checkpoint_).count() >= opt_.checkpoint_every_s) {
      checkpoint(k + 1);
      last_checkpoint_ = Clock::now();
    }
    return true;
  }

  // One measurement sample of the system as it is after the step.
  void sample() {
    const int block = static_cast<int>(samples_taken_ * sch_.blocks / std::max(1LL, sch_.samples));
    meas_.begin_sample(sys_.screw_angle_rad(), std::min(block, sch_.blocks - 1));
    for (int i = 0; i < sys_.size(); ++i)
      meas_.add_particle(sys_.pos(i), sys_.vel(i), sys_.radius(i), sys_.mass(i));
    for (const PairRecord& r : sys_.pair_records()) {
      if (r.f[0] == 0 && r.f[1] == 0 && r.f[2] == 0) continue;
      meas_.add_pair_contact(sys_.pos(r.i), sys_.pos(r.j), r.f);
    }
    for (const WallRecord& r : sys_.wall_records())
      meas_.add_wall_contact(static_cast<Surface>(r.surface), sys_.pos(r.particle), r.c, r.f,
                             r.rel_v);
    meas_.end_sample();
    ++samples_taken_;
  }

  // Blow-up detection after step k: what went wrong, or empty.
  std::string blow_up(long long k) {
    const StepDiagnostics dg = sys_.diagnostics();
    last_max_overlap_ = dg.max_overlap_ratio;
    if (dg.max_overlap_ratio > kMaxOverlapRatio) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "overlap of %.3g diameters (limit %.2g): the time step or stiffness is unsafe",
                    dg.max_overlap_ratio, kMaxOverlapRatio);
      return buf;
    }
    if (dg.escaped > 0) {
      res_.escaped = dg.escaped;
      return std::to_string(dg.escaped) + " particle centre(s) outside the free space";
    }
    if ((k + 1) % 500 == 0) {
      const double ke = sys_.kinetic_energy();
      if (!std::isfinite(ke) || ke > 100.0 * ke_ref_ + 1e-300) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "kinetic energy %.3g J exceeds 100 times the scale %.3g J",
                      ke, ke_ref_);
        return buf;
      }
    }
    return "";
  }

  void report_progress(const Phase& ph, long long k, Clock::time_point now) const {
    Progress pr;
    pr.phase = ph.name;
    pr.step = k + 1;
    pr.total_steps = sch_.total();
    pr.elapsed_s = elapsed();
    const double loop_s = std::chrono::duration<double>(now - t_loop_).count();
    const double done = static_cast<double>(k + 1 - k0_);
    pr.eta_s = loop_s / done * static_cast<double>(sch_.total() - k - 1);
    pr.particle_steps_per_second = done * sys_.size() / std::max(loop_s, 1e-9);
    opt_.progress(pr);
  }

  void checkpoint(long long step) const {
    if (!files_) return;
    CheckpointHeader h;
    h.hash = res_.case_hash;
    h.step = step;
    h.threads = threads_;
    h.wall_seconds = prior_wall_s_ + elapsed();
    h.samples_taken = samples_taken_;
    run_detail::save_run_checkpoint(ck_path_, h, sys_, meas_);
  }

  const RunOptions& opt_;
  const Schedule& sch_;
  System& sys_;
  Measurement& meas_;
  std::optional<FrameWriter>& frames_;
  DemResult& res_;
  const double s0_;  // the fill's radius scale at step 0 (grow: s0 -> 1)
  const double gmag_, ke_ref_;
  const Clock::time_point t_start_;
  const bool files_;
  const std::string ck_path_;
  long long k0_ = 0, samples_taken_ = 0;
  double prior_wall_s_ = 0;
  int threads_ = 1;
  double last_max_overlap_ = 0;
  Clock::time_point last_progress_, last_checkpoint_, t_loop_;
};

}  // namespace

SystemConfig run_detail::system_config(const CaseSpec& c, const ContactParameters& k,
                                       const WallGeometry& w, const FillPlan& plan, double omega,
                                       double dt, int threads) {
  SystemConfig cfg;
  cfg.walls = w;
  cfg.omega_rad_s = omega;
  cfg.pair = contact_law(k, k.particle_friction);
  cfg.barrel_law = contact_law(k, k.barrel_friction);
  cfg.shaft_law = contact_law(k, k.shaft_friction);
  cfg.flight_law = contact_law(k, k.flight_friction);
  cfg.dt_s = dt;
  cfg.skin_m = 0.25 * c.dem.particle_diameter_m;  // measured best of 0.1 ... 0.4 (bench_dem)
  cfg.max_radius_m = 0.5 * plan.max_diameter_m;
  cfg.threads = threads;
  return cfg;
}

DemResult run_dem(const CaseSpec& c, const RunOptions& opt) {
  const auto t_start = Clock::now();
  validate_case(c);
  DemResult res;
  res.contact = contact_parameters(c);
  res.case_hash = case_hash(c);
  const ContactParameters& k = res.contact;
  const Geometry& g = c.geometry;
  const double omega = c.operation.speed_rad_s;
  if (!(omega > 0))
    throw InputError(c.source, "operation.speed", std::to_string(omega), "must be > 0 for the DEM");

  if (opt.threads < 0 || opt.threads > kMaxThreads)
    throw InputError("run options", "threads", std::to_string(opt.threads),
                     "must be in [0, " + std::to_string(kMaxThreads) + "]");
  const int requested_threads = opt.threads > 0 ? opt.threads : c.dem.threads;
  int threads = requested_threads > 0 ? requested_threads : omp_get_max_threads();
  threads = std::clamp(threads, 1, kMaxThreads);

  // Time step: a whole number of steps per turn.
  const Schedule sch = make_schedule(c, k, omega);
  const double dt = 2.0 * kPi / (omega * static_cast<double>(sch.steps_per_turn));
  res.steps_per_turn = sch.steps_per_turn;

  const WallGeometry w = wall_geometry(g);
  if (g.pitch_m < g.flight_thickness_m + 3.0 * c.dem.particle_diameter_m)
    throw InputError(c.source, "geometry.pitch", std::to_string(g.pitch_m),
                     "must exceed the flight thickness plus 3 particle diameters for the DEM");
  check_fill_size(c);
  FillPlan plan = plan_fill(c, w);
  Measurement meas(g, measure_options(c, sch, omega));

  // Resume: the checkpoint is read and checked in full (framing, CRC-32, case, thread count) before
  // anything is built or written.
  Resume ck;
  if (!opt.resume_from.empty()) {
    // The largest checkpoint this case can give (a bound against reading anything else whole):
    // 4 KiB a particle covers its state and well over a hundred neighbour-list entries.
    const std::size_t max_bytes =
        (std::size_t{1} << 20) + plan.x.size() * 4096 + meas.state().size() * sizeof(double);
    run_detail::open_resume(ck, opt.resume_from, res.case_hash, sch, requested_threads, max_bytes);
    threads = ck.header.threads;
  }
  const long long k0 = ck.reader ? ck.header.step : 0;
  if (opt.on_plan) {
    RunPlan rp;
    rp.particles = static_cast<long long>(plan.x.size());
    rp.total_steps = sch.total();
    rp.first_step = k0;
    rp.steps_per_turn = sch.steps_per_turn;
    rp.time_step_s = dt;
    rp.threads = threads;
    if (!opt.on_plan(rp)) {
      res.status = RunStatus::interrupted;
      res.message = "dry run: stopped before the particles were built";
      return res;
    }
  }

  System sys(run_detail::system_config(c, k, w, plan, omega, dt, threads));
  add_particles(sys, c, k, plan);
  // The plan's positions and sizes are in the system now: freed (32 bytes a particle) before the
  // list is built; its scalars stay.
  for (auto* v : {&plan.x, &plan.y, &plan.z, &plan.diameter_m}) std::vector<double>().swap(*v);
  sys.prepare();
  if (ck.reader) run_detail::restore_run_state(ck, sys, meas);

  if (!opt.output_dir.empty()) run_detail::prepare_output_dir(opt.output_dir);
  std::optional<FrameWriter> frames = run_detail::open_frames(opt, g, w, dt, omega, k0, sys);

  const double gmag = c.dem.gravity ? c.dem.gravity_m_s2 : 0.0;
  PhaseRunner runner(opt, sch, sys, meas, frames, res, plan.start_scale, gmag,
                     kinetic_energy_scale(sys, c, k, omega, gmag), t_start);
  runner.start_at(k0, ck.reader ? ck.header.samples_taken : 0,
                  ck.reader ? ck.header.wall_seconds : 0.0, threads);
  res.summary.status = "completed";
  const long long kk = runner.run();

  const double loop_s = runner.loop_seconds();
  res.simulated_time_s = static_cast<double>(kk) * dt;
  res.fields = meas.result();
  DemSummary& s = res.summary;
  fill_summary(s, c);
  fill_summary(s, res.fields);
  s.status = to_string(res.status);
  s.message = res.message;
  s.particles = sys.size();
  s.steps = kk;
  s.time_step_s = dt;
  s.threads = threads;
  s.wall_seconds = (ck.reader ? ck.header.wall_seconds : 0.0) + runner.elapsed();
  s.particle_steps_per_second =
      loop_s > 0 ? static_cast<double>(kk - k0) * sys.size() / loop_s : 0.0;
  // The fill's solid fraction is the target by construction; report the measured one when sampled.
  if (res.fields.samples == 0) s.solid_fraction = c.dem.solid_fraction_target;
  return res;
}

void write_dem_outputs(const DemResult& r, const std::string& dir) {
  write_dem_files(dir, r.summary, r.fields);
}

}  // namespace screwflow::dem
