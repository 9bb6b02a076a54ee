// screwflow import-liggghts DIR --case CASE.toml --out DIR2: the result files of `screwflow dem`
// (summary.json, profiles.csv, walls.csv) from a LIGGGHTS run of an exported deck.

#include <iostream>
#include <memory>

#include "common.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/liggghts/import.hpp"
#include "screwflow/report/gnuplot.hpp"

namespace screwflow::cli {

namespace {
struct ImportArgs {
  std::string run_dir;
  CaseArgs c;
  std::string out;
  bool force = false;
};
}  // namespace

void add_import_liggghts_command(CLI::App& app) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* sub = app.add_subcommand(
      "import-liggghts",
      "Read the dumps of a LIGGGHTS run of an exported deck and write summary.json, profiles.csv "
      "and walls.csv as `screwflow dem` does");
  sub->add_option("dir", args->run_dir, "Deck directory after run.sh (export-liggghts --out)")
      ->required()
      ->type_name("DIR");
  sub->add_option("--case", args->c.path, "The case file the deck was exported from")
      ->required()
      ->type_name("CASE.toml");
  sub->add_option("--set", args->c.sets, "Override a case key as at export (repeatable)")
      ->type_name("KEY=VALUE");
  sub->add_option("--out-dir,--out", args->out,
                  "Directory for the result files: new or empty; it appears whole or not at all "
                  "(--out is the older name)")
      ->required()
      ->type_name("DIR2");
  sub->add_flag("--force", args->force,
                "Replace an earlier result in --out (a directory with summary.json) as a whole");
  sub->callback([args]() {
    throw CLI::RuntimeError(guarded([&]() {
      const CaseSpec c = load_case_args(args->c);
      check_output_directory(args->out);  // before the dumps are read
      check_not_inside(args->out, {{"the case file", args->c.path}, {"the deck", args->run_dir}});
      const liggghts::ImportResult r = liggghts::import_liggghts(c, args->run_dir);
      liggghts::write_import_outputs(c, r, args->out, args->force);
      std::cout << "import-liggghts: " << one_line(args->out) << ": " << r.particles
                << " particles (" << r.particles_exported << " exported), " << r.snapshots
                << " snapshots, solid fraction " << fmt_table(r.solid_fraction) << " (exported "
                << fmt_table(r.solid_fraction_exported) << "), V_a/(omega r_b) "
                << fmt_table(r.scaled_axial_velocity) << " +- "
                << fmt_table(r.scaled_axial_velocity_stderr) << ", phi_b " << fmt_table(r.phi_b_deg)
                << " deg; " << r.ranks << " rank(s), "
                << fmt_table(r.rotating_particle_steps_per_second)
                << " particle-steps/s while rotating; checks: screw phase error "
                << fmt_table(r.mesh_phase_error_m) << " m, flight axial force "
                << fmt_table(r.flight_axial_force_n) << " N (mesh stress sum "
                << fmt_table(r.flight_axial_force_from_mesh_n)
                << " N, particle contacts given to it "
                << fmt_table(r.flight_axial_force_from_particles_n) << " N)\n";
      if (r.particles != r.particles_exported) {
        std::cerr << "screwflow: import-liggghts: " << r.particles_exported - r.particles
                  << " particles were lost in the LIGGGHTS run\n";
        return kExitFailed;
      }
      return kExitOk;
    }));
  });
}

}  // namespace screwflow::cli
