// screwflow dem CASE.toml --out DIR: the reference DEM of one pitch (issue 9).
//
// Exit status: 0 completed; 1 the run blew up (message on stderr; the files still hold what was
// measured, with "status": "failed"); 2 bad input; 130 / 143 interrupted by SIGINT / SIGTERM after
// writing DIR/checkpoint.bin (continue with --resume DIR).

#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "cli/common.hpp"
#include "screwflow/atomic_file.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/interrupt.hpp"

namespace screwflow::cli {

namespace {

struct DemArgs {
  CaseArgs c;
  std::string out;
  std::string resume;
  int vtk_every = 0;
  int threads = 0;
  double checkpoint_every_s = 120;
  long long stop_after_steps = -1;
  bool quiet = false;
};

std::string hms(double s) {
  if (!(s >= 0)) s = 0;
  const long long t = static_cast<long long>(s + 0.5);
  return fmt::format("{}:{:02d}:{:02d}", t / 3600, static_cast<int>(t / 60 % 60),
                     static_cast<int>(t % 60));
}

}  // namespace

void add_dem_command(CLI::App& app) {
  auto args = std::make_shared<DemArgs>();
  CLI::App* sub = app.add_subcommand(
      "dem", "Run the reference DEM of one pitch and write summary.json, profiles.csv, walls.csv");
  add_case_options(sub, args->c);
  sub->add_option("--out", args->out, "Output directory (created if missing)")
      ->required()
      ->type_name("DIR");
  sub->add_option("--resume", args->resume,
                  "Continue from DIR/checkpoint.bin of an interrupted run of the same case")
      ->type_name("DIR");
  sub->add_option("--vtk-every", args->vtk_every,
                  "Write DIR/vtk/particles_<step>.vtk every N steps (0: never)")
      ->type_name("N");
  sub->add_option("--threads", args->threads,
                  "OpenMP threads (0: dem.threads, else the default). On a machine whose cores are "
                  "busy with other "
                  "jobs, set OMP_WAIT_POLICY=passive: spinning at the per-step barriers then costs "
                  "far more than it saves")
      ->type_name("N");
  sub->add_option("--checkpoint-every", args->checkpoint_every_s,
                  "Wall-clock seconds between periodic checkpoints (0: only on interrupt)")
      ->type_name("S");
  sub->add_option("--stop-after-steps", args->stop_after_steps,
                  "Stop with a checkpoint after this many steps in total (for testing --resume)")
      ->type_name("N");
  sub->add_flag("--quiet", args->quiet, "No progress line on stderr");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec c = load_case_args(args->c);
      if (args->vtk_every < 0)
        throw UsageError("--vtk-every = " + std::to_string(args->vtk_every) + ": must be >= 0");
      if (args->threads < 0)
        throw UsageError("--threads = " + std::to_string(args->threads) + ": must be >= 0");
      ensure_writable_directory(args->out);
      dem::RunOptions o;
      o.threads = args->threads;
      o.output_dir = args->out;
      o.resume_from = args->resume;
      o.vtk_every = args->vtk_every;
      o.checkpoint_every_s = args->checkpoint_every_s;
      o.stop_after_steps = args->stop_after_steps;
      install_interrupt_handlers();
      set_interrupt_polling(true);
      o.stop_requested = []() { return interrupt_signal() != 0; };
      const bool tty_quiet = args->quiet;
      if (!tty_quiet) {
        o.progress = [](const dem::Progress& p) {
          std::fprintf(
              stderr,
              "\rdem %-8s step %lld/%lld (%4.1f%%)  %.3g particle-steps/s  elapsed %s  ETA %s ",
              p.phase, p.step, p.total_steps,
              100.0 * static_cast<double>(p.step) / static_cast<double>(p.total_steps),
              p.particle_steps_per_second, hms(p.elapsed_s).c_str(), hms(p.eta_s).c_str());
          std::fflush(stderr);
        };
      }
      const dem::DemResult r = dem::run_dem(c, o);
      set_interrupt_polling(false);
      if (!tty_quiet) std::fprintf(stderr, "\n");
      if (r.status == dem::RunStatus::interrupted) {
        std::cerr << "screwflow: dem interrupted: " << r.message << "\n";
        const int sig = interrupt_signal();
        if (sig == SIGINT) return 130;
        if (sig == SIGTERM) return 143;
        return kExitOk;  // --stop-after-steps: a requested stop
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
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
