// The wall cell's lateral stress control against closed forms and balances that do not depend on
// its output: the capped barostat strains the period at exactly its cap when nothing pushes back
// (ln L = -c t, every particle scaled affinely), the layer kinetic sum is the variance about the
// layer's mean velocity, the cell's sigma_yy equals the wall normal stress (the virial theorem for
// a slab between a wall and a rigid top), the barostat holds an imposed K, and a cell held at its
// own natural K slips like the uncontrolled one. Tiny soft cells: a few seconds each.

#include <catch2/catch.hpp>

#include <cmath>
#include <string>

#include "rheometry/cell.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/rheometry/rheometry.hpp"

using namespace screwflow;
using namespace screwflow::rheometry;

namespace {

constexpr double kMass = 2500.0 * 3.14159265358979323846 * 1e-9 / 6.0;  // d = 1 mm

CaseSpec small_case() {
  CaseSpec c = load_case(std::string(SCREWFLOW_SOURCE_DIR) + "/tests/dem/data/small.toml");
  c.dem.particle_friction = 0.5;
  c.dem.time_step_fraction = 0.1;
  return c;
}

CellOptions quick_wall(std::uint64_t seed) {
  CellOptions o;
  o.particles = 400;
  o.inertial_number = 0.03;
  o.pressure_pa = 128.4 / 1e-3 / 300.0;  // stiffness number 300
  o.transient_strain = 1.0;
  o.average_strain = 1.5;
  o.seed = seed;
  // On a 0.5 wall the wall layer rolls; small cells on a 0.3 wall may lock into a block that
  // slides at the contact friction.
  o.wall_friction = 0.5;
  return o;
}

}  // namespace

TEST_CASE("The lateral barostat strains the period at its cap when no stress opposes it",
          "[rheometry]") {
  for (const int axis : {0, 2}) {
    CellConfig cfg;
    cfg.box.lx = 6e-3, cfg.box.ly = 6e-3, cfg.box.lz = 5e-3;
    cfg.box.periodic_y = false;
    cfg.pair.kn = 128.0;
    cfg.pair.kt = 128.0 * 2.0 / 7.0;
    cfg.pair.mu = 0.5;
    cfg.wall = cfg.pair;
    cfg.dt_s = 2e-5;
    cfg.skin_m = 3e-4;
    cfg.barostat = true;
    cfg.pressure_pa = 100.0;
    cfg.barostat_gain = 1e-3 / (5.0 * 128.0 * 2e-5);
    const double cap = 0.7;  // 1/s
    cfg.lateral_axis = axis;
    cfg.lateral_stress_pa = 100.0;  // far above the zero stress of a dilute gas: the cap binds
    cfg.lateral_rate_cap = cap;
    Cell cell(cfg);
    // Four particles far apart (no contacts, no wall), two frozen at the top; one pair in the
    // same layer moving at U +- v in x, the layer's kinetic sum is then 2 m v^2 exactly.
    const double U = 0.02, v = 0.003;
    const int a = cell.add_particle(1e-3, 2e-3, 1e-3, 0.5e-3, kMass);
    const int b = cell.add_particle(4e-3, 2.1e-3, 3.5e-3, 0.5e-3, kMass);
    const int f1 = cell.add_particle(2e-3, 5e-3, 2e-3, 0.5e-3, kMass);
    const int f2 = cell.add_particle(5e-3, 5e-3, 4e-3, 0.5e-3, kMass);
    const double w0[3] = {0, 0, 0};
    const double va[3] = {U + v, 0, 0}, vb[3] = {U - v, 0, 0};
    cell.set_velocity(a, va, w0);
    cell.set_velocity(b, vb, w0);
    cell.freeze(f1);
    cell.freeze(f2);
    cell.prepare();
    const double l0 = axis == 0 ? cell.box().lx : cell.box().lz;
    const double frac0 = cell.pos(f1)[axis] / l0;
    const int steps = 500;
    for (int k = 0; k < steps; ++k) cell.step();
    const double l1 = axis == 0 ? cell.box().lx : cell.box().lz;
    INFO("axis " << axis);
    // sigma_aa = kinetic / V is about 1e-6 Pa here, far below the 100 Pa imposed: full cap.
    CHECK(std::log(l1 / l0) == Approx(-cap * steps * cfg.dt_s).epsilon(1e-9));
    // Affine: a frozen particle keeps its fractional position along the axis.
    CHECK(cell.pos(f1)[axis] / l1 == Approx(frac0).epsilon(1e-9));
    // The other period and the top's height are untouched (nothing pushes the top).
    CHECK((axis == 0 ? cell.box().lz : cell.box().lx) == (axis == 0 ? 5e-3 : 6e-3));
    if (axis == 0) {
      // Layer kinetic sum about the layer's mean: 2 m v^2 in x, nothing in y and z.
      CHECK(cell.kinetic_sum()[0] == Approx(2 * kMass * v * v).epsilon(1e-9));
      CHECK(cell.kinetic_sum()[1] == Approx(0.0).margin(1e-30));
    }
  }
}

TEST_CASE("The wall cell's sigma_yy is its wall normal stress, and K and K_perp are reported",
          "[rheometry]") {
  const CellResult r = run_wall_point(small_case(), quick_wall(11));
  REQUIRE(r.status == RunStatus::completed);
  INFO("sigma_yy " << r.stress_yy_pa << " Pa, wall " << r.normal_stress_pa << " +- "
                   << r.normal_stress_se << " Pa; K " << r.slip_ratio << " +- " << r.slip_ratio_se
                   << ", K_perp " << r.transverse_ratio << " +- " << r.transverse_ratio_se);
  // Virial theorem for the mobile particles between the wall and the rigid top: the contact virial
  // (wall contacts from their contact point) over Lx Lz H is the top's stress, i.e. the wall's.
  CHECK(r.stress_yy_pa == Approx(r.normal_stress_pa).epsilon(0.05));
  CHECK(r.slip_ratio > 0.2);
  CHECK(r.slip_ratio < 3.0);
  CHECK(r.transverse_ratio > 0.2);
  CHECK(r.transverse_ratio < 3.0);
  CHECK(r.slip_ratio_se > 0);
  CHECK(r.lateral_strain == 0.0);  // uncontrolled: the periods do not move
}

TEST_CASE("The lateral barostat holds an imposed K, and at the natural K the slip is unchanged",
          "[rheometry]") {
  const CaseSpec c = small_case();
  // Two replicas uncontrolled, then the same packings (same seeds) held at the natural K.
  double mu_free = 0, se_free = 0, k_free = 0, lx_free = 0;
  for (const std::uint64_t seed : {21, 22}) {
    const CellResult f = run_wall_point(c, quick_wall(seed));
    REQUIRE(f.status == RunStatus::completed);
    mu_free += f.wall_mu / 2, se_free += f.wall_mu_se * f.wall_mu_se / 4;
    k_free += f.slip_ratio / 2, lx_free = f.cell_x_m;
  }
  se_free = std::sqrt(se_free);
  const double k_nat = std::round(k_free * 100) / 100;
  double mu_held = 0, se_held = 0;
  for (const std::uint64_t seed : {21, 22}) {
    CellOptions o = quick_wall(seed);
    o.lateral = Lateral::slip;
    o.lateral_ratio = k_nat;
    o.lateral_rate_cap = 1.0;
    const CellResult r = run_wall_point(c, o);
    REQUIRE(r.status == RunStatus::completed);
    INFO("natural K " << k_free << ", imposed " << k_nat << ", measured " << r.slip_ratio << " +- "
                      << r.slip_ratio_se << ", ln Lx change " << r.lateral_strain);
    // sigma_xx / P is imposed; the ratio to the measured wall stress differs by its error.
    CHECK(std::fabs(r.slip_ratio * r.normal_stress_pa / r.pressure_pa - k_nat) <
          3 * r.slip_ratio_se + 0.01 * k_nat);
    CHECK(std::fabs(r.lateral_strain) < 0.05);
    CHECK(r.cell_x_m == Approx(lx_free).epsilon(0.05));
    mu_held += r.wall_mu / 2, se_held += r.wall_mu_se * r.wall_mu_se / 4;
  }
  se_held = std::sqrt(se_held);
  INFO("slip limit uncontrolled " << mu_free << " +- " << se_free << ", held at K = " << k_nat
                                  << ": " << mu_held << " +- " << se_held);
  CHECK(std::fabs(mu_held - mu_free) < 3 * std::hypot(se_free, se_held));
}

TEST_CASE("The transverse barostat holds an imposed K_perp and leaves the slip period alone",
          "[rheometry]") {
  const CaseSpec c = small_case();
  const double lx_free = run_wall_point(c, quick_wall(21)).cell_x_m;
  // About 20 % above the natural K_perp of these cells (0.7 - 0.8).
  CellOptions o = quick_wall(23);
  o.lateral = Lateral::transverse;
  o.lateral_ratio = 0.9;
  o.lateral_rate_cap = 1.0;
  const CellResult t = run_wall_point(c, o);
  REQUIRE(t.status == RunStatus::completed);
  INFO("K_perp imposed 0.9: " << t.transverse_ratio << " +- " << t.transverse_ratio_se
                              << ", ln Lz change " << t.lateral_strain);
  CHECK(std::fabs(t.transverse_ratio * t.normal_stress_pa / t.pressure_pa - 0.9) <
        3 * t.transverse_ratio_se + 0.01 * 0.9);
  CHECK(t.cell_x_m == Approx(lx_free).epsilon(1e-9));  // the other period stays
}

TEST_CASE("Bad lateral options are InputError naming the key, the value and the rule",
          "[rheometry]") {
  const CaseSpec c = small_case();
  auto message = [&](const CellOptions& o) {
    try {
      run_wall_point(c, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CellOptions o = quick_wall(1);
  o.lateral = Lateral::slip;
  for (const double bad : {0.0, 0.05, 20.0, std::nan("")}) {
    o.lateral_ratio = bad;
    const std::string m = message(o);
    INFO(m);
    CHECK(m.find("wall_lateral_ratio") != std::string::npos);
    CHECK(m.find("[0.1, 10]") != std::string::npos);
  }
  o.lateral_ratio = 1.0;
  o.lateral_rate_cap = 0;
  CHECK(message(o).find("wall_lateral_rate_cap") != std::string::npos);
  CHECK(lateral_from_string("transverse", "x", "k") == Lateral::transverse);
  try {
    lateral_from_string("diagonal", "command line", "--wall-lateral-direction");
    FAIL("no error");
  } catch (const InputError& e) {
    const std::string m = e.what();
    CHECK(m.find("--wall-lateral-direction") != std::string::npos);
    CHECK(m.find("diagonal") != std::string::npos);
  }
}

TEST_CASE("points.csv keeps the lateral columns and still reads the older files", "[rheometry]") {
  Row w;
  w.kind = "wall";
  w.surface = "barrel";
  w.wall_friction = 0.5;
  w.target_inertial_number = 0.01;
  w.lateral = Lateral::transverse;
  w.lateral_target = 1.5;
  w.r.slip_ratio = 1.25;
  w.r.slip_ratio_se = 0.01;
  w.r.transverse_ratio = 1.49;
  w.r.lateral_strain = -0.03;
  w.r.profile_u_m_s = {0.1, 0.2};
  const auto back = parse_csv(csv_header() + csv_row(w), "p.csv");
  REQUIRE(back.size() == 1);
  CHECK(back[0].lateral == Lateral::transverse);
  CHECK(back[0].lateral_target == 1.5);
  CHECK(back[0].r.slip_ratio == 1.25);
  CHECK(back[0].r.transverse_ratio == 1.49);
  CHECK(back[0].r.lateral_strain == -0.03);
  // An older file: the header and rows end at profile_u_m_s.
  std::string h = csv_header(), row = csv_row(w);
  const std::string old_h = h.substr(0, h.find(",lateral,")) + "\n";
  std::string old_row = row;
  for (int k = 0; k < 8; ++k) old_row = old_row.substr(0, old_row.rfind(','));
  const auto old = parse_csv(old_h + old_row + "\n", "old.csv");
  REQUIRE(old.size() == 1);
  CHECK(old[0].lateral == Lateral::none);
  CHECK(old[0].r.profile_u_m_s.size() == 2);
  // Inverse-variance mean: (1/0.01^2 * 1 + 1/0.02^2 * 2) / (1/0.01^2 + 1/0.02^2) = 1.2.
  const auto [m, se] = weighted_mean({{1.0, 0.01}, {2.0, 0.02}});
  CHECK(m == Approx(1.2));
  CHECK(se == Approx(1.0 / std::sqrt(1e4 + 2.5e3)));
}
