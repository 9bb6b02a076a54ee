// The linear spring-dashpot-slider and the integrator against closed forms.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include "dem/pair_kernel.hpp"
#include "dem/system.hpp"
#include "screwflow/core/geometry.hpp"
#include "screwflow/dem/measure.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

constexpr double kR = 0.5e-3;     // radius, m
constexpr double kMass = 1.3e-6;  // kg
constexpr double kKn = 130.0;     // N/m

// A big empty domain: no walls unless asked.
SystemConfig open_config(double dt) {
  SystemConfig c;
  c.walls.barrel_radius_m = 0.01;
  c.walls.shaft_radius_m = 0.0;
  c.walls.tip_radius_m = 0.0;
  c.walls.pitch_m = 0.01;
  c.walls.lead_m = 0.01 / (2 * kPi);
  c.barrel = c.shaft = c.flight = false;
  c.dt_s = dt;
  c.skin_m = 0.1 * kR;
  c.pair.kn = kKn;
  c.pair.kt = 2.0 / 7.0 * kKn;
  return c;
}

// The barrel alone, half-critically damped, k_t = (2/7) k_n, friction mu, dt = t_c / 50.
SystemConfig damped_barrel_config(double mu) {
  SystemConfig c = open_config(kPi / std::sqrt(kKn / kMass) / 50);
  c.barrel = true;
  c.barrel_law.kn = kKn;
  c.barrel_law.kt = 2.0 / 7.0 * kKn;
  c.barrel_law.gn = 0.5 * 2 * std::sqrt(kMass * kKn);
  c.barrel_law.gt = 0.5 * c.barrel_law.gn;
  c.barrel_law.mu = mu;
  return c;
}

struct Collision {
  double contact_time = 0;
  double v_after = 0;  // relative normal velocity after, separating > 0
};

// Two equal spheres approaching head-on along x with relative speed 2 v0.
Collision head_on(double gn, double dt, double v0) {
  SystemConfig c = open_config(dt);
  c.pair.gn = gn;
  System s(c);
  s.add_particle(-kR - 1e-6, 0, 0.005, kR, kMass);
  s.add_particle(kR + 1e-6, 0, 0.005, kR, kMass);
  const double w0[3] = {0, 0, 0};
  const double va[3] = {v0, 0, 0}, vb[3] = {-v0, 0, 0};
  s.set_velocity(0, va, w0);
  s.set_velocity(1, vb, w0);
  s.prepare();
  Collision out;
  long long in_contact = 0;
  bool touched = false;
  for (int k = 0; k < 200000; ++k) {
    s.step(false);
    const double d = s.pos(1)[0] - s.pos(0)[0];
    if (d < 2 * kR) {
      ++in_contact;
      touched = true;
    } else if (touched) {
      break;
    }
  }
  out.contact_time = static_cast<double>(in_contact) * dt;
  out.v_after = s.vel(1)[0] - s.vel(0)[0];
  return out;
}

}  // namespace

TEST_CASE("Head-on collision: restitution and contact time of the linear spring-dashpot",
          "[dem][contact]") {
  // m_eff = m / 2; beta = gamma_n / (2 m_eff); w0^2 = k_n / m_eff;
  // t_c = pi / sqrt(w0^2 - beta^2); e = exp(-beta t_c).
  const double m_eff = kMass / 2;
  const double w0 = std::sqrt(kKn / m_eff);
  const double gn = 0.4 * 2 * std::sqrt(m_eff * kKn);  // 40 % of critical
  const double beta = gn / (2 * m_eff);
  const double tc = kPi / std::sqrt(w0 * w0 - beta * beta);
  const double e = std::exp(-beta * tc);
  const double dt = tc / 200;
  const double v0 = 0.05;
  const Collision r = head_on(gn, dt, v0);
  CHECK(r.contact_time == Approx(tc).margin(2 * dt));
  CHECK(r.v_after / (2 * v0) == Approx(e).epsilon(0.01));
  // Undamped: elastic, contact time pi / w0.
  const Collision u = head_on(0.0, dt, v0);
  CHECK(u.v_after / (2 * v0) == Approx(1.0).epsilon(1e-3));
  CHECK(u.contact_time == Approx(kPi / w0).margin(2 * dt));
}

TEST_CASE("Without damping and friction a many-particle system conserves energy",
          "[dem][contact]") {
  const double m_eff = kMass / 2;
  const double tc = kPi / std::sqrt(kKn / m_eff);
  SystemConfig c = open_config(tc / 50);
  c.barrel = true;  // frictionless, undamped barrel keeps them together
  c.barrel_law.kn = kKn;
  c.walls.barrel_radius_m = 4 * kR;
  c.walls.pitch_m = 8 * kR;
  System s(c);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int ix = -1; ix <= 1; ++ix)
    for (int iy = -1; iy <= 1; ++iy)
      for (int iz = 0; iz < 3; ++iz) {
        if (ix * ix + iy * iy > 1) continue;
        const int i =
            s.add_particle(ix * 2.05 * kR, iy * 2.05 * kR, (iz + 0.5) * 2.6 * kR, kR, kMass);
        const double v[3] = {0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng)};
        const double w[3] = {0, 0, 0};
        s.set_velocity(i, v, w);
      }
  s.prepare();
  auto energy = [&]() {
    double e = s.kinetic_energy();
    const double p = c.walls.pitch_m;
    for (int i = 0; i < s.size(); ++i) {
      for (int j = i + 1; j < s.size(); ++j) {
        double d[3];
        for (int k = 0; k < 3; ++k) d[k] = s.pos(i)[k] - s.pos(j)[k];
        d[2] -= p * std::round(d[2] / p);
        const double delta = 2 * kR - std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        if (delta > 0) e += 0.5 * kKn * delta * delta;
      }
      const double gap = c.walls.barrel_radius_m - std::hypot(s.pos(i)[0], s.pos(i)[1]);
      if (gap < kR) e += 0.5 * kKn * (kR - gap) * (kR - gap);
    }
    return e;
  };
  const double e0 = energy();
  int contacts_seen = 0;
  for (int k = 0; k < 4000; ++k) {
    s.step(false);
    if (s.diagnostics().max_overlap_ratio > 0) ++contacts_seen;
  }
  CHECK(contacts_seen > 300);
  CHECK(energy() == Approx(e0).epsilon(2e-3));
}

TEST_CASE("A sphere sliding on a wall ends rolling at 5/7 of its initial speed", "[dem][contact]") {
  SystemConfig c = damped_barrel_config(0.3);
  System s(c);
  // On the inside of the barrel at its bottom, pressed down by gravity, sliding along z (the barrel
  // is straight along z, so this is a flat wall for the motion).
  const double g = 9.81;
  const double rb = c.walls.barrel_radius_m;
  const double sag = kMass * g / kKn;
  const int i = s.add_particle(0, -(rb - kR + sag), 0.005, kR, kMass);
  const double v0 = 0.2;
  const double v[3] = {0, 0, v0}, w[3] = {0, 0, 0};
  s.set_velocity(i, v, w);
  s.set_gravity(0, -g, 0);
  s.prepare();
  // Sliding lasts 2 v0 / (7 mu g) ~ 20 ms; run 60 ms.
  const int steps = static_cast<int>(0.06 / c.dt_s);
  for (int k = 0; k < steps; ++k) s.step(false);
  CHECK(s.vel(i)[2] == Approx(5.0 / 7.0 * v0).epsilon(5e-3));
  // Rolling: the contact point is at rest. n = +e_y at the bottom; v_contact = v_z - R w_x.
  CHECK(s.vel(i)[2] - kR * s.omega(i)[0] == Approx(0.0).margin(1e-4 * v0));
}

namespace {
// A sphere on the bottom of the barrel under gravity tilted along the axis, g = (0, -g, g tan b),
// started at rest; after 5 ms the recorded barrel contacts are measured for 20 ms. Returns the
// mobilised barrel friction and the sphere's contact-point slip speed at the end.
double incline_friction(double mu, double tan_b, double& slip_out) {
  SystemConfig c = damped_barrel_config(mu);
  System s(c);
  const double g = 9.81, rb = c.walls.barrel_radius_m;
  const int i = s.add_particle(0, -(rb - kR + kMass * g / kKn), 0.005, kR, kMass);
  s.set_gravity(0, -g, g * tan_b);
  s.prepare();
  Geometry geo;
  geo.barrel_radius_m = rb;
  geo.shaft_radius_m = 0.0;
  geo.pitch_m = c.walls.pitch_m;
  MeasureOptions mo;
  mo.blocks = 1;
  Measurement m(geo, mo);
  const int settle = static_cast<int>(0.005 / c.dt_s), steps = static_cast<int>(0.02 / c.dt_s);
  for (int k = 0; k < settle; ++k) s.step(false);
  for (int k = 0; k < steps; ++k) {
    s.step(true);
    m.begin_sample(0.0, 0);
    REQUIRE(s.wall_records().size() == 1);
    const WallRecord& r = s.wall_records()[0];
    REQUIRE(r.particle == i);
    REQUIRE(r.surface == static_cast<int>(Surface::barrel));
    m.add_wall_contact(Surface::barrel, s.pos(i), r.c, r.f, r.rel_v);
    m.end_sample();
  }
  slip_out = std::fabs(s.vel(i)[2] - kR * s.omega(i)[0]);
  return m.result().wall(Surface::barrel).mobilised_friction;
}
}  // namespace

TEST_CASE("Mobilised friction: (2/7) tan b for a sphere rolling down an incline, mu when sliding",
          "[dem][contact][measure]") {
  // Rolling without slip (tan b < 3.5 mu): m a = m g sin b - F, I a / R^2 = F with I = 2/5 m R^2,
  // so F = (2/7) m g sin b against the normal force m g cos b. The contact point is at rest, so
  // only a measure along the particle's motion over the wall sees this friction.
  double slip = 0;
  const double rolling = incline_friction(0.3, 0.2, slip);
  CHECK(slip < 1e-3 * 0.2 * 9.81 * 0.025);
  CHECK(rolling == Approx(2.0 / 7.0 * 0.2).epsilon(0.02));
  // Sliding (tan b > 3.5 mu): the full Coulomb friction mu.
  const double sliding = incline_friction(0.1, 0.5, slip);
  CHECK(slip > 0.01);
  CHECK(sliding == Approx(0.1).epsilon(1e-3));
}

TEST_CASE("Oblique impacts follow the sticking and gross-sliding regimes (Chung and Ooi test 6)",
          "[dem][contact]") {
  // Undamped, k_t / k_n = 2/7: the tangential oscillation of the contact point has the period of
  // the normal one, and F_t / F_n = (2/7) v_t / v_n throughout. Hence for tan(theta) < 3.5 mu the
  // contact point's tangential velocity is exactly reversed; for tan(theta) > 7 mu the sphere
  // slides throughout: v_t' = v_t - 2 mu v_n, R w' = 5 mu v_n.
  const double tc = kPi / std::sqrt(kKn / kMass);
  const double mu = 0.3;
  auto impact = [&](double vt, double vn, double& vt_out, double& rw_out) {
    SystemConfig c = open_config(tc / 400);
    c.barrel = true;
    c.barrel_law.kn = kKn;
    c.barrel_law.kt = 2.0 / 7.0 * kKn;
    c.barrel_law.mu = mu;
    System s(c);
    const double rb = c.walls.barrel_radius_m;
    const int i = s.add_particle(0, -(rb - kR - 1e-7), 0.005, kR, kMass);
    const double v[3] = {0, -vn, vt}, w[3] = {0, 0, 0};
    s.set_velocity(i, v, w);
    s.prepare();
    bool touched = false;
    for (int k = 0; k < 100000; ++k) {
      s.step(false);
      const double gap = rb - std::hypot(s.pos(i)[0], s.pos(i)[1]);
      if (gap < kR) touched = true;
      if (touched && gap > kR) break;
    }
    vt_out = s.vel(i)[2];
    rw_out = kR * s.omega(i)[0];
  };
  const double vn = 0.1;
  {
    const double vt = 0.5 * vn;  // tan = 0.5 < 3.5 mu = 1.05
    double vt1, rw1;
    impact(vt, vn, vt1, rw1);
    CHECK(vt1 - rw1 == Approx(-vt).epsilon(0.01));
  }
  {
    const double vt = 5.0 * vn;  // tan = 5 > 7 mu = 2.1
    double vt1, rw1;
    impact(vt, vn, vt1, rw1);
    CHECK(vt1 == Approx(vt - 2 * mu * vn).epsilon(0.002));
    CHECK(rw1 == Approx(5 * mu * vn).epsilon(0.002));
  }
}

namespace {
// Two equal spheres in an undamped frictional glancing collision in the x-y plane (relative speed
// 0.2 m/s, impact parameter R), k_t = (2/7) k_n, mu = 0.3. Returns the change of the total angular
// momentum about the z axis (orbital + spin, I = 2/5 m R^2) over the collision, and sets the
// largest overlap and the tangential impulse on sphere 0.
double glancing_dL(double kn, double& max_overlap, double& tangential_impulse) {
  const double tc = kPi / std::sqrt(kn / (kMass / 2));
  SystemConfig c = open_config(tc / 200);
  c.pair.kn = kn;
  c.pair.kt = 2.0 / 7.0 * kn;
  c.pair.mu = 0.3;
  System s(c);
  s.add_particle(-kR - 1e-6, -0.5 * kR, 0.005, kR, kMass);
  s.add_particle(kR + 1e-6, 0.5 * kR, 0.005, kR, kMass);
  const double w0[3] = {0, 0, 0};
  const double va[3] = {0.1, 0, 0}, vb[3] = {-0.1, 0, 0};
  s.set_velocity(0, va, w0);
  s.set_velocity(1, vb, w0);
  s.prepare();
  const double inertia = 0.4 * kMass * kR * kR;
  auto lz = [&]() {
    double l = 0;
    for (int i = 0; i < 2; ++i)
      l +=
          kMass * (s.pos(i)[0] * s.vel(i)[1] - s.pos(i)[1] * s.vel(i)[0]) + inertia * s.omega(i)[2];
    return l;
  };
  const double l0 = lz();
  max_overlap = 0;
  bool touched = false;
  for (int k = 0; k < 100000; ++k) {
    s.step(false);
    const double d = std::hypot(s.pos(1)[0] - s.pos(0)[0], s.pos(1)[1] - s.pos(0)[1]);
    if (d < 2 * kR) {
      touched = true;
      max_overlap = std::max(max_overlap, 2 * kR - d);
    } else if (touched) {
      break;
    }
  }
  // The impulse on sphere 0 perpendicular to the line of centres at the end (~ the contact
  // tangent): the spin it gained is R J_t / I.
  tangential_impulse = inertia * std::fabs(s.omega(0)[2]) / kR;
  return lz() - l0;
}
}  // namespace

TEST_CASE("Angular momentum is conserved to the order of the overlap (contact arm R)",
          "[dem][contact]") {
  // With the torque arm R of each sphere (the LIGGGHTS convention), the pair's spin torques exceed
  // the orbital one by delta n x f_t: dL/dt = delta f_t, so |dL| <= delta_max J_t, and dL falls as
  // delta ~ k_n^(-1/2) when the contact stiffens.
  double d1 = 0, j1 = 0, d2 = 0, j2 = 0;
  const double dl1 = glancing_dL(kKn, d1, j1);
  const double dl2 = glancing_dL(16 * kKn, d2, j2);
  const double l_scale = kMass * 0.2 * kR;  // the orbital angular momentum of the pair
  INFO("dL " << dl1 << " and " << dl2 << " of " << l_scale << "; overlaps " << d1 << ", " << d2
             << "; J_t " << j1 << ", " << j2);
  REQUIRE(j1 > 0.05 * kMass * 0.1);  // friction really acted
  CHECK(std::fabs(dl1) <= d1 * j1);
  CHECK(std::fabs(dl2) <= d2 * j2);
  CHECK(d1 / d2 == Approx(4.0).epsilon(0.05));
  CHECK(std::fabs(dl1 / dl2) == Approx(4.0).epsilon(0.05));
  CHECK(std::fabs(dl1) < 0.1 * l_scale);
}

TEST_CASE("Pair forces cancel: total force is the wall force and axial momentum is conserved",
          "[dem][contact]") {
  const double tc = kPi / std::sqrt(kKn / kMass);
  SystemConfig c = open_config(tc / 30);
  c.barrel = true;  // frictionless barrel: no axial force
  c.barrel_law.kn = kKn;
  c.barrel_law.gn = 0.02;
  c.walls.barrel_radius_m = 5 * kR;
  c.walls.pitch_m = 10 * kR;
  c.pair.gn = 0.02;
  c.pair.gt = 0.01;
  c.pair.mu = 0.5;
  c.threads = 2;
  System s(c);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 40; ++k) {
    const int i =
        s.add_particle(3 * kR * u(rng), 3 * kR * u(rng), 5 * kR * (1 + u(rng)), 0.7 * kR, kMass);
    const double v[3] = {0.1 * u(rng), 0.1 * u(rng), 0.1 * u(rng)}, w[3] = {0, 0, 0};
    s.set_velocity(i, v, w);
  }
  s.prepare();
  auto pz = [&]() {
    double p = 0;
    for (int i = 0; i < s.size(); ++i) p += s.mass(i) * s.vel(i)[2];
    return p;
  };
  const double p0 = pz();
  double scale = 0;
  for (int k = 0; k < 3000; ++k) {
    s.step(true);
    double total[3] = {0, 0, 0}, wall[3] = {0, 0, 0};
    for (int i = 0; i < s.size(); ++i) {
      for (int q = 0; q < 3; ++q) total[q] += s.force(i)[q];
      for (int q = 0; q < 3; ++q) scale = std::max(scale, std::fabs(s.force(i)[q]));
    }
    for (const WallRecord& r : s.wall_records())
      for (int q = 0; q < 3; ++q) wall[q] += r.f[q];
    for (int q = 0; q < 3; ++q) REQUIRE(std::fabs(total[q] - wall[q]) <= 1e-12 * scale + 1e-300);
  }
  CHECK(scale > 0);
  CHECK(std::fabs(pz() - p0) <= 1e-12 * 40 * kMass * 0.1);
}

namespace {

// a and b are the same double to the bit (-0 differs from +0, a NaN equals only itself).
bool same_bits(double a, double b) {
  std::uint64_t ua = 0, ub = 0;
  std::memcpy(&ua, &a, sizeof a);
  std::memcpy(&ub, &b, sizeof b);
  return ua == ub;
}

// The outputs of pairs 0 .. m-1 (forces, n x f, histories) that differ in any bit between a and b.
int differing_outputs(const PairBatch& a, const PairBatch& b, int m) {
  int n = 0;
  for (int q = 0; q < m; ++q)
    for (const auto field :
         {&PairBatch::f0, &PairBatch::f1, &PairBatch::f2, &PairBatch::t0, &PairBatch::t1,
          &PairBatch::t2, &PairBatch::h0, &PairBatch::h1, &PairBatch::h2})
      n += same_bits((a.*field)[q], (b.*field)[q]) ? 0 : 1;
  return n;
}

// The gathered inputs of pairs 0 .. m-1 (radii, velocity differences, R w sums) that differ.
int differing_gathers(const PairBatch& a, const PairBatch& b, int m) {
  int n = 0;
  for (int q = 0; q < m; ++q)
    for (const auto field : {&PairBatch::ri, &PairBatch::rj, &PairBatch::dv0, &PairBatch::dv1,
                             &PairBatch::dv2, &PairBatch::ws0, &PairBatch::ws1, &PairBatch::ws2})
      n += same_bits((a.*field)[q], (b.*field)[q]) ? 0 : 1;
  return n;
}

}  // namespace

TEST_CASE("The pair gather's AVX2 build gathers the baseline build's values to the bit",
          "[dem][contact]") {
  if (!pair_kernel_has_avx2()) {
    WARN("the AVX2 build of the pair gather is not compared: "
         << (pair_kernel_avx2_built() ? "this processor lacks AVX2"
                                      : "this binary has no AVX2 build"));
    return;
  }
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int slots = 40, m = 61;
  std::vector<double> vel(3 * slots), omg(3 * slots), rad(slots);
  for (double& v : vel) v = 0.1 * u(rng);
  for (double& w : omg) w = 100 * u(rng);
  for (double& r : rad) r = kR * (1 + 0.1 * u(rng));
  PairBatch a{};
  for (int q = 0; q < m; ++q) {
    a.i[q] = static_cast<int>(rng() % slots);
    a.j[q] = static_cast<int>(rng() % slots);
  }
  PairBatch b = a;
  pair_gather_baseline(a, m, vel.data(), omg.data(), rad.data(), 0.97);
  pair_gather_avx2(b, m, vel.data(), omg.data(), rad.data(), 0.97);
  CHECK(a.dv0[0] != 0.0);  // something was gathered
  CHECK(differing_gathers(a, b, m) == 0);
}

TEST_CASE("The batched pair kernel gives contact_force's forces and histories to the bit",
          "[dem][contact]") {
  // Random touching pairs, half of them beyond the slip limit, through pair_kernel() and, one by
  // one, through contact_force() with the normal, overlap and contact-point velocity of its
  // definitions.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const double mu : {0.5, 0.0}) {
    const ContactLaw law{kKn, 0.8 * kKn, 2e-4, 1e-4, mu};
    const double dt = 1e-5;
    PairBatch b{};
    const int m = 61;  // not a multiple of the vector width
    for (int q = 0; q < m; ++q) {
      b.ri[q] = kR * (1 + 0.1 * u(rng));
      b.rj[q] = kR * (1 + 0.1 * u(rng));
      const double d = (b.ri[q] + b.rj[q]) * (1 - 0.01 * (1 + u(rng)));
      double e[3] = {u(rng), u(rng), u(rng)};
      const double len = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
      b.dx[q] = d * e[0] / len;
      b.dy[q] = d * e[1] / len;
      b.dz[q] = d * e[2] / len;
      b.dv0[q] = 0.1 * u(rng);
      b.dv1[q] = 0.1 * u(rng);
      b.dv2[q] = 0.1 * u(rng);
      b.ws0[q] = 1e-4 * u(rng);
      b.ws1[q] = 1e-4 * u(rng);
      b.ws2[q] = 1e-4 * u(rng);
      const double hs = (q % 2 ? 0.1 : 1e-7) * kR;  // beyond / within the slip limit
      b.h0[q] = hs * u(rng);
      b.h1[q] = hs * u(rng);
      b.h2[q] = hs * u(rng);
    }
    const PairBatch in = b;
    // The baseline build, against contact_force() below.
    const double mr = pair_kernel_baseline<true>(b, m, law, dt);
    if (pair_kernel_has_avx2()) {
      // The AVX2 build on the same pairs: every output to the bit.
      PairBatch g = in;
      const double mr_avx2 = pair_kernel_avx2<true>(g, m, law, dt);
      CHECK(same_bits(mr_avx2, mr));
      CHECK(differing_outputs(g, b, m) == 0);
    } else {
      WARN("the AVX2 build of the pair kernel is not compared: "
           << (pair_kernel_avx2_built() ? "this processor lacks AVX2"
                                        : "this binary has no AVX2 build"));
    }
    if (mu == 0.0) {
      // The frictionless kernel on the same pairs: the same forces.
      PairBatch c = in;
      pair_kernel_baseline<false>(c, m, law, dt);
      if (pair_kernel_has_avx2()) {
        PairBatch ca = in;
        pair_kernel_avx2<false>(ca, m, law, dt);
        CHECK(differing_outputs(ca, c, m) == 0);
      }
      for (int q = 0; q < m; ++q) {
        REQUIRE(c.f0[q] == b.f0[q]);
        REQUIRE(c.t2[q] == b.t2[q]);
        REQUIRE(c.h1[q] == 0.0);
      }
    }
    double mr_ref = 0;
    int sliding = 0;
    for (int q = 0; q < m; ++q) {
      const double r = std::sqrt(in.dx[q] * in.dx[q] + in.dy[q] * in.dy[q] + in.dz[q] * in.dz[q]);
      const double inv = 1.0 / r;
      const double n[3] = {in.dx[q] * inv, in.dy[q] * inv, in.dz[q] * inv};
      const double delta = (in.ri[q] + in.rj[q]) - r;
      const double v[3] = {in.dv0[q] - (in.ws1[q] * n[2] - in.ws2[q] * n[1]),
                           in.dv1[q] - (in.ws2[q] * n[0] - in.ws0[q] * n[2]),
                           in.dv2[q] - (in.ws0[q] * n[1] - in.ws1[q] * n[0])};
      double xi[3] = {in.h0[q], in.h1[q], in.h2[q]};
      const double x0[3] = {xi[0], xi[1], xi[2]};
      double f[3];
      const double fn = contact_force(law, delta, n, v, dt, xi, f);
      const double xn = x0[0] * n[0] + x0[1] * n[1] + x0[2] * n[2];
      const double stick2 = [&] {
        double s2 = 0;
        for (int c = 0; c < 3; ++c) {
          const double vt = v[c] - (v[0] * n[0] + v[1] * n[1] + v[2] * n[2]) * n[c];
          const double y = x0[c] + (vt * dt - xn * n[c]);
          s2 += y * y;
        }
        return law.kt * law.kt * s2;
      }();
      if (mu > 0 && stick2 > (mu * fn) * (mu * fn)) ++sliding;
      REQUIRE(b.f0[q] == f[0]);
      REQUIRE(b.f1[q] == f[1]);
      REQUIRE(b.f2[q] == f[2]);
      REQUIRE(b.h0[q] == xi[0]);
      REQUIRE(b.h1[q] == xi[1]);
      REQUIRE(b.h2[q] == xi[2]);
      REQUIRE(b.t0[q] == n[1] * f[2] - n[2] * f[1]);
      REQUIRE(b.t1[q] == n[2] * f[0] - n[0] * f[2]);
      REQUIRE(b.t2[q] == n[0] * f[1] - n[1] * f[0]);
      mr_ref = std::max(mr_ref, delta / (2.0 * std::min(in.ri[q], in.rj[q])));
    }
    REQUIRE(mr == mr_ref);
    if (mu > 0) {
      // Both regimes are exercised.
      REQUIRE(sliding >= 20);
      REQUIRE(sliding <= m - 20);
    }
  }
}
