// The stress tensor of the (r, zeta) maps against closed forms: a helical ring of particles in
// chain compression, with velocity fluctuations and barrel contacts, whose stress in the local
// cylindrical basis follows from the helical symmetry alone; and the tensor's columns of
// fields.csv through the writer, the reader and the replica combination.

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "dem/dem_cases.hpp"
#include "screwflow/dem/measure.hpp"

using namespace screwflow;
using namespace screwflow::dem;

// N particles on the helix r = R, z = c - h theta (one turn; h = p / (2 pi)), at theta_k = k D,
// D = 2 pi / N: every particle has the same zeta = p - c and radius, so all sit in one map bin.
// Neighbours push each other apart with a force F along their branch vector. In the basis of
// particle k (e_r, e_theta, e_z at theta_k) the branch vectors to its two neighbours are
// l = (a, -b, +c') and (a, +b, -c'), a = R (1 - cos D), b = R sin D, c' = h D, so half of each
// contact gives sum sym(l (x) f) / 2 = (F / |l|) (a^2, b^2, c'^2, 0, 0, -b c') in (rr, tt, zz, rt,
// rz, tz). Each particle also presses on the barrel with a normal force Fw and a friction T
// against e_theta (virial (r_b - R) (Fw, 0, 0, T / 2, 0, 0)), and moves with v_theta = U plus
// (-1)^k (delta e_r + w e_z) (kinetic stress m (delta^2, 0, w^2, 0, delta w, 0) per particle about
// the bin's mean (U e_theta): a rigid rotation in the local basis carries no fluctuation).
TEST_CASE("A helical ring in chain compression has the closed-form stress tensor",
          "[dem][measure][stress]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.radial_bins = 4;
  o.channel_bins = 5;
  o.blocks = 1;
  Measurement m(g, o);
  const double rs = g.shaft_radius_m, rb = g.barrel_radius_m, p = g.pitch_m, h = g.lead_m();
  const double t = g.flight_thickness_m, dr = (rb - rs) / 4, dz = (p - t) / 5;
  const double R = rs + 2.5 * dr;          // radial bin 2
  const double zeta = 0.5 * t + 2.5 * dz;  // channel bin 2
  const double c = p - zeta;               // height above the flight below
  const int N = 8;
  const double D = 2.0 * kPi / N;
  const double F = 0.7, Fw = 0.3, T = 0.11;  // N
  const double U = 0.3, delta = 0.02, w = -0.05, mass = 2e-6, radius = 0.0004;
  auto wrap = [&](double z) { return z - p * std::floor(z / p); };
  std::vector<std::array<double, 3>> x(N), v(N);
  for (int k = 0; k < N; ++k) {
    const double th = k * D, s = (k % 2 == 0) ? 1.0 : -1.0;
    x[k] = {R * std::cos(th), R * std::sin(th), wrap(c - h * th)};
    const double vr = s * delta, vz = s * w;
    v[k] = {vr * std::cos(th) - U * std::sin(th), vr * std::sin(th) + U * std::cos(th), vz};
  }
  m.begin_sample(0.0, 0);
  for (int k = 0; k < N; ++k) m.add_particle(x[k].data(), v[k].data(), radius, mass);
  for (int k = 0; k < N; ++k) {
    const int j = (k + 1) % N;
    // The branch vector x_k - x_j through the period (its z part is +h D).
    double l[3] = {x[k][0] - x[j][0], x[k][1] - x[j][1], h * D};
    const double len = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
    const double f[3] = {F * l[0] / len, F * l[1] / len, F * l[2] / len};
    m.add_pair_contact(x[k].data(), x[j].data(), f);
  }
  for (int k = 0; k < N; ++k) {
    const double th = k * D;
    const double xc[3] = {rb * std::cos(th), rb * std::sin(th), x[k][2]};
    const double er[2] = {std::cos(th), std::sin(th)}, et[2] = {-std::sin(th), std::cos(th)};
    const double f[3] = {-Fw * er[0] - T * et[0], -Fw * er[1] - T * et[1], 0.0};
    const double rel_v[3] = {v[k][0], v[k][1], v[k][2]};
    m.add_wall_contact(Surface::barrel, x[k].data(), xc, f, rel_v);
  }
  m.end_sample();
  const MeasuredFields out = m.result();
  const MapBin& b = out.map[2 * 5 + 2];
  REQUIRE(b.mass_kg == Approx(N * mass));
  const double V = b.volume_m3;
  const double a = R * (1 - std::cos(D)), bb = R * std::sin(D), cz = h * D;
  const double len = std::sqrt(a * a + bb * bb + cz * cz);
  const double s_rr = N * (F * a * a / len + mass * delta * delta + (rb - R) * Fw) / V;
  const double s_tt = N * (F * bb * bb / len) / V;
  const double s_zz = N * (F * cz * cz / len + mass * w * w) / V;
  const double s_rt = N * (0.5 * (rb - R) * T) / V;
  const double s_rz = N * mass * delta * w / V;
  const double s_tz = -N * F * bb * cz / len / V;
  const double scale = s_tt;  // the largest component, for the margins of the zero ones
  CHECK(b.sigma_rr_pa == Approx(s_rr).epsilon(1e-12));
  CHECK(b.sigma_tt_pa == Approx(s_tt).epsilon(1e-12));
  CHECK(b.sigma_zz_pa == Approx(s_zz).epsilon(1e-12));
  CHECK(b.sigma_rt_pa == Approx(s_rt).epsilon(1e-12).margin(1e-12 * scale));
  CHECK(b.sigma_rz_pa == Approx(s_rz).epsilon(1e-12).margin(1e-12 * scale));
  CHECK(b.sigma_tz_pa == Approx(s_tz).epsilon(1e-12));
  // The trace is the pressure, which sums the virial's trace separately.
  CHECK((b.sigma_rr_pa + b.sigma_tt_pa + b.sigma_zz_pa) / 3.0 ==
        Approx(b.pressure_pa).epsilon(1e-12));
  // One block: no standard errors. Every other bin is empty and stress-free.
  CHECK(b.sigma_rr_se_pa == 0.0);
  for (const MapBin& q : out.map)
    if (&q != &b) {
      CHECK(q.sigma_rr_pa == 0.0);
      CHECK(q.sigma_tz_pa == 0.0);
    }
}

// A per-particle Cartesian virial from a producer's force loop lands in the basis of its centre:
// a uniaxial compression S = s e e^T along a direction e at angle psi in the x-y plane, for a
// particle at angle theta, has S_rr = s cos^2(psi - theta), S_tt = s sin^2(psi - theta),
// S_rt = s sin(psi - theta) cos(psi - theta); an x-z shear xz = q has S_rz = q cos theta and
// S_tz = -q sin theta.
TEST_CASE("A producer's Cartesian per-particle virial is rotated into the local basis",
          "[dem][measure][stress]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.radial_bins = 1;
  o.channel_bins = 1;
  o.blocks = 1;
  Measurement m(g, o);
  const double theta = 0.7, psi = 1.9, s = 2e-4, q = 5e-5, r = 0.005;
  const double x[3] = {r * std::cos(theta), r * std::sin(theta), 0.004}, v[3] = {0, 0, 0};
  const double e[2] = {std::cos(psi), std::sin(psi)};
  const double vir[6] = {s * e[0] * e[0], s * e[1] * e[1], 0.0, s * e[0] * e[1], q, 0.0};
  m.begin_sample(0.0, 0);
  m.add_particle(x, v, 0.0004, 1e-6, s, 0.0, vir);
  m.end_sample();
  const MeasuredFields fields = m.result();  // kept: b refers into it
  const MapBin& b = fields.map[0];
  const double V = b.volume_m3, d = psi - theta;
  CHECK(b.sigma_rr_pa * V == Approx(s * std::cos(d) * std::cos(d)).epsilon(1e-12));
  CHECK(b.sigma_tt_pa * V == Approx(s * std::sin(d) * std::sin(d)).epsilon(1e-12));
  CHECK(b.sigma_rt_pa * V == Approx(s * std::sin(d) * std::cos(d)).epsilon(1e-12));
  CHECK(b.sigma_zz_pa == Approx(0.0).margin(1e-15));
  CHECK(b.sigma_rz_pa * V == Approx(q * std::cos(theta)).epsilon(1e-12));
  CHECK(b.sigma_tz_pa * V == Approx(-q * std::sin(theta)).epsilon(1e-12));
  CHECK((b.sigma_rr_pa + b.sigma_tt_pa + b.sigma_zz_pa) / 3.0 ==
        Approx(b.pressure_pa).epsilon(1e-12));
}

TEST_CASE("The stress columns of fields.csv round-trip and combine over replicas",
          "[dem][measure][stress][fields]") {
  std::vector<std::vector<MapBin>> reps(2, std::vector<MapBin>(1));
  const double rr[2] = {10.0, 14.0}, tz[2] = {-1.0, 2.0};
  for (int k = 0; k < 2; ++k) {
    MapBin& b = reps[k][0];
    b.r_m = 0.005;
    b.zeta_m = 0.004;
    b.volume_m3 = 1e-7;
    b.sigma_rr_pa = rr[k];
    b.sigma_rr_se_pa = 99.0;  // a run's own error: not used by the combination
    b.sigma_tz_pa = tz[k];
  }
  const std::vector<MapBin> c = combine_replica_maps(reps);
  CHECK(c[0].sigma_rr_pa == Approx(12.0));
  CHECK(c[0].sigma_rr_se_pa == Approx(2.0));  // n = 2: |a - b| / 2
  CHECK(c[0].sigma_tz_pa == Approx(0.5));
  CHECK(c[0].sigma_tz_se_pa == Approx(1.5));
  const std::string csv = fields_csv(c);
  const std::string header = csv.substr(0, csv.find('\n'));
  // The first version's 16 columns stay first, the tensor follows.
  CHECK(header.rfind("r_m,zeta_m,volume_m3,mass_kg,solid_fraction,solid_fraction_se,v_r_m_s,"
                     "v_r_se_m_s,v_theta_m_s,v_theta_se_m_s,v_z_m_s,v_z_se_m_s,"
                     "angular_velocity_rad_s,angular_velocity_se_rad_s,pressure_pa,"
                     "pressure_se_pa,sigma_rr_pa,sigma_rr_se_pa,sigma_tt_pa",
                     0) == 0);
  CHECK(std::count(header.begin(), header.end(), ',') == 27);
  const std::vector<MapBin> back = parse_fields_csv(csv, "fields.csv");
  REQUIRE(back.size() == 1u);
  CHECK(back[0].sigma_rr_pa == c[0].sigma_rr_pa);
  CHECK(back[0].sigma_tz_se_pa == c[0].sigma_tz_se_pa);
  // A file of the first version reads with an unknown (NaN) tensor, which the writer keeps as
  // "nan"; replicas of both versions do not combine.
  const std::string legacy =
      "r_m,zeta_m,volume_m3,mass_kg,solid_fraction,solid_fraction_se,v_r_m_s,v_r_se_m_s,"
      "v_theta_m_s,v_theta_se_m_s,v_z_m_s,v_z_se_m_s,angular_velocity_rad_s,"
      "angular_velocity_se_rad_s,pressure_pa,pressure_se_pa\n"
      "0.005,0.004,1e-07,0,0.5,0,0,0,0,0,0,0,0,0,42,1\n";
  const std::vector<MapBin> old = parse_fields_csv(legacy, "old.csv");
  REQUIRE(old.size() == 1u);
  CHECK(old[0].pressure_pa == 42.0);
  CHECK(std::isnan(old[0].sigma_rr_pa));
  CHECK(std::isnan(parse_fields_csv(fields_csv(old), "again.csv")[0].sigma_tz_se_pa));
  CHECK_THROWS_AS(combine_replica_maps({reps[0], old}), std::invalid_argument);
  CHECK(std::isnan(combine_replica_maps({old, old})[0].sigma_zz_pa));
  // "nan" is refused outside the tensor's columns, and a short row is refused.
  CHECK_THROWS_AS(parse_fields_csv(fields_csv(c).replace(csv.find('\n') + 1, 5, "nan"), "bad.csv"),
                  std::runtime_error);
  CHECK_THROWS_AS(parse_fields_csv(header + "\n1,2,3\n", "short.csv"), std::runtime_error);
}
