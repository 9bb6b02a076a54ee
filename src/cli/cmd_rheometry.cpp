// screwflow rheometry CASE --out DIR: mu(I) and phi(I) of the case's [dem] particles in a
// Lees-Edwards simple-shear cell, and their slip limit on the case's walls (rheometry.hpp).
//
// Writes DIR/points.csv (one row per finished (point, replica), rewritten atomically after each),
// DIR/rheology.toml (fits and slip limits with standard errors), DIR/rheology.png (gnuplot).
// Exit status: 0 done; 1 a cell failed or a file could not be written; 2 bad input; 130 / 143 / 129
// interrupted by SIGINT / SIGTERM / SIGHUP (points.csv keeps the finished rows; --resume skips them).

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include <fmt/format.h>

#include "common.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "screwflow/report/interrupt.hpp"
#include "screwflow/rheometry/rheometry.hpp"

namespace screwflow::cli {

namespace {

struct RheometryArgs {
  CaseArgs c;
  std::string out;
  int replicas = 2;
  std::vector<double> points{1e-3, 3e-3, 1e-2, 3e-2, 1e-1};
  std::vector<double> wall_points{1e-2};
  int particles = 500;
  int wall_particles = 400;
  double pressure = 0;
  double transient_strain = 1.0;
  double average_strain = 2.0;
  int threads = 1;
  bool resume = false;
  bool no_wall = false;
  bool no_bulk = false;
  bool quiet = false;
  std::vector<double> lateral_ratios;
  std::string lateral_direction = "slip";
  double wall_stiffness_number = 0;
  double lateral_rate_cap = rheometry::kLateralRateCap;
};

std::atomic<int> g_hangup{0};
extern "C" void on_hangup(int) {
  g_hangup.store(1);
}

bool stop_now() {
  return interrupt_signal() != 0 || g_hangup.load() != 0;
}

struct Job {
  rheometry::Row row;  // kind, surface, friction, point, replica, seed
};

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string key_of(const rheometry::Row& w) {
  std::string k = w.kind + "/" + w.surface + "/" + fmt::format("{:.6g}", w.target_inertial_number) +
                  "/" + std::to_string(w.replica);
  if (w.lateral != rheometry::Lateral::none)
    k += std::string("/") + rheometry::to_string(w.lateral) +
         fmt::format("{:.6g}", w.lateral_target);
  return k;
}

// The three surfaces and their contact friction, in the order of the jobs and of rheology.toml.
struct Surface {
  const char* name;
  double mu;
};
std::array<Surface, 3> surfaces_of(const CaseSpec& c) {
  return {
      {{"barrel", c.friction.barrel}, {"shaft", c.friction.shaft}, {"flight", c.friction.flight}}};
}

// The largest strain of one cell (its steps: rheometry::kMaxCellSteps).
constexpr double kMaxStrain = 1000;

// The options' ranges, checked before any work (UsageError -> exit 2), in the order they are
// reported.
void check_options(const RheometryArgs& a) {
  auto bad = [](const std::string& what) { throw UsageError(what); };
  if (a.replicas < 1 || a.replicas > 100)
    bad("--replicas = " + std::to_string(a.replicas) + ": must be in [1, 100]");
  if (a.threads < 1 || a.threads > 256)
    bad("--threads = " + std::to_string(a.threads) + ": must be in [1, 256]");
  if (a.points.empty()) bad("--points: at least one inertial number");
  for (double i : a.points)
    if (!(i > 0 && i <= 1)) bad(fmt::format("--points: {} must be in (0, 1]", i));
  for (double i : a.wall_points)
    if (!(i > 0 && i <= 1)) bad(fmt::format("--wall-points: {} must be in (0, 1]", i));
  // A point given twice ran its cells twice and counted once in the fits (0.1,0.1,0.1,0.1 ran four
  // cells for one inertial number); replicas are --replicas.
  for (const auto* list : {&a.points, &a.wall_points}) {
    std::vector<double> sorted = *list;
    std::sort(sorted.begin(), sorted.end());
    const auto twice = std::adjacent_find(sorted.begin(), sorted.end());
    if (twice != sorted.end())
      bad(fmt::format("{}: {} is given twice (more cells at one inertial number are --replicas)",
                      list == &a.points ? "--points" : "--wall-points", *twice));
  }
  if (!(a.pressure >= 0 && std::isfinite(a.pressure)))
    bad(fmt::format("--pressure = {}: must be a finite number >= 0", a.pressure));
  for (double kr : a.lateral_ratios)
    if (!(kr >= 0.1 && kr <= 10))
      bad(fmt::format("--wall-lateral-ratios: {} must be in [0.1, 10]", kr));
  if (a.lateral_direction != "slip" && a.lateral_direction != "transverse")
    bad("--wall-lateral-direction = " + a.lateral_direction + ": must be slip or transverse");
  if (a.wall_stiffness_number != 0 && !(a.wall_stiffness_number >= rheometry::kMinStiffnessNumber &&
                                        a.wall_stiffness_number <= rheometry::kMaxStiffnessNumber))
    bad(fmt::format("--wall-stiffness-number = {}: must be in [{:g}, {:g}]",
                    a.wall_stiffness_number, rheometry::kMinStiffnessNumber,
                    rheometry::kMaxStiffnessNumber));
  if (!(a.lateral_rate_cap > 0 && a.lateral_rate_cap <= 1))
    bad(fmt::format("--wall-lateral-rate-cap = {}: must be in (0, 1]", a.lateral_rate_cap));
  if (a.no_bulk && a.no_wall) bad("--no-bulk with --no-wall: nothing to run");
  if (a.particles < 20 || a.particles > 20000)
    bad("--particles = " + std::to_string(a.particles) + ": must be in [20, 20000]");
  if (a.wall_particles < 50 || a.wall_particles > 20000)
    bad("--wall-particles = " + std::to_string(a.wall_particles) + ": must be in [50, 20000]");
  if (!(a.transient_strain >= 0 && a.transient_strain <= kMaxStrain))
    bad(fmt::format("--transient-strain = {}: must be in [0, {}]", a.transient_strain, kMaxStrain));
  if (!(a.average_strain > 0 && a.average_strain <= kMaxStrain))
    bad(fmt::format("--average-strain = {}: must be in (0, {}]", a.average_strain, kMaxStrain));
}

// The time steps of a cell sheared at inertial number i under normal stress pressure: the strains
// over the strain of one step, gamma_dot dt with gamma_dot = I sqrt(P / rho_p) / d_p. Refused
// beyond rheometry::kMaxCellSteps (a tiny I, 1e-300, would otherwise overflow the step count).
void check_cell_steps(const RheometryArgs& a, const CaseSpec& c, const dem::ContactParameters& k,
                      const char* option, double i, double pressure) {
  const double per_step = i * std::sqrt(pressure / c.material.particle_density_kg_m3) /
                          c.dem.particle_diameter_m * k.time_step_s;
  const double steps = (a.transient_strain + a.average_strain) / per_step;
  if (!(steps <= rheometry::kMaxCellSteps))
    throw UsageError(fmt::format(
        "{}: {} needs {:.3g} time steps a cell (strain {} at {:.3g} a step), more than {:.0e}: "
        "raise the inertial number or lower --transient-strain and --average-strain",
        option, i, steps, a.transient_strain + a.average_strain, per_step,
        rheometry::kMaxCellSteps));
}

// The imposed normal stresses (Pa): of the simple-shear cells, --pressure or k_n / (kappa_0 d_p)
// (kappa_0 = rheometry::kDefaultStiffnessNumber); of the wall cells, k_n / (kappa d_p) with kappa
// = --wall-stiffness-number, else the same.
struct NormalStresses {
  double bulk = 0.0, wall = 0.0;
};
NormalStresses normal_stresses(const RheometryArgs& a, const CaseSpec& c,
                               const dem::ContactParameters& k) {
  NormalStresses p;
  p.bulk = a.pressure > 0 ? a.pressure
                          : k.normal_stiffness_n_m /
                                (c.dem.particle_diameter_m * rheometry::kDefaultStiffnessNumber);
  p.wall = a.wall_stiffness_number > 0
               ? k.normal_stiffness_n_m / (c.dem.particle_diameter_m * a.wall_stiffness_number)
               : p.bulk;
  // The same range of stiffness numbers as --wall-stiffness-number.
  const double kappa = k.normal_stiffness_n_m / (c.dem.particle_diameter_m * p.bulk);
  const double pa_per_kappa = k.normal_stiffness_n_m / c.dem.particle_diameter_m;
  if (a.pressure > 0 &&
      !(kappa >= rheometry::kMinStiffnessNumber && kappa <= rheometry::kMaxStiffnessNumber))
    throw UsageError(fmt::format(
        "--pressure = {} Pa: its stiffness number k_n / (P d_p) = {:.4g} must be in [{:g}, {:g}] "
        "(P in [{:.4g}, {:.4g}] Pa for these particles)",
        a.pressure, kappa, rheometry::kMinStiffnessNumber, rheometry::kMaxStiffnessNumber,
        pa_per_kappa / rheometry::kMaxStiffnessNumber,
        pa_per_kappa / rheometry::kMinStiffnessNumber));
  return p;
}

// --resume: the completed rows of csv_path (none without --resume or the file).
std::vector<rheometry::Row> resumed_rows(const RheometryArgs& a, const std::string& csv_path,
                                         const NormalStresses& p) {
  std::vector<rheometry::Row> rows;
  if (!a.resume || !std::filesystem::exists(csv_path)) return rows;
  for (auto& w : rheometry::parse_csv(read_text(csv_path), csv_path)) {
    if (w.r.status != rheometry::RunStatus::completed) continue;
    // A finished cell counts only if it ran at the normal stress this run imposes, or it would be
    // averaged with the new ones. points.csv keeps the measured normal stress, which the barostat
    // holds within a few per cent of the imposed one: a factor 1.5 apart means another --pressure
    // or --wall-stiffness-number.
    const double want = w.kind == "wall" ? p.wall : p.bulk;
    const double ratio = w.r.normal_stress_pa / want;
    if (!(ratio > 1 / 1.5 && ratio < 1.5))
      throw UsageError(
          fmt::format("--resume: {} holds {} cells at a normal stress of {:.4g} Pa, this run "
                      "imposes {:.4g} Pa (another --pressure or --wall-stiffness-number); use "
                      "another --out",
                      csv_path, w.kind, w.r.normal_stress_pa, want));
    rows.push_back(std::move(w));
  }
  return rows;
}

// The cells still to run: every (point, replica) of the bulk, then of every wall with friction
// (one series per distinct friction: surfaces of equal friction share it), less those in done.
std::vector<rheometry::Row> plan_cells(const RheometryArgs& a, const CaseSpec& c,
                                       rheometry::Lateral lateral_dir,
                                       const std::vector<rheometry::Row>& done) {
  std::vector<rheometry::Row> todo;
  auto plan = [&](const std::string& kind, const std::string& surface, double mu, double i,
                  rheometry::Lateral lat = rheometry::Lateral::none, double kr = 0) {
    for (int r = 0; r < a.replicas; ++r) {
      rheometry::Row w;
      w.kind = kind;
      w.surface = surface;
      w.wall_friction = mu;
      w.target_inertial_number = i;
      w.replica = r;
      w.lateral = lat;
      w.lateral_target = kr;
      std::string tag = kind + surface + fmt::format("{:.6g}", mu);
      if (lat != rheometry::Lateral::none)
        tag += rheometry::to_string(lat) + fmt::format("{:.6g}", kr);
      w.seed = rheometry::replica_seed(c.dem.seed, tag, i, r);
      bool finished = false;
      for (const auto& d : done) finished = finished || key_of(d) == key_of(w);
      if (!finished) todo.push_back(w);
    }
  };
  if (!a.no_bulk)
    for (double i : a.points) plan("bulk", "", 0.0, i);
  if (a.no_wall) return todo;
  const auto surfaces = surfaces_of(c);
  for (std::size_t q = 0; q < 3; ++q) {
    bool seen = false;
    for (std::size_t p = 0; p < q; ++p) seen = seen || surfaces[p].mu == surfaces[q].mu;
    if (surfaces[q].mu > 0 && !seen)
      for (double i : a.wall_points) {
        plan("wall", surfaces[q].name, surfaces[q].mu, i);
        for (double kr : a.lateral_ratios)
          plan("wall", surfaces[q].name, surfaces[q].mu, i, lateral_dir, kr);
      }
  }
  return todo;
}

// SIGINT and SIGTERM (report/interrupt.hpp) and SIGHUP stop the cells at their next poll.
void install_signal_handlers() {
  install_interrupt_handlers();
  set_interrupt_polling(true);
  struct sigaction sa {};
  sa.sa_handler = on_hangup;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGHUP, &sa, nullptr);
}

// The options of one cell.
rheometry::CellOptions cell_options(const RheometryArgs& a, const NormalStresses& p,
                                    const rheometry::Row& w) {
  rheometry::CellOptions o;
  o.pressure_pa = p.bulk;
  o.transient_strain = a.transient_strain;
  o.average_strain = a.average_strain;
  o.inertial_number = w.target_inertial_number;
  o.seed = w.seed;
  o.stop_requested = stop_now;
  if (w.kind == "bulk") {
    o.particles = a.particles;
  } else {
    o.particles = a.wall_particles;
    o.pressure_pa = p.wall;
    o.wall_friction = w.wall_friction;
    o.lateral = w.lateral;
    o.lateral_ratio = w.lateral == rheometry::Lateral::none ? 1.0 : w.lateral_target;
    o.lateral_rate_cap = a.lateral_rate_cap;
  }
  return o;
}

// The line on stderr for one finished cell.
void print_cell(const rheometry::Row& w, int finished, int total) {
  std::fprintf(
      stderr,
      "rheometry: [%d/%d] %s %s I = %.3g replica %d%s: %s, I = %.4g, mu = %.4f +- %.4f, "
      "phi = %.4f, transient %.2f, %.1f CPU s %s\n",
      finished, total, w.kind.c_str(), w.surface.c_str(), w.target_inertial_number, w.replica,
      w.kind == "wall"
          ? fmt::format(" ({} K {:.3g}: K {:.3f}, K_perp {:.3f})", rheometry::to_string(w.lateral),
                        w.lateral_target, w.r.slip_ratio, w.r.transverse_ratio)
                .c_str()
          : "",
      rheometry::to_string(w.r.status), w.r.inertial_number, w.r.mu, w.r.mu_se, w.r.phi,
      w.r.transient_strain, w.r.cpu_seconds, w.r.message.c_str());
}

struct CellsRun {
  int total = 0, finished = 0;
  bool failed = false;       // a cell failed (its row is kept)
  bool interrupted = false;  // a signal stopped the run
};

// Runs the cells of todo on --threads threads, each finished row appended to rows and points.csv
// rewritten atomically after it (a failed write: std::runtime_error once the cells are done).
CellsRun run_cells(const RheometryArgs& a, const CaseSpec& c, const NormalStresses& p,
                   const std::vector<rheometry::Row>& todo, const std::string& csv_path,
                   std::vector<rheometry::Row>& rows) {
  install_signal_handlers();
  auto write_csv = [&]() {
    std::string text = rheometry::csv_header();
    for (const auto& w : rows) text += rheometry::csv_row(w);
    write_file_atomic(csv_path, text);
  };
  write_csv();
  CellsRun run;
  run.total = static_cast<int>(todo.size());
  bool interrupted = false;
  std::string write_error;
  std::exception_ptr cell_error;  // the first exception of a cell: none may leave the parallel loop
  std::atomic<bool> cell_failed{false};
  const bool quiet_run = a.quiet || quiet();
  if (!quiet_run)
    std::fprintf(stderr, "rheometry: %d cells to run (%zu done), P = %.4g Pa, %d thread(s)\n",
                 run.total, rows.size(), p.bulk, a.threads);
  // One cell: run it, then record its row and rewrite points.csv (one thread at a time).
  auto run_cell = [&](int q) {
    rheometry::Row w = todo[q];
    rheometry::CellOptions o = cell_options(a, p, w);
    if (!quiet_run && a.threads == 1)
      o.progress = [&](double done, double all) {
        char line[256];
        std::snprintf(line, sizeof line, "rheometry: %s %s I = %.3g replica %d: strain %.2f / %.2f",
                      w.kind.c_str(), w.surface.c_str(), w.target_inertial_number, w.replica, done,
                      all);
        progress(line);  // '\r' on a terminal, a line per update in a log
      };
    w.r = w.kind == "bulk" ? rheometry::run_shear_point(c, o) : rheometry::run_wall_point(c, o);
#pragma omp critical(rheometry_rows)
    {
      if (w.r.status == rheometry::RunStatus::interrupted) {
        interrupted = true;
      } else {
        run.failed = run.failed || w.r.status == rheometry::RunStatus::failed;
        rows.push_back(w);
        ++run.finished;
        try {
          write_csv();
        } catch (const std::exception& e) {
          write_error = e.what();
        }
        if (!quiet_run) progress_end();
        if (!quiet_run) print_cell(w, run.finished, run.total);
      }
    }
  };
#pragma omp parallel for schedule(dynamic, 1) num_threads(a.threads)
  for (int q = 0; q < run.total; ++q) {
    if (stop_now() || cell_failed) continue;
    try {
      run_cell(q);
    } catch (...) {
#pragma omp critical(rheometry_rows)
      if (!cell_error) cell_error = std::current_exception();
      cell_failed = true;
    }
  }
  set_interrupt_polling(false);
  // A cell's exception comes after points.csv was written: a failed computation (exit 1), not
  // bad input, whatever its type.
  if (cell_error) {
    try {
      std::rethrow_exception(cell_error);
    } catch (const std::exception& e) {
      throw std::runtime_error(std::string("a rheometry cell failed: ") + e.what());
    }
  }
  if (!write_error.empty()) throw std::runtime_error(write_error);
  run.interrupted = interrupted || stop_now();
  return run;
}

// The completed rows' summary of one point: bulk rows at inertial number i, or wall rows of
// friction mu at i in the series of lateral control lat at kr.
bool same_number(double x, double target) {
  return std::fabs(x / target - 1) < 1e-6;
}
std::vector<const rheometry::Row*> completed(const std::vector<rheometry::Row>& rows,
                                             const std::string& kind, double i) {
  std::vector<const rheometry::Row*> reps;
  for (const auto& w : rows)
    if (w.kind == kind && w.r.status == rheometry::RunStatus::completed &&
        same_number(w.target_inertial_number, i))
      reps.push_back(&w);
  return reps;
}
std::vector<rheometry::PointSummary> wall_series(const RheometryArgs& a,
                                                 const std::vector<rheometry::Row>& rows, double mu,
                                                 rheometry::Lateral lat, double kr) {
  std::vector<rheometry::PointSummary> pts;
  for (double i : a.wall_points) {
    std::vector<const rheometry::Row*> reps;
    for (const rheometry::Row* w : completed(rows, "wall", i))
      if (w->wall_friction == mu && w->lateral == lat &&
          (lat == rheometry::Lateral::none || same_number(w->lateral_target, kr)))
        reps.push_back(w);
    if (!reps.empty()) pts.push_back(rheometry::summarize_point(reps));
  }
  return pts;
}

// The weighted mean and its standard error of get(p) = (value, se) over the points.
template <class Get>
std::pair<double, double> mean_of(const std::vector<rheometry::PointSummary>& pts, Get get) {
  std::vector<std::pair<double, double>> v;
  for (const auto& p : pts) v.push_back(get(p));
  return rheometry::weighted_mean(v);
}
std::pair<double, double> mu_of(const rheometry::PointSummary& p) {
  return {p.mu, p.mu_se};
}
std::pair<double, double> k_of(const rheometry::PointSummary& p) {
  return {p.slip_ratio, p.slip_ratio_se};
}
std::pair<double, double> kp_of(const rheometry::PointSummary& p) {
  return {p.transverse_ratio, p.transverse_ratio_se};
}

// One wall's slip limit and lateral stress ratios: the uncontrolled series, then one per distinct
// --wall-lateral-ratios K (ascending) that has a completed point.
rheometry::WallSummary wall_summary(const RheometryArgs& a, const std::vector<rheometry::Row>& rows,
                                    const Surface& sf, rheometry::Lateral lateral_dir) {
  rheometry::WallSummary ws;
  ws.surface = sf.name;
  ws.friction = sf.mu;
  ws.simulated = sf.mu > 0 && !a.no_wall;
  if (!ws.simulated) return ws;
  ws.points = wall_series(a, rows, sf.mu, rheometry::Lateral::none, 0);
  std::tie(ws.slip_limit, ws.slip_limit_se) = mean_of(ws.points, mu_of);
  std::tie(ws.natural_slip_ratio, ws.natural_slip_ratio_se) = mean_of(ws.points, k_of);
  std::tie(ws.natural_transverse_ratio, ws.natural_transverse_ratio_se) = mean_of(ws.points, kp_of);
  std::vector<double> ks = a.lateral_ratios;
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  for (double kr : ks) {
    rheometry::LateralSummary l;
    l.lateral = lateral_dir;
    l.target = kr;
    l.points = wall_series(a, rows, sf.mu, lateral_dir, kr);
    if (l.points.empty()) continue;
    std::tie(l.slip_limit, l.slip_limit_se) = mean_of(l.points, mu_of);
    std::tie(l.slip_ratio, l.slip_ratio_se) = mean_of(l.points, k_of);
    std::tie(l.transverse_ratio, l.transverse_ratio_se) = mean_of(l.points, kp_of);
    for (const auto& p : l.points) {
      l.speed_ratio += p.slip_velocity_m_s / p.top_velocity_m_s / l.points.size();
      if (std::fabs(p.lateral_strain) > std::fabs(l.lateral_strain))
        l.lateral_strain = p.lateral_strain;
    }
    ws.lateral.push_back(l);
  }
  return ws;
}

// The fits of mu(I) and phi(I) over the bulk points and every wall's summary (a wall with friction
// is left out under --no-wall; a frictionless one is kept, exact).
rheometry::Summary summarize(const RheometryArgs& a, const CaseSpec& c,
                             const std::vector<rheometry::Row>& rows,
                             rheometry::Lateral lateral_dir) {
  rheometry::Summary s;
  for (const auto& w : rows) s.cpu_seconds += w.r.cpu_seconds;
  std::vector<rheometry::Point> mu_pts, phi_pts;
  for (double i : a.points) {
    const auto reps = completed(rows, "bulk", i);
    if (reps.empty()) continue;
    const rheometry::PointSummary p = rheometry::summarize_point(reps);
    s.bulk.push_back(p);
    mu_pts.push_back({p.inertial_number, p.mu, p.mu_se});
    phi_pts.push_back({p.inertial_number, p.phi, p.phi_se});
  }
  s.mu = rheometry::fit_mu_of_i(mu_pts);
  s.phi = rheometry::fit_phi_of_i(phi_pts);
  for (const Surface& sf : surfaces_of(c))
    if (!(sf.mu > 0 && a.no_wall)) s.walls.push_back(wall_summary(a, rows, sf, lateral_dir));
  return s;
}

// How the cells were run, for rheology.toml.
rheometry::Protocol protocol_of(const RheometryArgs& a, const CaseSpec& c,
                                const dem::ContactParameters& k, const NormalStresses& p) {
  rheometry::Protocol pr;
  pr.pressure_pa = p.bulk;
  pr.stiffness_number = k.normal_stiffness_n_m / (p.bulk * c.dem.particle_diameter_m);
  pr.wall_pressure_pa = p.wall;
  pr.wall_lateral_rate_cap = a.lateral_rate_cap;
  pr.wall_stiffness_number = k.normal_stiffness_n_m / (p.wall * c.dem.particle_diameter_m);
  pr.particles = a.particles;
  pr.wall_particles = a.wall_particles;
  pr.replicas = a.replicas;
  pr.transient_strain = a.transient_strain;
  pr.average_strain = a.average_strain;
  return pr;
}

// DIR/rheology.toml and, with a bulk point, DIR/rheology.png.
void write_results(const RheometryArgs& a, const CaseSpec& c, const rheometry::Protocol& pr,
                   const rheometry::Summary& s) {
  write_file_atomic(a.out + "/rheology.toml", rheometry::rheology_toml(c, pr, s));
  if (s.bulk.size() >= 1)
    draw_with_gnuplot(a.out + "/rheology.png", [&](const std::string& tmp) {
      return rheometry::gnuplot_script(s, "pngcairo size 1000,420", tmp);
    });
}

// The fits and the walls' slip limits on stdout.
void print_summary(const RheometryArgs& a, const CaseSpec& c, const rheometry::Summary& s,
                   std::size_t cells) {
  if (a.no_bulk)
    std::cout << c.name << ": simple-shear cells not run (--no-bulk)\n";
  else if (!s.mu.ok)
    std::cout << fmt::format(
        "{}: mu(I) {}; {}\n", c.name,
        s.mu.message.rfind("not fitted", 0) == 0 ? s.mu.message : "fit failed: " + s.mu.message,
        s.phi.ok ? fmt::format("phi_0 = {:.4f} +- {:.4f}, phi slope {:.4g} +- {:.2g}",
                               s.phi.value[0], s.phi.se[0], s.phi.value[1], s.phi.se[1])
                 : "phi(I) not fitted: " + s.phi.message);
  else
    std::cout << fmt::format(
        "{}: mu_s = {:.4f} +- {:.4f}, mu_2 = {:.4f} +- {:.4f}, I_0 = {:.4g} +- {:.2g} (chi2 {:.3g} "
        "/ {} dof, {}); phi_0 = {:.4f} +- {:.4f}, phi slope {:.4g} +- {:.2g}\n",
        c.name, s.mu.value[0], s.mu.se[0], s.mu.value[1], s.mu.se[1], s.mu.value[2], s.mu.se[2],
        s.mu.chi2, s.mu.dof, s.mu.message, s.phi.value[0], s.phi.se[0], s.phi.value[1],
        s.phi.se[1]);
  for (const auto& ws : s.walls) {
    std::cout << fmt::format("  wall {} (friction {:.3g}): slip limit {:.4f} +- {:.4f}{}\n",
                             ws.surface, ws.friction, ws.slip_limit, ws.slip_limit_se,
                             ws.simulated ? "" : " (frictionless, exact)");
    if (ws.simulated)
      std::cout << fmt::format(
          "    uncontrolled: K = sigma_xx / sigma_wall {:.3f} +- {:.3f}, K_perp = sigma_zz / "
          "sigma_wall {:.3f} +- {:.3f}\n",
          ws.natural_slip_ratio, ws.natural_slip_ratio_se, ws.natural_transverse_ratio,
          ws.natural_transverse_ratio_se);
    for (const auto& l : ws.lateral)
      std::cout << fmt::format(
          "    {} K imposed {:.3g}: K {:.3f} +- {:.3f}, K_perp {:.3f} +- {:.3f}, slip limit "
          "{:.4f} +- {:.4f}, wall-layer speed / V {:.2f}, ln L change {:.3f}\n",
          rheometry::to_string(l.lateral), l.target, l.slip_ratio, l.slip_ratio_se,
          l.transverse_ratio, l.transverse_ratio_se, l.slip_limit, l.slip_limit_se, l.speed_ratio,
          l.lateral_strain);
  }
  std::cout << fmt::format("  {:.1f} CPU s over {} cells\n", s.cpu_seconds, cells);
}

// The command: read and check, plan the cells, run them, then fit, write and print.
int run_rheometry(const RheometryArgs& a) {
  const CaseSpec c = load_case_args(a.c);
  const dem::ContactParameters k = dem::contact_parameters(c);  // checks the [dem] section
  check_options(a);
  const rheometry::Lateral lateral_dir = rheometry::lateral_from_string(
      a.lateral_direction, "command line", "--wall-lateral-direction");
  const NormalStresses p = normal_stresses(a, c, k);
  if (!a.no_bulk)
    for (double i : a.points) check_cell_steps(a, c, k, "--points", i, p.bulk);
  if (!a.no_wall)
    for (double i : a.wall_points) check_cell_steps(a, c, k, "--wall-points", i, p.wall);
  check_output_directory(a.out);
  ensure_writable_directory(a.out);
  const std::string csv_path = a.out + "/points.csv";
  std::vector<rheometry::Row> rows = resumed_rows(a, csv_path, p);
  const std::vector<rheometry::Row> todo = plan_cells(a, c, lateral_dir, rows);
  const CellsRun run = run_cells(a, c, p, todo, csv_path, rows);
  if (run.interrupted) {
    std::cerr << fmt::format(
        "screwflow: rheometry interrupted: {} of {} cells finished and kept in {} (continue with "
        "--resume)\n",
        run.finished, run.total, csv_path);
    if (g_hangup.load()) return 129;
    return interrupt_signal() == SIGTERM ? 143 : 130;
  }
  const rheometry::Summary s = summarize(a, c, rows, lateral_dir);
  write_results(a, c, protocol_of(a, c, k, p), s);
  print_summary(a, c, s, rows.size());
  if (!run.failed) return kExitOk;
  // A failed cell's row is in points.csv with its message; the first one is named here.
  int failed = 0;
  std::string first;
  for (const auto& w : rows)
    if (w.r.status == rheometry::RunStatus::failed && failed++ == 0)
      first = fmt::format("{}{} I = {:.3g} replica {}: {}", w.kind,
                          w.surface.empty() ? "" : " " + w.surface, w.target_inertial_number,
                          w.replica, w.r.message);
  std::cerr << "screwflow: error: rheometry: " << failed << " of " << run.finished
            << " cells failed (their rows are in " << csv_path
            << "); the first: " << one_line(first) << "\n";
  return kExitFailed;
}

}  // namespace

void add_rheometry_command(CLI::App& app) {
  auto a = std::make_shared<RheometryArgs>();
  CLI::App* sub = app.add_subcommand(
      "rheometry",
      "Measure mu(I), phi(I) and the wall slip limit of the case's [dem] particles (simple and "
      "wall shear DEM); write rheology.toml, points.csv, rheology.png");
  add_case_options(sub, a->c);
  sub->add_option("--out-dir,--out", a->out,
                  "Output directory (created if missing; --out is the older name)")
      ->required()
      ->type_name("DIR");
  sub->add_option("--replicas", a->replicas, "Independent random packings per point (default 2)")
      ->type_name("N");
  sub->add_option("--points", a->points,
                  "Inertial numbers of the simple-shear points; the mu(I) fit needs at least 4 "
                  "distinct ones (with fewer the points are measured and written, and "
                  "rheology.toml has mu_fit_ok = false and no mu_s, mu_2, I_0)")
      ->delimiter(',')
      ->type_name("I1,I2,...");
  sub->add_option("--wall-points", a->wall_points,
                  "Nominal inertial numbers (V d_p / (H sqrt(P / rho_p))) of the wall-shear points")
      ->delimiter(',')
      ->type_name("I1,...");
  sub->add_option("--particles", a->particles, "Particles in the simple-shear cell (default 500)")
      ->type_name("N");
  sub->add_option("--wall-particles", a->wall_particles,
                  "Particles in the wall-shear cell, rough top included (default 400)")
      ->type_name("N");
  sub->add_option("--pressure", a->pressure,
                  "Imposed normal stress P (Pa); default k_n / (1000 d_p), overlaps ~1e-3 d_p; "
                  "its stiffness number k_n / (P d_p) must be in [10, 1e7]")
      ->type_name("PA");
  sub->add_option("--transient-strain", a->transient_strain,
                  "Strain discarded before averaging, in [0, 1000] (default 1)")
      ->type_name("S");
  sub->add_option("--average-strain", a->average_strain,
                  "Strain averaged, in (0, 1000] (default 2)")
      ->type_name("S");
  sub->add_option("--threads", a->threads, "Cells run at the same time (default 1)")
      ->type_name("N");
  sub->add_flag("--resume", a->resume,
                "Keep the finished rows of DIR/points.csv and run only the rest");
  sub->add_flag("--no-wall", a->no_wall, "Skip the wall-shear cells");
  sub->add_flag("--no-bulk", a->no_bulk, "Skip the simple-shear cells (no bulk fit)");
  sub->add_option("--wall-lateral-ratios", a->lateral_ratios,
                  "Wall cells with the mean lateral stress held at K times the imposed wall normal "
                  "stress (a barostat on the period), one series per K, in addition to the "
                  "uncontrolled cells; K in [0.1, 10]")
      ->delimiter(',')
      ->type_name("K1,...");
  sub->add_option("--wall-lateral-direction", a->lateral_direction,
                  "Which lateral stress --wall-lateral-ratios controls: slip (sigma_xx, along the "
                  "wall's motion; default) or transverse (sigma_zz)")
      ->type_name("slip|transverse");
  sub->add_option("--wall-lateral-rate-cap", a->lateral_rate_cap,
                  "Largest |d ln L / dt| of the lateral barostat in units of V / H (default 0.05)")
      ->type_name("C");
  sub->add_option("--wall-stiffness-number", a->wall_stiffness_number,
                  "The wall cells' stiffness number k_n / (P d_p), which sets their normal stress "
                  "(default: the same P as the simple-shear cells)")
      ->type_name("KAPPA");
  sub->add_flag("--quiet", a->quiet, "No progress on stderr");
  sub->callback([a]() { throw CLI::RuntimeError(guarded([a]() { return run_rheometry(*a); })); });
}

}  // namespace screwflow::cli
