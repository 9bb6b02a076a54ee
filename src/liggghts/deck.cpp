// The LIGGGHTS deck: in.screwflow, particles.data, flight.stl, shaft.stl, run.sh,
// screwflow_export.json.

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "screwflow/case/case_io.hpp"
#include "screwflow/liggghts/export.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "screwflow/report/gnuplot.hpp"

namespace screwflow::liggghts {

namespace {

// Atom types: 1 particles, 2 barrel, 3 shaft, 4 flight.
constexpr int kTypes = 4;
constexpr long long kGrowthRuns = 10;

std::string g17(double v) {
  return fmt::format("{:.17g}", v);
}
std::string g6(double v) {
  return fmt::format("{:.6g}", v);
}

// A symmetric per-type-pair matrix for fix property/global ... peratomtypepair 4.
std::string pair_matrix(double pp, double pb, double ps, double pw) {
  const double m[kTypes][kTypes] = {{pp, pb, ps, pw}, {pb, 0, 0, 0}, {ps, 0, 0, 0}, {pw, 0, 0, 0}};
  std::string s;
  for (int i = 0; i < kTypes; ++i) {
    s += " &\n   ";
    for (int j = 0; j < kTypes; ++j) s += " " + g17(m[i][j]);
  }
  return s;
}

std::string data_file(const CaseSpec& c, const InitialPacking& pk, double growth_start) {
  const double half = c.geometry.barrel_radius_m + c.dem.particle_diameter_m;
  std::string s = fmt::format(
      "LIGGGHTS data file written by screwflow export-liggghts (case {}): lattice start at {} of "
      "the "
      "final diameters\n\n{} atoms\n{} atom types\n\n{} {} xlo xhi\n{} {} ylo yhi\n0 {} zlo zhi\n\n"
      "Atoms\n\n",
      one_line(c.name), g17(growth_start), pk.particles.size(), kTypes, g17(-half), g17(half),
      g17(-half), g17(half), g17(c.geometry.pitch_m));
  s.reserve(s.size() + pk.particles.size() * 110);
  // atom-ID atom-type diameter density x y z
  for (const InitialParticle& q : pk.particles)
    s += fmt::format("{} 1 {} {} {} {} {}\n", q.id, g17(q.diameter_m * growth_start),
                     g17(c.material.particle_density_kg_m3), g17(q.x), g17(q.y), g17(q.z));
  return s;
}

std::string wall_model() {
  return "model hooke/stiffness tangential history";
}

}  // namespace

Deck make_deck(const CaseSpec& c, const ExportOptions& o) {
  validate_case(c);
  const Geometry& g = c.geometry;
  // The meshes are closed STL solids: the flight needs a thickness and the screw a shaft (the
  // model and screwflow dem accept 0 for both).
  const std::string src = c.source.empty() ? "(case)" : c.source;
  if (!(g.flight_thickness_m > 0))
    throw InputError(src, "geometry.flight_thickness", g6(g.flight_thickness_m),
                     "must be > 0 for export-liggghts (the flight is exported as a closed STL "
                     "solid)");
  if (!(g.shaft_radius_m > 0))
    throw InputError(src, "geometry.shaft_diameter", g6(2 * g.shaft_radius_m),
                     "must be > 0 for export-liggghts (the shaft is exported as an STL mesh)");
  if (o.fill_steps == 0) throw InputError("(command line)", "--fill-steps", "0", "must be >= 1");
  // The mesh has about (r_b / tolerance) triangles: below 1e-4 r_b it runs into millions and
  // gigabytes (1e-9 m: over 10 GB before a file is written). The default 0.01 d_p is held to the
  // same floor.
  const double finest = 1e-4 * g.barrel_radius_m;
  const double given_tol = o.chord_tolerance_m;
  if (!(given_tol == 0 || (std::isfinite(given_tol) && given_tol >= finest)))
    throw InputError("(command line)", "--chord-tolerance", g6(given_tol),
                     fmt::format("must be 0 (0.01 d_p) or a finite number >= 1e-4 r_b = {:.3g} m "
                                 "(a finer mesh has millions of triangles)",
                                 finest));
  const double chord_tol = given_tol > 0 ? given_tol : 0.01 * c.dem.particle_diameter_m;
  if (!(chord_tol >= finest))
    throw InputError(
        "(command line)", "--chord-tolerance", "0",
        fmt::format("the default 0.01 d_p = {:.3g} m (dem.particle_diameter = {:.4g} m) "
                    "is below 1e-4 r_b = {:.3g} m (a finer mesh has millions of "
                    "triangles): give a coarser --chord-tolerance",
                    chord_tol, c.dem.particle_diameter_m, finest));
  const DemOptions& d = c.dem;
  Deck deck;
  DeckPlan& plan = deck.plan;
  plan.contact = contact_set(c);
  const ContactSet& k = plan.contact;
  const InitialPacking pk = initial_packing(c);
  plan.particles = static_cast<long long>(pk.particles.size());
  const double omega = c.operation.speed_rad_s;
  const double period_s = 2.0 * kPi / omega;
  // A whole number of steps per turn, as screwflow dem: dt = 2 pi / (omega n_turn) <= dt0.
  // A count that overflows, or weeks of LIGGGHTS a turn, is bad input (as for screwflow dem).
  check_dem_step_counts(c, k.time_step_s, k.contact_time_s);
  const double steps_per_turn = std::ceil(period_s / k.time_step_s);
  plan.steps_per_turn = static_cast<long long>(steps_per_turn);
  plan.time_step_s = period_s / static_cast<double>(plan.steps_per_turn);
  plan.contact.time_step_s = plan.time_step_s;
  plan.free_volume_m3 = pk.free_volume_m3;
  plan.solid_fraction = pk.solid_fraction;
  plan.growth_start = pk.growth_start;

  MeshOptions mo;
  mo.chord_tolerance_m = chord_tol;
  plan.meshes = triangulate_screw(g, mo);

  const long long tc_steps =
      std::max<long long>(1, std::llround(k.contact_time_s / plan.time_step_s));
  plan.fill_steps = o.fill_steps >= 0 ? o.fill_steps : 100 * tc_steps;
  plan.settle_steps = o.settle_steps >= 0 ? o.settle_steps : 50 * tc_steps;
  if (plan.fill_steps < 1) throw std::invalid_argument("fill steps must be >= 1");
  if (o.run_steps >= 0) {
    // Split as the turns would be: the averaging share is turns_average / (startup + average).
    const long long total = o.run_steps;
    const double turns = d.turns_startup + d.turns_average;
    const double share = static_cast<double>(total) * d.turns_average / turns;
    plan.average_steps = std::max<long long>(1, static_cast<long long>(std::floor(share)));
    plan.startup_steps = total - plan.average_steps;
  } else {
    // Turns need not be whole (as in screwflow dem).
    const double spt = static_cast<double>(plan.steps_per_turn);
    plan.startup_steps = std::llround(d.turns_startup * spt);
    plan.average_steps = std::max<long long>(1, std::llround(d.turns_average * spt));
  }
  plan.dump_every = o.dump_every > 0 ? o.dump_every
                                     : std::max<long long>(
                                           1, plan.steps_per_turn / std::max(1, o.dumps_per_turn));
  plan.dump_every = std::min(plan.dump_every, plan.average_steps);
  // fill, settle (zero gravity), settle again with gravity when it is on, then rotation.
  plan.rotation_start_step = plan.fill_steps + plan.settle_steps;
  plan.average_start_step = plan.rotation_start_step + plan.startup_steps;

  double d_max = 0;
  for (const auto& [ratio, frac] : d.size_distribution) d_max = std::max(d_max, ratio);
  d_max *= d.particle_diameter_m;
  // During one growth run the radii rise by up to d_max (1 - g) / (2 kGrowthRuns) each, without any
  // displacement: the skin covers a pair of them, and the lists are rebuilt every step. Afterwards
  // a skin of 0.2 d_p. (A skin of about half the particle diameter trips an assertion in LIGGGHTS'
  // region_neighbor_list_I.h.)
  const double skin_fill =
      d_max * (1.0 - pk.growth_start) / kGrowthRuns + 0.2 * d.particle_diameter_m;
  plan.neighbor_skin_m = 0.2 * d.particle_diameter_m;
  const double rb = g.barrel_radius_m;

  std::string in;
  in += fmt::format(
      "# in.screwflow: LIGGGHTS 3.8 deck written by `screwflow export-liggghts` for case '{}' "
      "({}).\n"
      "# One pitch of the conveyor, periodic in z, the same model as `screwflow dem`.\n"
      "# Run it with ./run.sh [ranks]; import it with `screwflow import-liggghts DIR --case "
      "CASE`.\n"
      "#\n"
      "# Geometry: r_b = {} m, r_s = {} m, pitch p = {} m, flight axial thickness {} m, tip at\n"
      "#   r_b - clearance = {} m. Flight and shaft: STL meshes made by screwflow (chord tolerance "
      "{} m,\n"
      "#   achieved sagitta {} m, {} segments per turn); barrel: primitive zcylinder.\n"
      "# Atom types: 1 particles, 2 barrel, 3 shaft, 4 flight.\n"
      "# Contact: k_n = {} N/m, k_t = {} N/m, gamma_n = {} N s/m, gamma_t = {} N s/m (absolute,\n"
      "#   the same for every pair and wall), restitution of a d_p pair {}, contact time {} s.\n"
      "# Friction: particle {}, barrel {}, shaft {}, flight {}.\n"
      "# Protocol: {} particles start on a lattice at {} of their diameters, grow without gravity\n"
      "#   over {} steps (fix adapt), settle {} steps{}; then the screw turns at {} rad/s\n"
      "#   ({} steps per turn): {} start-up steps, then {} averaging steps with particle dumps "
      "every\n"
      "#   {} steps. Time step {} s.\n\n",
      one_line(c.name), one_line(c.source), g6(rb), g6(g.shaft_radius_m), g6(g.pitch_m),
      g6(g.flight_thickness_m), g6(rb - g.clearance_m), g6(plan.meshes.chord_tolerance_m),
      g6(plan.meshes.max_sagitta_m), plan.meshes.segments_per_turn, g6(k.normal_stiffness_n_m),
      g6(k.tangential_stiffness_n_m), g6(k.normal_damping_n_s_m), g6(k.tangential_damping_n_s_m),
      g6(k.restitution), g6(k.contact_time_s), g6(k.particle_friction), g6(k.barrel_friction),
      g6(k.shaft_friction), g6(k.flight_friction), plan.particles, g6(pk.growth_start),
      plan.fill_steps, plan.settle_steps,
      d.gravity ? fmt::format(" with gravity {} m/s^2 along -y", g6(d.gravity_m_s2))
                : std::string(" (no gravity)"),
      g6(omega), plan.steps_per_turn, plan.startup_steps, plan.average_steps, plan.dump_every,
      g6(plan.time_step_s));

  in +=
      "log             log.screwflow\n"
      "atom_style      granular\n"
      "atom_modify     map array\n"
      "boundary        f f p\n"
      "newton          off\n"
      "communicate     single vel yes\n"
      "units           si\n"
      "# Split the domain along the axis only: each rank holds a slab of the pitch.\n"
      "processors      1 1 *\n"
      "read_data       particles.data\n";
  in += fmt::format("neighbor        {} bin\nneigh_modify    delay 0 every 1 check no\n\n",
                    g17(skin_fill));

  in += "# Contact parameters per type pair (1 particle, 2 barrel, 3 shaft, 4 flight).\n";
  const double kn = k.normal_stiffness_n_m, kt = k.tangential_stiffness_n_m;
  const double gn = k.normal_damping_n_s_m, gt = k.tangential_damping_n_s_m;
  in += "fix m_kn all property/global kn peratomtypepair 4" + pair_matrix(kn, kn, kn, kn) + "\n";
  in += "fix m_kt all property/global kt peratomtypepair 4" + pair_matrix(kt, kt, kt, kt) + "\n";
  in += "fix m_gn all property/global gamman_abs peratomtypepair 4" + pair_matrix(gn, gn, gn, gn) +
        "\n";
  in += "fix m_gt all property/global gammat_abs peratomtypepair 4" + pair_matrix(gt, gt, gt, gt) +
        "\n";
  in += "fix m_mu all property/global coefficientFriction peratomtypepair 4" +
        pair_matrix(k.particle_friction, k.barrel_friction, k.shaft_friction, k.flight_friction) +
        "\n\n";

  in += "pair_style      gran " + wall_model() + " absolute_damping on\n";
  in += "pair_coeff      * *\n";
  in += fmt::format("timestep        {}\n\n", g17(plan.time_step_s));

  in += "# Walls. store_force keeps each particle's force from each wall (f_force_<fix id>).\n";
  in += "fix shaft all mesh/surface/stress file shaft.stl type 3\n";
  in += "fix flight all mesh/surface/stress file flight.stl type 4\n";
  in += fmt::format(
      "fix wbarrel all wall/gran {} primitive type 2 zcylinder {} 0 0 store_force yes "
      "absolute_damping on\n",
      wall_model(), g17(rb));
  // LIGGGHTS 3.8 allows one mesh wall fix: shaft and flight share it (their forces on each particle
  // are summed in f_force_wscrew; each mesh's per-triangle stresses stay separate).
  in += "fix wscrew all wall/gran " + wall_model() +
        " mesh n_meshes 2 meshes shaft flight store_force yes absolute_damping on\n\n";

  in += "fix integr all nve/sphere\n";
  in += "compute rke all erotate/sphere\n";
  in += "thermo_style    custom step atoms ke c_rke\n";
  in += fmt::format("thermo          {}\n", std::max<long long>(1, plan.steps_per_turn / 10));
  in += "thermo_modify   lost ignore norm no\n\n";

  // fix adapt with `scale yes` crashes LIGGGHTS 3.8 (segfault in the first step), so each size
  // class is a group (an id range) with its own diameter variable. The growth is split into
  // kGrowthRuns runs so that the neighbour cutoff (set from the largest radius at the start of each
  // run) needs only a small extra skin.
  const long long runs = std::min<long long>(kGrowthRuns, plan.fill_steps);
  in += fmt::format(
      "# Filling: every diameter grows linearly in time from {} of its final value to the final\n"
      "# value over {} steps, without gravity, with the screw at rest.\n",
      g17(pk.growth_start), plan.fill_steps);
  in += fmt::format("variable        grow equal {}+{}*step/{}\n", g17(pk.growth_start),
                    g17(1.0 - pk.growth_start), plan.fill_steps);
  {
    long long first = 1;
    for (std::size_t cl = 0; cl < d.size_distribution.size(); ++cl) {
      long long count = 0;
      for (const InitialParticle& q : pk.particles) count += (q.size_class == static_cast<int>(cl));
      if (count == 0) continue;
      const double dia = d.size_distribution[cl].first * d.particle_diameter_m;
      in += fmt::format("group           size{} id <> {} {}\n", cl + 1, first, first + count - 1);
      in += fmt::format("variable        d{} equal {}*v_grow\n", cl + 1, g17(dia));
      in += fmt::format("fix grow{} size{} adapt 1 atom diameter v_d{} reset no\n", cl + 1, cl + 1,
                        cl + 1);
      first += count;
    }
  }
  for (long long r = 0; r < runs; ++r) {
    const long long n_run = plan.fill_steps * (r + 1) / runs - plan.fill_steps * r / runs;
    in += fmt::format("run             {}\n", n_run);
  }
  for (std::size_t cl = 0; cl < d.size_distribution.size(); ++cl) {
    bool any = false;
    for (const InitialParticle& q : pk.particles)
      any = any || (q.size_class == static_cast<int>(cl));
    if (any) in += fmt::format("unfix grow{}\n", cl + 1);
  }
  in += fmt::format("neighbor        {} bin\nneigh_modify    delay 0 every 1 check yes\n",
                    g17(plan.neighbor_skin_m));
  if (d.gravity)
    in += fmt::format("fix gravi all gravity {} vector 0.0 -1.0 0.0\n", g17(d.gravity_m_s2));
  in += fmt::format("run             {}\n", plan.settle_steps);
  in += "write_dump      all custom post/filled.dump id radius x y z vx vy vz\n\n";

  in += fmt::format(
      "# Rotation at omega = {} rad/s about +z (period {} s): shaft and flight together.\n",
      g17(omega), g17(period_s));
  in += fmt::format(
      "fix rot_shaft all move/mesh mesh shaft rotate origin 0. 0. 0. axis 0. 0. 1. period {}\n",
      g17(period_s));
  in += fmt::format(
      "fix rot_flight all move/mesh mesh flight rotate origin 0. 0. 0. axis 0. 0. 1. period {}\n",
      g17(period_s));
  in += fmt::format("run             {}\n\n", plan.startup_steps);

  in +=
      "# Averaging: particle snapshots (with each wall's force on every particle and the contact\n"
      "# virial), the flight's total force and torque, and per-triangle flight stresses for "
      "viewing.\n";
  in += "compute str all stress/atom pair\n";
  in += fmt::format(
      "dump dpart all custom {} post/particles_*.dump id radius x y z vx vy vz omegax omegay "
      "omegaz "
      "f_force_wbarrel[1] f_force_wbarrel[2] f_force_wbarrel[3] f_force_wscrew[1] "
      "f_force_wscrew[2] "
      "f_force_wscrew[3] c_str[1] c_str[2] c_str[3] c_str[4] c_str[5] c_str[6]\n",
      plan.dump_every);
  in += "dump_modify dpart sort id\n";
  in += fmt::format("dump dmesh all mesh/vtk {} post/screw_*.vtk stress id shaft flight\n",
                    plan.dump_every);
  in +=
      "variable ffx equal f_flight[1]\nvariable ffy equal f_flight[2]\nvariable ffz equal "
      "f_flight[3]\n";
  in +=
      "variable ftx equal f_flight[4]\nvariable fty equal f_flight[5]\nvariable ftz equal "
      "f_flight[6]\n";
  in += fmt::format(
      "fix fprint all print {} \"${{ffx}} ${{ffy}} ${{ffz}} ${{ftx}} ${{fty}} ${{ftz}}\" file "
      "post/flight_force.txt screen no title \"# flight force (N) and torque about the origin "
      "(N m): fx fy fz tx ty tz, every {} steps\"\n",
      plan.dump_every, plan.dump_every);
  in += fmt::format("run             {}\n", plan.average_steps);

  std::string run_sh =
      "#!/bin/sh\n"
      "# Runs in.screwflow with LIGGGHTS: ./run.sh [RANKS] (default 1). Written by screwflow.\n"
      "set -e\n"
      "cd \"$(dirname \"$0\")\"\n"
      "N=\"${1:-1}\"\n"
      "mkdir -p post\n"
      "EXTRA=\"\"\n"
      "if [ \"$(id -u)\" = 0 ]; then EXTRA=\"--allow-run-as-root\"; fi\n"
      "# Oversubscription is allowed so that N may exceed the slots MPI detects; stdbuf keeps the\n"
      "# screen file complete when LIGGGHTS aborts.\n"
      "exec stdbuf -oL mpirun $EXTRA --oversubscribe -np \"$N\" liggghts -in in.screwflow -echo "
      "none "
      "-screen screen.screwflow -nocite\n";

  nlohmann::json j;
  j["format"] = "screwflow-liggghts-export 1";
  j["case"] = c.name;
  j["case_source"] = c.source;
  j["particles"] = plan.particles;
  j["time_step_s"] = plan.time_step_s;
  j["fill_steps"] = plan.fill_steps;
  j["settle_steps"] = plan.settle_steps;
  j["startup_steps"] = plan.startup_steps;
  j["average_steps"] = plan.average_steps;
  j["steps_per_turn"] = plan.steps_per_turn;
  j["dump_every"] = plan.dump_every;
  j["rotation_start_step"] = plan.rotation_start_step;
  j["average_start_step"] = plan.average_start_step;
  j["free_volume_m3"] = plan.free_volume_m3;
  j["solid_fraction"] = plan.solid_fraction;
  j["growth_start"] = plan.growth_start;
  j["lattice_spacing_m"] = pk.lattice_spacing_m;
  j["mesh"] = {{"chord_tolerance_m", plan.meshes.chord_tolerance_m},
               {"max_sagitta_m", plan.meshes.max_sagitta_m},
               {"segments_per_turn", plan.meshes.segments_per_turn},
               {"radial_segments", plan.meshes.radial_segments},
               {"thickness_segments", plan.meshes.thickness_segments},
               {"flight_triangles", plan.meshes.flight.triangles.size()},
               {"shaft_triangles", plan.meshes.shaft.triangles.size()}};
  j["contact"] = {{"reference_mass_kg", k.reference_mass_kg},
                  {"normal_stiffness_n_m", k.normal_stiffness_n_m},
                  {"tangential_stiffness_n_m", k.tangential_stiffness_n_m},
                  {"normal_damping_n_s_m", k.normal_damping_n_s_m},
                  {"tangential_damping_n_s_m", k.tangential_damping_n_s_m},
                  {"restitution", k.restitution},
                  {"contact_time_s", k.contact_time_s},
                  {"particle_friction", k.particle_friction},
                  {"barrel_friction", k.barrel_friction},
                  {"shaft_friction", k.shaft_friction},
                  {"flight_friction", k.flight_friction}};

  deck.files.emplace_back("in.screwflow", std::move(in));
  deck.files.emplace_back("particles.data", data_file(c, pk, pk.growth_start));
  deck.files.emplace_back("flight.stl", to_ascii_stl(plan.meshes.flight));
  deck.files.emplace_back("shaft.stl", to_ascii_stl(plan.meshes.shaft));
  deck.files.emplace_back("run.sh", std::move(run_sh));
  deck.files.emplace_back("screwflow_export.json", j.dump(2) + "\n");
  return deck;
}

void write_deck(const Deck& deck, const std::string& dir, bool replace) {
  // The deck appears whole or not at all: written into a staging directory beside dir and renamed
  // into place (an existing deck, recognised by screwflow_export.json, only with replace).
  StagedDirectory staged(dir, "screwflow_export.json", replace);
  const std::string& tmp = staged.staging();
  ensure_writable_directory(tmp + "/post");
  for (const auto& [name, content] : deck.files) {
    const std::string path = tmp + "/" + name;
    write_file_atomic(path, content);
    if (name == "run.sh" && ::chmod(path.c_str(), 0755) != 0)
      throw std::runtime_error("cannot make " + dir + "/run.sh executable");
  }
  staged.commit();
}

}  // namespace screwflow::liggghts
