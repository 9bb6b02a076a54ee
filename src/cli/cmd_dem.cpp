// screwflow dem CASE.toml --out DIR: the reference DEM of one pitch.
//
// Before the run, an estimate on stderr (particles, steps, wall time at a calibrated rate);
// --dry-run prints only that and writes nothing. --vtk-every / --dump-lammps-every write frames for
// ParaView and OVITO (src/dem/vtk.hpp, src/dem/lammps_dump.hpp); --plot draws the radial profiles
// with the rigid-plug model's prediction over them (gnuplot).
//
// Exit status: 0 completed; 1 the run blew up (message on stderr; the files still hold what was
// measured, with "status": "failed") or a file could not be written; 2 bad input (the case, an
// option, a missing, corrupt or foreign checkpoint, an output directory in use or holding another
// run's results); 129 / 130 / 143 interrupted by SIGHUP / SIGINT / SIGTERM after writing
// DIR/checkpoint.bin (continue with --resume DIR).
//
// The output directory: DIR/dem.lock is held (flock) for the whole run, so a second `dem --out DIR`
// is refused while the first runs (the file stays; a lock of a process that has ended is released
// by the system, so no lock is ever stale). summary.json is written last and is the completion
// marker: without it the directory holds an unfinished run. A directory holding another run's files
// is refused unless --force (they are removed first) or --resume DIR (the same run continued).
//
// --replicas N runs N independent replicas of the case (dem.seed = seed + k for replica k = 0 ...
// N-1, screwflow/dem/replicas.hpp) into DIR/replica_<k>/, one after the other, and writes their
// combination (means, standard errors of the means from the replica scatter) into DIR: profiles.csv,
// walls.csv, fields.csv and summary.json last. An interrupt checkpoints the running replica and
// exits as above; --resume DIR reuses the completed replicas, continues the interrupted one from its
// checkpoint and runs the rest. DIR/dem.lock covers the whole set.

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fmt/format.h>

#include "common.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/dem/replicas.hpp"
#include "screwflow/model/solve.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/report/interrupt.hpp"

namespace screwflow::cli {

namespace {

struct DemArgs {
  CaseArgs c;
  std::string out;
  std::string resume;
  int vtk_every = 0;
  int dump_lammps_every = 0;
  std::string plot;
  bool dry_run = false;
  int threads = 0;
  double checkpoint_every_s = 120;
  long long stop_after_steps = -1;
  bool quiet = false;
  bool force = false;
  int replicas = 0;  // 0: one run, no replica set
  CLI::Option* replicas_option = nullptr;
};

namespace fs = std::filesystem;

// The files a run leaves in its output directory (besides dem.lock).
const char* const kRunFiles[] = {"summary.json", "profiles.csv",   "walls.csv",
                                 "fields.csv",   "checkpoint.bin", "replicas.json"};

// The replica directories (replica_<k>, k digits) of a replica set in dir.
std::vector<std::string> replica_directories(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(dir))) return out;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string digits = name.size() > 8 ? name.substr(8) : std::string();
    if (name.rfind("replica_", 0) == 0 && !digits.empty() &&
        std::all_of(digits.begin(), digits.end(), [](char ch) { return ch >= '0' && ch <= '9'; }) &&
        fs::is_directory(fs::symlink_status(e.path())))
      out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Holds DIR/dem.lock with flock(2) until the process ends. Throws UsageError if another process
// holds it.
void lock_output_directory(const std::string& dir) {
  const std::string path = dir + "/dem.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0)
    throw std::runtime_error("cannot create the lock file '" + path + "': " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    ::close(fd);
    if (e == EWOULDBLOCK)
      throw UsageError("--out " + dir + ": another screwflow dem is running there (it holds " +
                       path + ")");
    throw std::runtime_error("cannot lock '" + path + "': " + std::strerror(e));
  }
  // The holder's pid, for whoever looks; the lock itself is the flock, released at exit.
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const auto n = ::write(fd, pid.data(), pid.size());
  }
  // fd stays open (and locked) until the process exits.
}

bool same_directory(const std::string& a, const std::string& b) {
  std::error_code ec;
  return fs::equivalent(a, b, ec) && !ec;
}

// Refuses (UsageError) a directory holding another run's files, unless force (then they are
// removed) or resuming from that very directory.
// The run files of one run directory (kRunFiles, the frames of vtk/ and lammps/); each frame
// directory goes only if nothing else is in it.
void remove_run_files(const std::string& dir) {
  for (const char* f : kRunFiles) {
    std::error_code ec;
    fs::remove(dir + "/" + f, ec);
    if (ec) throw std::runtime_error("cannot remove '" + dir + "/" + f + "': " + ec.message());
  }
  // The frames a run writes (vtk.hpp, lammps_dump.hpp), and the legacy .vtk of earlier versions.
  std::error_code ec;
  auto remove_frames = [&](const std::string& frames, const std::vector<std::string>& prefixes,
                           const std::vector<std::string>& extensions) {
    if (!fs::is_directory(fs::symlink_status(frames))) return;
    for (const auto& e : fs::directory_iterator(frames, ec)) {
      const std::string name = e.path().filename().string();
      const std::string ext = e.path().extension().string();
      bool ours = false;
      for (const auto& p : prefixes)
        for (const auto& x : extensions) ours = ours || (name.rfind(p, 0) == 0 && ext == x);
      if (ours) fs::remove(e.path(), ec);
    }
    fs::remove(frames, ec);
  };
  remove_frames(dir + "/vtk", {"particles", "screw", "barrel", "profiles", "fields"},
                {".vtk", ".vtp", ".pvd", ".vtr"});
  remove_frames(dir + "/lammps", {"particles_"}, {".lammpstrj"});
}

// Refuses (UsageError) a directory holding another run's files (or a replica set's), unless force
// (then they are removed) or resuming from that very directory.
void claim_output_directory(const DemArgs& a) {
  // --resume names the checkpoint's directory or the checkpoint file itself (RunOptions): both
  // continue the run in --out (--resume DIR/checkpoint.bin was refused as another run's results).
  const bool resume_here =
      !a.resume.empty() && (same_directory(a.resume, a.out) ||
                            (!fs::is_directory(a.resume) &&
                             same_directory(fs::path(a.resume).parent_path().empty()
                                                ? std::string(".")
                                                : fs::path(a.resume).parent_path().string(),
                                            a.out)));
  std::vector<std::string> found;
  for (const char* f : kRunFiles)
    if (fs::exists(fs::symlink_status(a.out + "/" + f))) found.push_back(f);
  if (fs::exists(fs::symlink_status(a.out + "/vtk"))) found.push_back("vtk/");
  if (fs::exists(fs::symlink_status(a.out + "/lammps"))) found.push_back("lammps/");
  const std::vector<std::string> replicas = replica_directories(a.out);
  for (const auto& r : replicas) found.push_back(fs::path(r).filename().string() + "/");
  if (found.empty() || resume_here) return;
  if (!a.force) {
    std::string list;
    for (const auto& f : found) list += (list.empty() ? "" : ", ") + f;
    throw UsageError("--out " + a.out + " holds the results of another run (" + list +
                     "); give --force to replace them, or --resume " + a.out +
                     " to continue that run");
  }
  remove_run_files(a.out);
  for (const auto& r : replicas) {
    remove_run_files(r);
    std::error_code ec;
    fs::remove(r, ec);  // only when nothing else is in it
  }
}

// SIGHUP (the terminal went away) is handled as SIGINT is: checkpoint, then exit. A SIGHUP that was
// ignored when screwflow started (nohup) stays ignored.
void handle_sighup_like_sigint() {
  struct sigaction old {};
  if (::sigaction(SIGHUP, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) return;
  struct sigaction on_int {};
  if (::sigaction(SIGINT, nullptr, &on_int) == 0) ::sigaction(SIGHUP, &on_int, nullptr);
}

// Removes an output directory this run created if the run ends before writing anything into it
// (bad input found late, such as a corrupt checkpoint): nothing but dem.lock may be in it.
struct CreatedDirectory {
  std::string dir;
  bool created = false;
  ~CreatedDirectory() {
    if (!created) return;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().filename() != "dem.lock") return;
    if (ec) return;
    fs::remove(dir + "/dem.lock", ec);
    fs::remove(dir, ec);
  }
};

std::string hms(double s) {
  if (!(s >= 0)) s = 0;
  const long long t = static_cast<long long>(s + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", t / 3600, static_cast<int>(t / 60 % 60),
                     static_cast<int>(t % 60));
}

// The rate behind the estimate before a run, particle-steps per wall-clock second of one thread:
// measured with `screwflow dem tests/dem/data/small.toml --set geometry.barrel_diameter=0.016 --set
// geometry.shaft_diameter=0.006 --threads 1` (2728 particles, Release build, DEM of d35ebfd) at
// 6.7e6 - 7.2e6 on the 2-core development machine under a load of 1.6, and 7.1e6 - 8.6e6 from 3k to
// 200k particles (README, DEM performance); 5e6 leaves room for a busy machine, so on an idle one
// the estimate errs long. Threads beyond the machine's cores add nothing; up to them they are
// assumed to scale perfectly, which errs short. The run's own rate is on the progress line and in
// summary.json.
constexpr double kCalibratedParticleStepsPerThreadSecond = 5e6;

std::string estimate_text(const std::string& name, const dem::RunPlan& p) {
  const long long to_run = p.total_steps - p.first_step;
  const double work = static_cast<double>(to_run) * static_cast<double>(p.particles);
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  const int used = std::clamp(p.threads, 1, cores);
  const double rate = kCalibratedParticleStepsPerThreadSecond * used;
  std::string resumed;
  if (p.first_step > 0) resumed = fmt::format(", {} of them still to run", to_run);
  return fmt::format(
      "screwflow dem: {}: {} particles, {} steps of {:.4g} s ({} a screw turn){}: {:.3g} "
      "particle-steps; estimated wall time {} (an estimate, at a calibrated {:.3g} "
      "particle-steps/s on {} thread(s), {} core(s){}; the progress line shows the measured "
      "rate)\n",
      name, p.particles, p.total_steps, p.time_step_s, p.steps_per_turn, resumed, work,
      hms(work / rate), rate, used, cores,
      p.threads > used ? fmt::format(", of the {} thread(s) asked", p.threads) : std::string());
}

// The format of --plot from its extension: svg, png or pdf, the rule of every --plot.
std::string plot_terminal(const std::string& path) {
  return plot_format_for(path, "--plot");
}

// The plug model of the same case (its closure) as a profile prediction; nullopt when it does not
// solve (failed, infeasible): then the plot shows the DEM alone.
std::optional<dem::ProfilePrediction> plug_prediction(const CaseSpec& c, double barrel_pressure_pa,
                                                      std::string& why_not) {
  const SolveResult r = solve(c);
  if (!r.usable()) {
    why_not = std::string(to_string(r.status)) + (r.message.empty() ? "" : ": " + r.message);
    return std::nullopt;
  }
  dem::ProfilePrediction p;
  p.label = fmt::format("rigid plug ({}, {}, phi_b = {:.3g} deg)", to_string(r.closure),
                        to_string(r.status), r.phi_b_rad * 180.0 / kPi);
  p.solid_fraction = c.material.solid_fraction;
  p.axial_velocity_m_s = r.kinematics.axial_velocity_m_s;
  p.plug_angular_velocity_rad_s = r.kinematics.plug_angular_velocity_rad_s;
  const PressureProfiles& pp = r.profiles;
  if (barrel_pressure_pa > 0 && !pp.r_m.empty() && pp.leading.size() == pp.r_m.size() &&
      pp.trailing.size() == pp.r_m.size()) {
    p.r_m = pp.r_m;
    for (std::size_t i = 0; i < pp.r_m.size(); ++i)
      p.pressure_pa.push_back(0.5 * (pp.leading[i] + pp.trailing[i]) * barrel_pressure_pa);
  }
  return p;
}

// The progress line of a run (prefix: "" or "replica k/N ").
std::function<void(const dem::Progress&)> progress_printer(std::shared_ptr<std::string> prefix) {
  return [prefix](const dem::Progress& p) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "dem %s%-8s step %lld/%lld (%4.1f%%)  %.3g particle-steps/s  elapsed %s  ETA %s",
                  prefix->c_str(), p.phase, p.step, p.total_steps,
                  100.0 * static_cast<double>(p.step) / static_cast<double>(p.total_steps),
                  p.particle_steps_per_second, hms(p.elapsed_s).c_str(), hms(p.eta_s).c_str());
    progress(line);  // '\r' on a terminal, a line per update in a log
  };
}

const char* action_text(dem::ReplicaAction a) {
  switch (a) {
    case dem::ReplicaAction::run:
      return "running";
    case dem::ReplicaAction::resume:
      return "resuming from its checkpoint";
    case dem::ReplicaAction::reuse:
      return "completed earlier, reusing its results";
  }
  return "";
}

// --dry-run --replicas N: the estimate of every replica still to run.
int dry_run_replicas(const CaseSpec& c, const DemArgs& a) {
  const bool resume = !a.resume.empty();
  const auto plan = dem::plan_replicas(c, resume ? a.resume : a.out, a.replicas, resume);
  for (const auto& e : plan) {
    std::cerr << fmt::format("screwflow dem: replica {} of {} (dem.seed = {}): ", e.replica,
                             a.replicas, e.seed);
    if (e.action == dem::ReplicaAction::reuse) {
      std::cerr << "completed, nothing to run\n";
      continue;
    }
    std::cerr << "\n";
    dem::RunOptions o;
    o.threads = a.threads;
    if (e.action == dem::ReplicaAction::resume) o.resume_from = e.dir;
    o.on_plan = [&](const dem::RunPlan& p) {
      std::cerr << estimate_text(c.name, p);
      return false;
    };
    dem::run_dem(dem::replica_case(c, e.replica), o);
  }
  return kExitOk;
}

// dem --replicas N (after the directory is locked and claimed): the set, then its combination.
int run_replicas(const CaseSpec& c, const DemArgs& a) {
  const bool tty_quiet = a.quiet || quiet();
  auto prefix = std::make_shared<std::string>();
  dem::ReplicaRunOptions o;
  o.replicas = a.replicas;
  o.output_dir = a.out;
  o.resume = !a.resume.empty();
  o.run.threads = a.threads;
  o.run.vtk_every = a.vtk_every;
  o.run.dump_lammps_every = a.dump_lammps_every;
  o.run.checkpoint_every_s = a.checkpoint_every_s;
  o.run.stop_after_steps = a.stop_after_steps;
  o.run.stop_requested = []() { return interrupt_signal() != 0; };
  if (!tty_quiet) {
    o.run.on_plan = [&](const dem::RunPlan& p) {
      std::cerr << estimate_text(c.name, p);
      std::cerr.flush();
      return true;
    };
    o.run.progress = progress_printer(prefix);
  }
  o.on_replica = [&](const dem::ReplicaPlanEntry& e) {
    *prefix = fmt::format("replica {}/{} ", e.replica, a.replicas);
    if (!tty_quiet)
      std::cerr << fmt::format("screwflow dem: replica {} of {} (dem.seed = {}) in {}: {}\n",
                               e.replica, a.replicas, e.seed, e.dir, action_text(e.action));
  };
  const dem::ReplicaRunResult r = dem::run_dem_replicas(c, o);
  set_interrupt_polling(false);
  if (!tty_quiet) progress_end();
  if (r.status == dem::RunStatus::interrupted) {
    std::cerr << "screwflow: dem interrupted: " << r.message << " (continue with --resume " << a.out
              << ")\n";
    const int sig = interrupt_signal();
    if (sig == SIGHUP) return 129;
    if (sig == SIGINT) return 130;
    if (sig == SIGTERM) return 143;
    return kExitOk;  // --stop-after-steps: a requested stop
  }
  if (r.status == dem::RunStatus::failed) {
    std::cerr << "screwflow: dem failed: " << r.message << "; no combination written\n";
    return kExitFailed;
  }
  for (std::size_t k = 0; k < r.summaries.size(); ++k) {
    const dem::DemSummary& s = r.summaries[k];
    std::cout << fmt::format(
        "{}: replica {} (dem.seed = {}): {} particles, V_a/(omega r_b) = {:.5g} +- {:.2g}, "
        "phi_b = {:.4g} deg, solid fraction {:.4g}\n",
        s.name, k, s.seed, s.particles, s.scaled_axial_velocity, s.scaled_axial_velocity_stderr,
        s.phi_b_deg, s.solid_fraction);
  }
  const dem::ReplicaCombination& m = r.combined;
  std::cout << fmt::format(
      "{}: mean of {} replicas (standard errors from their scatter): V_a/(omega r_b) = {:.5g} +- "
      "{:.2g} (frictionless plug {:.5g}), phi_b = {:.4g} +- {:.2g} deg, solid fraction {:.4g} +- "
      "{:.2g}, {:.1f} s\n",
      m.mean.name, m.seeds.size(), m.mean.scaled_axial_velocity, m.se.scaled_axial_velocity,
      m.mean.predicted_frictionless_scaled_axial_velocity, m.mean.phi_b_deg, m.se.phi_b_deg,
      m.mean.solid_fraction, m.se.solid_fraction, m.mean.wall_seconds);
  if (!a.plot.empty()) {
    std::string why_not;
    const auto pred = plug_prediction(c, m.mean.mean_barrel_pressure_pa, why_not);
    if (!pred)
      std::cerr << "screwflow: dem --plot: the plug model does not solve this case (" << why_not
                << "); the plot shows the DEM alone\n";
    const std::string title = fmt::format("{}: DEM, mean of {} replicas, {} particles", m.mean.name,
                                          m.seeds.size(), m.mean.particles);
    const std::string terminal = plot_terminal(a.plot);
    draw_with_gnuplot(a.plot, [&](const std::string& tmp) {
      return dem::profile_plot_script(title, c.geometry, m.profile, pred ? &*pred : nullptr,
                                      terminal, tmp);
    });
  }
  return kExitOk;
}

}  // namespace

void add_dem_command(CLI::App& app) {
  auto args = std::make_shared<DemArgs>();
  CLI::App* sub = app.add_subcommand(
      "dem", "Run the reference DEM of one pitch and write summary.json, profiles.csv, walls.csv");
  add_case_options(sub, args->c);
  sub->add_option("--out-dir,--out", args->out,
                  "Output directory (created if missing; required unless --dry-run; --out is the "
                  "older name)")
      ->type_name("DIR");
  sub->add_option("--resume", args->resume,
                  "Continue from DIR/checkpoint.bin of an interrupted run of the same case")
      ->type_name("DIR");
  sub->add_option("--vtk-every", args->vtk_every,
                  "Every N steps and at step 0, VTK XML frames for ParaView in DIR/vtk: "
                  "particles_<step>.vtp (id, radius, velocity, angular_velocity, force, "
                  "coordination_number), screw_<step>.vtp and barrel_<step>.vtp surfaces, the "
                  "time series particles.pvd, screw.pvd, barrel.pvd, and at the end profiles.vtr, "
                  "fields.vtr "
                  "(0: none)")
      ->type_name("N")
      ->capture_default_str();
  sub->add_option("--dump-lammps-every", args->dump_lammps_every,
                  "Every N steps and at step 0, LAMMPS dump custom text for OVITO, LPP and pizza: "
                  "DIR/lammps/particles_<step>.lammpstrj (id type x y z vx vy vz omegax omegay "
                  "omegaz radius fx fy fz; 0: none)")
      ->type_name("N")
      ->capture_default_str();
  sub->add_option("--plot", args->plot,
                  "Draw the radial profiles (solid fraction, V_z, V_theta, pressure against r) "
                  "with the rigid-plug model's prediction over them, with gnuplot")
      ->type_name("FILE.svg|png|pdf");
  sub->add_flag("--dry-run", args->dry_run,
                "Print the estimate (particles, steps, wall time) and exit without running or "
                "writing anything");
  sub->add_option(
         "--threads", args->threads,
         "Threads of the DEM (0: dem.threads, else the default). Waiting threads spin about "
         "40 microseconds and then sleep, so a core busy with other jobs does not stall the "
         "run; a given thread count gives identical results run after run")
      ->type_name("N");
  sub->add_option("--checkpoint-every", args->checkpoint_every_s,
                  "Wall-clock seconds between periodic checkpoints (0: only on interrupt)")
      ->type_name("S");
  sub->add_option("--stop-after-steps", args->stop_after_steps,
                  "Stop with a checkpoint after this many steps in total (for testing --resume)")
      ->type_name("N");
  sub->add_flag("--quiet", args->quiet, "No progress line on stderr");
  sub->add_flag("--force", args->force,
                "Replace the results of another run in --out DIR (refused without it)");
  args->replicas_option =
      sub->add_option(
             "--replicas", args->replicas,
             "Run N independent replicas (2 ... 1000; replica k = 0 ... N-1 with dem.seed = "
             "seed + k, so replica 0 is the plain run) into DIR/replica_<k>/, one after the "
             "other, and write their combination into DIR: summary.json, profiles.csv, "
             "walls.csv, fields.csv with the means and the standard errors of the means from "
             "the replica scatter, sd / sqrt(N) (*_stderr keys and columns; fields.csv *_se). "
             "An interrupt checkpoints the running replica; --resume DIR (DIR = --out) "
             "reuses the completed replicas and continues the rest")
          ->type_name("N");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec c = load_case_args(args->c);
      check_dem_step_counts(c);
      if (args->vtk_every < 0)
        throw UsageError("--vtk-every = " + std::to_string(args->vtk_every) + ": must be >= 0");
      if (args->threads < 0 || args->threads > dem::kMaxThreads)
        throw UsageError("--threads = " + std::to_string(args->threads) + ": must be in [0, " +
                         std::to_string(dem::kMaxThreads) + "]");
      if (args->dump_lammps_every < 0)
        throw UsageError("--dump-lammps-every = " + std::to_string(args->dump_lammps_every) +
                         ": must be >= 0");
      if (!(args->checkpoint_every_s >= 0) || !std::isfinite(args->checkpoint_every_s))
        throw UsageError(fmt::format(
            "--checkpoint-every = {}: must be a finite number of seconds >= 0 (0: only on "
            "interrupt)",
            args->checkpoint_every_s));
      if (args->stop_after_steps < -1)
        throw UsageError("--stop-after-steps = " + std::to_string(args->stop_after_steps) +
                         ": must be >= 0 (or -1: run to the end)");
      if (!args->plot.empty()) {
        plot_terminal(args->plot);  // a bad extension fails before any work
        check_output_file(args->plot);
      }
      if (!args->resume.empty() && !fs::exists(args->resume))
        throw UsageError("--resume " + args->resume + ": does not exist (nothing to resume)");
      const bool set = args->replicas_option->count() > 0;
      if (set) {
        if (args->replicas < 2 || args->replicas > dem::kMaxReplicas)
          throw UsageError("--replicas = " + std::to_string(args->replicas) + ": must be in [2, " +
                           std::to_string(dem::kMaxReplicas) +
                           "] (a standard error needs two replicas; without --replicas, dem makes "
                           "one run)");
        if (!args->resume.empty() && !args->out.empty() && !same_directory(args->resume, args->out))
          throw UsageError("--resume " + args->resume +
                           ": with --replicas, --resume continues "
                           "the set in --out DIR and must name that directory");
        if (!args->resume.empty() && args->out.empty()) args->out = args->resume;
      }
      if (args->dry_run && set) return dry_run_replicas(c, *args);
      if (args->dry_run) {
        // The estimate only: the case is planned (a checkpoint to resume is read and checked), no
        // particle is built, nothing is created or written.
        dem::RunOptions o;
        o.threads = args->threads;
        o.resume_from = args->resume;
        o.on_plan = [&](const dem::RunPlan& p) {
          std::cerr << estimate_text(c.name, p);
          return false;
        };
        dem::run_dem(c, o);
        return kExitOk;
      }
      if (args->out.empty()) throw UsageError("--out DIR is required (unless --dry-run)");
      {
        std::error_code ec;
        const auto st = fs::status(args->out, ec);
        if (!ec && fs::exists(st) && !fs::is_directory(st))
          throw UsageError("--out " + args->out + ": exists and is not a directory");
      }
      check_output_directory(args->out);
      CreatedDirectory created{args->out, !fs::exists(fs::symlink_status(args->out))};
      ensure_writable_directory(args->out);
      // From here a signal is recorded, and the run stops at its first step with a checkpoint.
      install_interrupt_handlers();
      handle_sighup_like_sigint();
      set_interrupt_polling(true);
      lock_output_directory(args->out);
      claim_output_directory(*args);
      if (set) return run_replicas(c, *args);
      dem::RunOptions o;
      o.threads = args->threads;
      o.output_dir = args->out;
      o.resume_from = args->resume;
      o.vtk_every = args->vtk_every;
      o.dump_lammps_every = args->dump_lammps_every;
      if (!args->quiet && !quiet())
        o.on_plan = [&](const dem::RunPlan& p) {
          std::cerr << estimate_text(c.name, p);
          std::cerr.flush();
          return true;
        };
      o.checkpoint_every_s = args->checkpoint_every_s;
      o.stop_after_steps = args->stop_after_steps;
      o.stop_requested = []() { return interrupt_signal() != 0; };
      const bool tty_quiet = args->quiet || quiet();
      if (!tty_quiet) {
        o.progress = progress_printer(std::make_shared<std::string>());
      }
      const dem::DemResult r = dem::run_dem(c, o);
      set_interrupt_polling(false);
      if (!tty_quiet) progress_end();
      if (r.status == dem::RunStatus::interrupted) {
        std::cerr << "screwflow: dem interrupted: " << r.message << "\n";
        const int sig = interrupt_signal();
        if (sig == SIGHUP) return 129;
        if (sig == SIGINT) return 130;
        if (sig == SIGTERM) return 143;
        return kExitOk;  // --stop-after-steps: a requested stop
      }
      if (args->vtk_every > 0 && r.fields.samples > 0) {
        dem::write_profiles_vtr(args->out + "/vtk/profiles.vtr", c.geometry, r.fields);
        dem::write_fields_vtr(args->out + "/vtk/fields.vtr", c.geometry, r.fields);
      }
      dem::write_dem_outputs(r, args->out);
      const dem::DemSummary& s = r.summary;
      std::cout << fmt::format(
          "{}: {} particles, {} steps of {:.4g} s, V_a/(omega r_b) = {:.5g} +- {:.2g} "
          "(frictionless plug {:.5g}), phi_b = {:.4g} deg, solid fraction {:.4g}, {:.3g} "
          "particle-steps/s on {} thread(s), {:.1f} s\n",
          s.name, s.particles, s.steps, s.time_step_s, s.scaled_axial_velocity,
          s.scaled_axial_velocity_stderr, s.predicted_frictionless_scaled_axial_velocity,
          s.phi_b_deg, s.solid_fraction, s.particle_steps_per_second, s.threads, s.wall_seconds);
      if (r.status == dem::RunStatus::failed) {
        std::cerr << "screwflow: dem failed: " << r.message << "\n";
        return kExitFailed;
      }
      if (!args->plot.empty()) {
        std::string why_not;
        const auto pred = plug_prediction(c, s.mean_barrel_pressure_pa, why_not);
        if (!pred)
          std::cerr << "screwflow: dem --plot: the plug model does not solve this case (" << why_not
                    << "); the plot shows the DEM alone\n";
        const std::string title =
            fmt::format("{}: DEM, {} particles, {} samples", s.name, s.particles, s.samples);
        const std::string terminal = plot_terminal(args->plot);
        draw_with_gnuplot(args->plot, [&](const std::string& tmp) {
          return dem::profile_plot_script(title, c.geometry, r.fields.profile,
                                          pred ? &*pred : nullptr, terminal, tmp);
        });
      }
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
