// The simple-shear (Lees-Edwards) and wall-shear cells of rheometry.hpp: a packing grown from a
// random lattice, sheared at imposed normal stress, averaged over a window in strain units.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <numeric>
#include <string>

#include "cell.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/rheometry/rheometry.hpp"

namespace screwflow::rheometry {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kBlocks = 8;
constexpr long long kGrowSteps = 2000, kRelaxSteps = 1000;
constexpr double kBarostatTransients = 0.2;

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// SplitMix64: a seed means the same on every platform.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
};

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

// What a cell is made of: the resolved contact parameters and the particle diameters.
struct Setup {
  dem::ContactParameters k;
  double d_p = 0, rho = 0, pressure = 0, gamma_dot = 0;
  std::vector<double> diameters;  // shuffled
  double lx = 0, ly = 0, lz = 0;
};

void check_options(const CaseSpec& c, const CellOptions& o) {
  auto bad = [&](const std::string& key, double v, const std::string& rule) {
    throw InputError("rheometry options", key, num(v), rule);
  };
  if (o.particles < 20 || o.particles > 20000)
    bad("particles", o.particles, "must be in [20, 20000]");
  if (!(o.pressure_pa >= 0) || !std::isfinite(o.pressure_pa))
    bad("pressure", o.pressure_pa, "must be >= 0");
  if (!(o.inertial_number > 0 && o.inertial_number <= 1))
    bad("inertial_number", o.inertial_number, "must be in (0, 1]");
  if (!(o.transient_strain >= 0)) bad("transient_strain", o.transient_strain, "must be >= 0");
  if (!(o.average_strain > 0)) bad("average_strain", o.average_strain, "must be > 0");
  if (!(o.aspect_y >= 0.5 && o.aspect_y <= 4)) bad("aspect_y", o.aspect_y, "must be in [0.5, 4]");
  if (!(o.wall_friction >= 0)) bad("wall_friction", o.wall_friction, "must be >= 0");
  if (o.slabs < 0 || o.slabs > 50) bad("slabs", o.slabs, "must be in [0, 50]");
  if (o.lateral != Lateral::none && !(o.lateral_ratio >= 0.1 && o.lateral_ratio <= 10))
    bad("wall_lateral_ratio", o.lateral_ratio, "must be in [0.1, 10]");
  if (!(o.lateral_rate_cap > 0 && o.lateral_rate_cap <= 1))
    bad("wall_lateral_rate_cap", o.lateral_rate_cap, "must be in (0, 1]");
  if (c.dem.size_distribution.empty())
    throw InputError(c.source, "dem.size_distribution", "[]", "must not be empty");
}

Setup make_setup(const CaseSpec& c, const CellOptions& o) {
  check_options(c, o);
  Setup s;
  s.k = dem::contact_parameters(c);
  s.d_p = c.dem.particle_diameter_m;
  s.rho = c.material.particle_density_kg_m3;
  s.pressure = o.pressure_pa > 0 ? o.pressure_pa
                                 : s.k.normal_stiffness_n_m / (s.d_p * kDefaultStiffnessNumber);
  s.gamma_dot = o.inertial_number * std::sqrt(s.pressure / s.rho) / s.d_p;
  // Class counts: floors of N times the number fractions, the remainder to the largest parts.
  const auto& dist = c.dem.size_distribution;
  double wsum = 0;
  for (const auto& [r, w] : dist) wsum += w;
  std::vector<int> count(dist.size());
  std::vector<std::pair<double, int>> rest;
  int used = 0;
  for (std::size_t q = 0; q < dist.size(); ++q) {
    const double want = o.particles * dist[q].second / wsum;
    count[q] = static_cast<int>(std::floor(want));
    used += count[q];
    rest.push_back({want - count[q], static_cast<int>(q)});
  }
  std::sort(rest.begin(), rest.end(), [](auto a, auto b) { return a.first > b.first; });
  for (int q = 0; used < o.particles; ++q, ++used) ++count[rest[q % rest.size()].second];
  double vol = 0;
  for (std::size_t q = 0; q < dist.size(); ++q)
    for (int m = 0; m < count[q]; ++m) {
      const double d = dist[q].first * s.d_p;
      s.diameters.push_back(d);
      vol += kPi * d * d * d / 6.0;
    }
  Rng rng{o.seed * 0x2545F4914F6CDD1Dull + 17};
  for (std::size_t i = s.diameters.size(); i > 1; --i)
    std::swap(s.diameters[i - 1], s.diameters[rng.next() % i]);
  const double box = vol / kStartSolidFraction;
  s.lx = s.lz = std::cbrt(box / o.aspect_y);
  s.ly = o.aspect_y * s.lx;
  return s;
}

// Places the particles on a random subset of a lattice at start scale s0, then grows them to full
// size frictionless at fixed volume and lets them settle.
void grow_packing(Cell& cell, const Setup& s, const CellOptions& o, double y0, double height) {
  const int n = static_cast<int>(s.diameters.size());
  const double a = std::cbrt(s.lx * height * s.lz / n);
  const int nx = std::max(1, static_cast<int>(std::floor(s.lx / a)));
  const int nz = std::max(1, static_cast<int>(std::floor(s.lz / a)));
  int ny = std::max(1, static_cast<int>(std::floor(height / a)));
  while (nx * ny * nz < n) ++ny;
  const double ax = s.lx / nx, ay = height / ny, az = s.lz / nz;
  std::vector<int> sites(static_cast<std::size_t>(nx) * ny * nz);
  std::iota(sites.begin(), sites.end(), 0);
  Rng rng{o.seed * 0x9E3779B97F4A7C15ull + 3};
  for (std::size_t i = sites.size(); i > 1; --i) std::swap(sites[i - 1], sites[rng.next() % i]);
  double dmax = 0;
  for (double d : s.diameters) dmax = std::max(dmax, d);
  const double s0 = 0.95 * std::min({ax, ay, az}) / dmax;
  const double jitter = 1e-3 * s.d_p / s.k.contact_time_s;
  for (int i = 0; i < n; ++i) {
    const int q = sites[i];
    const int ix = q % nx, iz = (q / nx) % nz, iy = q / (nx * nz);
    const double d = s.diameters[i];
    const int id = cell.add_particle((ix + 0.5) * ax, y0 + (iy + 0.5) * ay, (iz + 0.5) * az,
                                     0.5 * d, s.rho * kPi * d * d * d / 6.0);
    const double v[3] = {jitter * (rng.uniform() - 0.5), jitter * (rng.uniform() - 0.5),
                         jitter * (rng.uniform() - 0.5)};
    const double w[3] = {0, 0, 0};
    cell.set_velocity(id, v, w);
  }
  cell.set_pair_friction(0);
  cell.set_radius_scale(std::min(1.0, s0));
  cell.prepare();
  for (long long k = 0; k < kGrowSteps + kRelaxSteps; ++k) {
    if (k < kGrowSteps)
      cell.set_radius_scale(
          std::min(1.0, s0 + (1.0 - s0) * static_cast<double>(k + 1) / kGrowSteps));
    cell.step();
  }
}

struct Accum {
  std::vector<double> sum;  // per block: quantities
  std::vector<long long> count;
  int nq;
  explicit Accum(int q)
      : sum(static_cast<std::size_t>(q) * kBlocks, 0.0), count(kBlocks, 0), nq(q) {}
  void add(int block, const double* v) {
    for (int q = 0; q < nq; ++q) sum[block * nq + q] += v[q];
    ++count[block];
  }
  double block_mean(int b, int q) const { return count[b] ? sum[b * nq + q] / count[b] : 0.0; }
};

// Mean and standard error of f(block) over the blocks.
template <class F>
std::pair<double, double> block_stats(F&& f) {
  double m = 0, m2 = 0;
  for (int b = 0; b < kBlocks; ++b) m += f(b);
  m /= kBlocks;
  for (int b = 0; b < kBlocks; ++b) m2 += (f(b) - m) * (f(b) - m);
  return {m, std::sqrt(m2 / (kBlocks - 1) / kBlocks)};
}

bool healthy(const Cell& cell, CellResult& r) {
  r.max_overlap_ratio = std::max(r.max_overlap_ratio, cell.max_overlap_ratio());
  if (!(cell.max_overlap_ratio() < 0.2)) {
    r.status = RunStatus::failed;
    r.message = "overlap " + num(cell.max_overlap_ratio()) +
                " of a diameter (> 0.2): the time step "
                "or the stiffness is too small for this pressure";
    return false;
  }
  return true;
}

// The loop shared by both cells: transient, then the average; sample(block) at every sample.
// The transient is the larger of o.transient_strain and kBarostatTransients barostat strains
// gamma_B = S kappa gamma_dot dt: the barostat strains the cell by (Pi_yy - P) / (S kappa) per step
// (rheometry.hpp, kappa = k_n / (P d_p)), so a relative stress excess of 1 changes ln Ly by 1 over
// gamma_B of shear strain. Near the steady state the excess from a solid-fraction error dphi is
// about 2 dphi / (phi_c - phi) at fixed I (P ~ (phi_c - phi)^-2 of the dense inertial regime), so
// the height relaxes with a strain constant of about (phi_c - phi) / (2 phi) gamma_B ~ 0.04 gamma_B
// for frictional spheres; 0.2 gamma_B is five of them. gamma_B grows as sqrt(kappa) I at fixed P:
// at k_n = 1e5 m g / d_p, P = 128 Pa and I = 0.3 it is 25 strain, and one unit of strain left Pi_yy
// 27 % above P over the average (phi 0.546 against 0.540 after 4 strain).
template <class Sample>
bool run_strain(Cell& cell, const Setup& s, const CellOptions& o, double rate, CellResult& r,
                Sample&& sample) {
  const double dt = s.k.time_step_s;
  const double kappa = s.k.normal_stiffness_n_m / (s.pressure * s.d_p);
  const double barostat_strain = kBarostatSteps * kappa * rate * dt;
  const double transient_strain =
      std::max(o.transient_strain, kBarostatTransients * barostat_strain);
  // The step counts as doubles first: a tiny rate or time step, or a huge strain, would overflow
  // the integer counts (the command line refuses such options; a library caller may not).
  const double transient_steps = std::ceil(transient_strain / (rate * dt));
  const double average_steps = std::ceil(o.average_strain / (rate * dt));
  if (!(transient_steps + average_steps <= kMaxCellSteps)) {
    r.status = RunStatus::failed;
    r.message = "the cell would take " + num(transient_steps + average_steps) + " steps (" +
                num(transient_strain + o.average_strain) + " strain at " + num(rate * dt) +
                " a step), more than " + num(kMaxCellSteps);
    return false;
  }
  const long long transient = static_cast<long long>(transient_steps);
  const long long average = std::max<long long>(kBlocks, static_cast<long long>(average_steps));
  const long long every = std::max<long long>(1, average / 4000);
  const long long total = transient + average;
  auto last = std::chrono::steady_clock::now();
  for (long long k = 0; k < total; ++k) {
    cell.step();
    if (k % 1000 == 0) {
      if (!healthy(cell, r)) return false;
      if (o.stop_requested && o.stop_requested()) {
        r.status = RunStatus::interrupted;
        r.message = "stopped on request";
        return false;
      }
      const auto now = std::chrono::steady_clock::now();
      if (o.progress && now - last > std::chrono::seconds(2)) {
        last = now;
        o.progress(static_cast<double>(k) * rate * dt, static_cast<double>(total) * rate * dt);
      }
    }
    if (k >= transient && (k - transient) % every == 0) {
      const int block = static_cast<int>((k - transient) * kBlocks / average);
      sample(std::min(block, kBlocks - 1));
    }
  }
  r.transient_strain = static_cast<double>(transient) * rate * dt;
  r.steps = total + kGrowSteps + kRelaxSteps;
  return healthy(cell, r);
}

}  // namespace

CellResult run_shear_point(const CaseSpec& c, const CellOptions& o) {
  const double t0 = cpu_seconds();
  const Setup s = make_setup(c, o);
  CellResult r;
  r.particles = o.particles;
  r.pressure_pa = s.pressure;
  r.shear_rate_s = s.gamma_dot;
  CellConfig cfg;
  cfg.box.lx = s.lx;
  cfg.box.ly = s.ly;
  cfg.box.lz = s.lz;
  cfg.box.periodic_y = true;
  cfg.pair = dem::contact_law(s.k, s.k.particle_friction);
  cfg.wall = cfg.pair;
  cfg.dt_s = s.k.time_step_s;
  cfg.skin_m = 0.3 * s.d_p;
  cfg.pressure_pa = s.pressure;
  cfg.barostat_gain = s.d_p / (kBarostatSteps * s.k.normal_stiffness_n_m * s.k.time_step_s);
  Cell cell(cfg);
  grow_packing(cell, s, o, 0.0, s.ly);
  // Shear on: the linear profile u_x = gamma_dot (y - Ly / 2) added to the settled velocities.
  for (int i = 0; i < cell.size(); ++i) {
    double v[3] = {cell.vel(i)[0], cell.vel(i)[1], cell.vel(i)[2]};
    v[0] += s.gamma_dot * (cell.pos(i)[1] - 0.5 * cell.box().ly);
    cell.set_velocity(i, v, cell.omega(i));
  }
  cell.set_pair_friction(s.k.particle_friction);
  cell.set_shear_rate(s.gamma_dot);
  cell.set_barostat(true);

  double solid = 0;
  for (int i = 0; i < cell.size(); ++i) solid += 4.0 / 3.0 * kPi * std::pow(cell.radius(i), 3);
  const int ns = o.slabs;
  // Quantities per sample: Pi_xx, yy, zz, xy, kinetic yy, phi, Ly, then per slab Pi_xy, u_x.
  Accum acc(7 + 2 * ns);
  std::vector<double> q(7 + 2 * ns), slab_count(ns);
  auto sample = [&](int block) {
    const LeBox& b = cell.box();
    const double vol = b.lx * b.ly * b.lz;
    const double* w = cell.contact_virial();
    double kin[4] = {0, 0, 0, 0};
    std::fill(q.begin(), q.end(), 0.0);
    std::fill(slab_count.begin(), slab_count.end(), 0.0);
    for (int i = 0; i < cell.size(); ++i) {
      const double* v = cell.vel(i);
      const double y = cell.pos(i)[1];
      const double vx = v[0] - s.gamma_dot * (y - 0.5 * b.ly);
      const double m = cell.mass(i);
      kin[0] += m * vx * vx;
      kin[1] += m * v[1] * v[1];
      kin[2] += m * v[2] * v[2];
      kin[3] += m * vx * v[1];
      if (ns) {
        const int sl = std::min(ns - 1, static_cast<int>(y / b.ly * ns));
        q[7 + sl] += m * vx * v[1];
        q[7 + ns + sl] += v[0];
        slab_count[sl] += 1;
      }
    }
    q[0] = (w[0] + kin[0]) / vol;
    q[1] = (w[1] + kin[1]) / vol;
    q[2] = (w[2] + kin[2]) / vol;
    q[3] = (w[3] + kin[3]) / vol;
    q[4] = kin[1] / vol;
    q[5] = solid / vol;
    q[6] = b.ly;
    if (ns) {
      // Each contact's f_x l_y is shared among the slabs its branch crosses, in proportion to the
      // length of the branch in each (the branch runs from y_i - l_y to y_i, through the periodic
      // boundary if it crosses it).
      const double h = b.ly / ns;
      cell.for_each_contact([&](int i, int, const double* l, const double* f) {
        const double y1 = cell.pos(i)[1], y0 = y1 - l[1];
        const double lo = std::min(y0, y1), hi = std::max(y0, y1), len = hi - lo;
        const double fl = f[0] * l[1];
        if (len <= 0) {
          q[7 + std::min(ns - 1, static_cast<int>(wrap_into(y1, b.ly) / h))] += fl;
          return;
        }
        for (int k = static_cast<int>(std::floor(lo / h)); k * h < hi; ++k) {
          const double part = std::min(hi, (k + 1) * h) - std::max(lo, k * h);
          if (part <= 0) continue;
          const int sl = ((k % ns) + ns) % ns;
          q[7 + sl] += fl * part / len;
        }
      });
      for (int sl = 0; sl < ns; ++sl) {
        q[7 + sl] /= vol / ns;
        q[7 + ns + sl] = slab_count[sl] > 0 ? q[7 + ns + sl] / slab_count[sl] : 0.0;
      }
    }
    acc.add(block, q.data());
  };
  if (!run_strain(cell, s, o, s.gamma_dot, r, sample)) {
    r.cpu_seconds = cpu_seconds() - t0;
    return r;
  }
  auto m = [&](int q_) { return block_stats([&](int b) { return acc.block_mean(b, q_); }); };
  const auto [pyy, pyy_se] = m(1);
  r.normal_stress_pa = pyy;
  r.normal_stress_se = pyy_se;
  r.shear_stress_pa = -m(3).first;
  r.mean_pressure_pa = (m(0).first + pyy + m(2).first) / 3.0;
  r.kinetic_fraction = m(4).first / pyy;
  std::tie(r.phi, r.phi_se) = m(5);
  r.cell_x_m = s.lx;
  r.cell_z_m = s.lz;
  r.cell_y_m = m(6).first;
  const auto mu = block_stats([&](int b) { return -acc.block_mean(b, 3) / acc.block_mean(b, 1); });
  r.mu = r.shear_stress_pa / pyy;
  r.mu_se = mu.second;
  const auto in = block_stats(
      [&](int b) { return s.gamma_dot * s.d_p / std::sqrt(acc.block_mean(b, 1) / s.rho); });
  r.inertial_number = s.gamma_dot * s.d_p / std::sqrt(pyy / s.rho);
  r.inertial_number_se = in.second;
  for (int sl = 0; sl < ns; ++sl) {
    const auto t = m(7 + sl);
    r.slab_shear_stress_pa.push_back(-t.first);
    r.slab_shear_stress_se.push_back(t.second);
    r.slab_velocity_m_s.push_back(m(7 + ns + sl).first);
  }
  if (!(std::isfinite(r.mu) && pyy > 0)) {
    r.status = RunStatus::failed;
    r.message = "no normal stress in the averaging window (P_yy = " + num(pyy) + " Pa)";
  }
  r.cpu_seconds = cpu_seconds() - t0;
  return r;
}

CellResult run_wall_point(const CaseSpec& c, const CellOptions& o) {
  const double t0 = cpu_seconds();
  const Setup s = make_setup(c, o);
  CellResult r;
  r.particles = o.particles;
  r.pressure_pa = s.pressure;
  CellConfig cfg;
  cfg.box.lx = s.lx;
  cfg.box.lz = s.lz;
  cfg.box.ly = s.ly;
  cfg.box.periodic_y = false;
  cfg.pair = dem::contact_law(s.k, s.k.particle_friction);
  cfg.wall = dem::contact_law(s.k, 0.0);
  cfg.flat_wall = true;
  cfg.top_wall_y = s.ly;
  cfg.dt_s = s.k.time_step_s;
  cfg.skin_m = 0.3 * s.d_p;
  cfg.pressure_pa = s.pressure;
  cfg.barostat_gain = s.d_p / (kBarostatSteps * s.k.normal_stiffness_n_m * s.k.time_step_s);
  Cell cell(cfg);
  grow_packing(cell, s, o, 0.0, s.ly);
  // The rough top: every particle whose top is within one d_p of the lid.
  int frozen = 0;
  for (int i = 0; i < cell.size(); ++i)
    if (cell.pos(i)[1] + cell.radius(i) > s.ly - s.d_p) cell.freeze(i), ++frozen;
  cell.set_top_wall(0);
  cell.prepare();
  const double h = cell.top_height();
  const double v_top = o.inertial_number * std::sqrt(s.pressure / s.rho) / s.d_p * h;
  r.top_velocity_m_s = v_top;
  r.shear_rate_s = v_top / h;
  cell.set_top_velocity(v_top);
  for (int i = 0; i < cell.size(); ++i)
    if (cell.frozen(i)) cell.freeze(i);  // sets the velocity of the frozen ones
  for (int i = 0; i < cell.size(); ++i)
    if (!cell.frozen(i)) {
      double v[3] = {cell.vel(i)[0] + v_top * cell.pos(i)[1] / h, cell.vel(i)[1], cell.vel(i)[2]};
      cell.set_velocity(i, v, cell.omega(i));
    }
  cell.prepare();
  cell.set_pair_friction(s.k.particle_friction);
  cell.set_wall_friction(o.wall_friction);
  cell.set_barostat(true);
  const int lateral_axis = o.lateral == Lateral::slip         ? 0
                           : o.lateral == Lateral::transverse ? 2
                                                              : -1;
  if (lateral_axis >= 0)
    cell.set_lateral(lateral_axis, o.lateral_ratio * s.pressure,
                     o.lateral_rate_cap * r.shear_rate_s);

  double solid = 0;
  for (int i = 0; i < cell.size(); ++i)
    if (!cell.frozen(i)) solid += 4.0 / 3.0 * kPi * std::pow(cell.radius(i), 3);
  const int nbins = std::max(2, static_cast<int>(std::ceil(s.ly / s.d_p)) + 1);
  // Per sample: wall shear, wall normal, top height, wall-layer v_x, sliding speed, wall
  // contacts, u_x per bin (sum of v_x) and the count per bin, then the cell's sigma_xx, sigma_yy,
  // sigma_zz, Lx, Lz.
  const int ks = 6 + 2 * nbins;
  Accum acc(ks + 5);
  std::vector<double> q(ks + 5);
  double l_first = 0, l_last = 0;
  auto sample = [&](int block) {
    std::fill(q.begin(), q.end(), 0.0);
    const LeBox& b = cell.box();
    const double area = b.lx * b.lz;
    q[0] = cell.wall_force()[0] / area;
    q[1] = -cell.wall_force()[1] / area;
    q[2] = cell.top_height();
    const int nw = cell.wall_contacts();
    q[3] = nw ? cell.wall_contact_vx_sum() / nw : 0.0;
    q[4] = nw ? cell.wall_sliding_speed_sum() / nw : 0.0;
    q[5] = nw;
    for (int i = 0; i < cell.size(); ++i) {
      if (cell.frozen(i)) continue;
      const int bin = std::min(nbins - 1, std::max(0, static_cast<int>(cell.pos(i)[1] / s.d_p)));
      q[6 + bin] += cell.vel(i)[0];
      q[6 + nbins + bin] += 1;
    }
    const double vol = area * cell.top_contact_height();
    for (int e = 0; e < 3; ++e)
      q[ks + e] = (cell.contact_virial()[e] + cell.kinetic_sum()[e]) / vol;
    q[ks + 3] = b.lx;
    q[ks + 4] = b.lz;
    const double l = lateral_axis == 2 ? b.lz : b.lx;
    if (l_first == 0) l_first = l;
    l_last = l;
    acc.add(block, q.data());
  };
  if (!run_strain(cell, s, o, r.shear_rate_s, r, sample)) {
    r.cpu_seconds = cpu_seconds() - t0;
    return r;
  }
  auto m = [&](int q_) { return block_stats([&](int b) { return acc.block_mean(b, q_); }); };
  const auto [tw, tw_se] = m(0);
  const auto [sw, sw_se] = m(1);
  r.shear_stress_pa = tw;
  r.normal_stress_pa = sw;
  r.normal_stress_se = sw_se;
  r.wall_mu = tw / sw;
  r.wall_mu_se =
      block_stats([&](int b) { return acc.block_mean(b, 0) / acc.block_mean(b, 1); }).second;
  r.mu = r.wall_mu;
  r.mu_se = r.wall_mu_se;
  r.cell_x_m = m(ks + 3).first;
  r.cell_z_m = m(ks + 4).first;
  r.cell_y_m = m(2).first;
  r.phi = solid / (r.cell_x_m * r.cell_z_m * r.cell_y_m);
  r.stress_xx_pa = m(ks).first;
  r.stress_yy_pa = m(ks + 1).first;
  r.stress_zz_pa = m(ks + 2).first;
  r.slip_ratio = r.stress_xx_pa / sw;
  r.slip_ratio_se =
      block_stats([&](int b) { return acc.block_mean(b, ks) / acc.block_mean(b, 1); }).second;
  r.transverse_ratio = r.stress_zz_pa / sw;
  r.transverse_ratio_se =
      block_stats([&](int b) { return acc.block_mean(b, ks + 2) / acc.block_mean(b, 1); }).second;
  r.lateral_strain = lateral_axis >= 0 && l_first > 0 ? std::log(l_last / l_first) : 0.0;
  r.slip_velocity_m_s = m(3).first;
  r.sliding_velocity_m_s = m(4).first;
  // Profile: sum of v_x over all samples / number of particle samples, bin by bin.
  double total_samples = 0;
  for (int b = 0; b < kBlocks; ++b) total_samples += static_cast<double>(acc.count[b]);
  std::vector<double> ys, us;
  for (int bin = 0; bin < nbins; ++bin) {
    double su = 0, sc = 0;
    for (int b = 0; b < kBlocks; ++b) {
      su += acc.sum[b * acc.nq + 6 + bin];
      sc += acc.sum[b * acc.nq + 6 + nbins + bin];
    }
    if (sc < total_samples) continue;  // less than one particle on average
    r.profile_y_d.push_back(bin + 0.5);
    r.profile_u_m_s.push_back(su / sc);
  }
  // Bulk shear rate: least-squares slope of u_x(y) over the bins in the middle half of the height.
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int np = 0;
  for (std::size_t k = 0; k < r.profile_y_d.size(); ++k) {
    const double y = r.profile_y_d[k] * s.d_p;
    if (y < 0.25 * r.cell_y_m || y > 0.75 * r.cell_y_m) continue;
    sx += y, sy += r.profile_u_m_s[k], sxx += y * y, sxy += y * r.profile_u_m_s[k], ++np;
  }
  if (np >= 2) r.bulk_shear_rate_s = (np * sxy - sx * sy) / (np * sxx - sx * sx);
  const double g = r.bulk_shear_rate_s > 0 ? r.bulk_shear_rate_s : r.shear_rate_s;
  r.inertial_number = g * s.d_p / std::sqrt(sw / s.rho);
  if (!(std::isfinite(r.wall_mu) && sw > 0)) {
    r.status = RunStatus::failed;
    r.message = "no wall normal stress in the averaging window";
  }
  (void)frozen;
  r.cpu_seconds = cpu_seconds() - t0;
  return r;
}

}  // namespace screwflow::rheometry
