// screwflow export-liggghts CASE.toml --out DIR: a LIGGGHTS 3.8 deck of the case.

#include <cmath>
#include <iostream>
#include <memory>

#include <fmt/format.h>

#include "common.hpp"
#include "screwflow/liggghts/export.hpp"
#include "screwflow/report/gnuplot.hpp"

namespace screwflow::cli {

namespace {
struct ExportArgs {
  CaseArgs c;
  std::string out;
  bool force = false;
  liggghts::ExportOptions o;
};
}  // namespace

void add_export_liggghts_command(CLI::App& app) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* sub = app.add_subcommand(
      "export-liggghts",
      "Write a LIGGGHTS 3.8 deck of the case's DEM (one periodic pitch): in.screwflow, flight.stl, "
      "shaft.stl, particles.data, run.sh, screwflow_export.json");
  add_case_options(sub, args->c);
  sub->add_option("--out-dir,--out", args->out,
                  "Directory for the deck: new or empty; it appears whole or not at all (--out is "
                  "the older name)")
      ->required()
      ->type_name("DIR");
  sub->add_flag("--force", args->force,
                "Replace an earlier deck in --out (a directory with screwflow_export.json) as a "
                "whole, with everything in it");
  sub->add_option("--chord-tolerance", args->o.chord_tolerance_m,
                  "Largest distance of a mesh chord from the analytic surface, m: 0 (the default) "
                  "for 0.01 d_p, else a finite number >= 1e-4 r_b (a finer mesh has millions of "
                  "triangles); the default itself must be >= 1e-4 r_b");
  sub->add_option("--fill-steps", args->o.fill_steps,
                  "Growth steps of the filling (default 50 contact times)");
  sub->add_option("--settle-steps", args->o.settle_steps,
                  "Relaxation steps after growth, and again after gravity is on (default 50 t_c)");
  sub->add_option("--run-steps", args->o.run_steps,
                  "Rotation steps in total instead of (turns_startup + turns_average) turns, split "
                  "in the same proportion (for smoke tests)");
  sub->add_option("--dumps-per-turn", args->o.dumps_per_turn,
                  "Particle snapshots per turn while averaging (default 20)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--dump-every", args->o.dump_every, "Snapshot interval in steps (overrides)");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec c = load_case_args(args->c);
      check_dem_step_counts(c);
      // make_deck checks --chord-tolerance (and its default) against the 1e-4 r_b floor.
      check_output_directory(args->out);
      // --force replaces the directory with everything in it: not the case being exported.
      check_not_inside(args->out, {{"the case file", args->c.path}});
      const liggghts::Deck deck = liggghts::make_deck(c, args->o);
      liggghts::write_deck(deck, args->out, args->force);
      const auto& p = deck.plan;
      std::cout << "export-liggghts: " << one_line(args->out) << ": " << p.particles
                << " particles, solid fraction " << fmt_table(p.solid_fraction, 4) << ", dt "
                << fmt_table(p.time_step_s, 4) << " s, "
                << p.fill_steps + p.settle_steps + p.startup_steps + p.average_steps << " steps ("
                << p.steps_per_turn << " per turn), flight " << p.meshes.flight.triangles.size()
                << " triangles, shaft " << p.meshes.shaft.triangles.size()
                << " triangles; run: " << one_line(args->out) << "/run.sh [ranks]\n";
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
