// Distances and normals of the analytic walls at hand-computed points, and against brute force.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem/walls.hpp"
#include "screwflow/core/geometry.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

WallGeometry walls() {
  WallGeometry w;
  w.barrel_radius_m = 8.0;
  w.shaft_radius_m = 2.75;
  w.tip_radius_m = 7.9;
  w.half_thickness_m = 0.5;
  w.pitch_m = 16.0;
  w.lead_m = 16.0 / (2 * kPi);
  return w;
}

// A point of the face z + h phi = side * t/2 at radius rho, angle phi (screw angle 0).
void sheet_point(const WallGeometry& w, double rho, double phi, double out[3], double side) {
  out[0] = rho * std::cos(phi);
  out[1] = rho * std::sin(phi);
  out[2] = -w.lead_m * phi + side * w.half_thickness_m;
}

// Unit normal of the helicoid z + h phi = 0 at (rho, phi), on the side of increasing z + h phi:
// grad(z + h phi) = e_z + (h / rho) e_phi.
void sheet_normal(const WallGeometry& w, double rho, double phi, double out[3]) {
  const double s = std::sqrt(rho * rho + w.lead_m * w.lead_m);
  out[0] = -w.lead_m / s * std::sin(phi);
  out[1] = w.lead_m / s * std::cos(phi);
  out[2] = rho / s;
}

WallPoint flight_at(const WallGeometry& w, const double x[3], double screw_angle = 0.0) {
  double z = std::fmod(x[2], w.pitch_m);
  if (z < 0) z += w.pitch_m;
  const double a = flight_offset(w, screw_angle, x[0], x[1], z);
  return flight_point(w, x[0], x[1], z, a);
}

// Brute-force distance from x to the flight surface: both faces (rho in [0, r_tip]) and the tip
// cylinder between them, three sheets.
double brute_distance(const WallGeometry& w, const double x[3]) {
  double best = 1e300;
  const double theta = std::atan2(x[1], x[0]);
  auto try_point = [&](const double p[3]) {
    const double d2 = (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) +
                      (x[2] - p[2]) * (x[2] - p[2]);
    best = std::min(best, d2);
  };
  for (int k = -1; k <= 1; ++k) {
    for (int ip = -400; ip <= 400; ++ip) {
      const double phi = theta + 0.8 * ip / 400.0;
      for (double side : {-1.0, 1.0}) {
        for (int ir = 0; ir <= 400; ++ir) {
          const double rho = w.tip_radius_m * ir / 400.0;
          const double p[3] = {rho * std::cos(phi), rho * std::sin(phi),
                               -w.lead_m * phi + side * w.half_thickness_m + k * w.pitch_m};
          try_point(p);
        }
      }
      for (int iz = 0; iz <= 20; ++iz) {
        const double p[3] = {
            w.tip_radius_m * std::cos(phi), w.tip_radius_m * std::sin(phi),
            -w.lead_m * phi + w.half_thickness_m * (2.0 * iz / 20 - 1) + k * w.pitch_m};
        try_point(p);
      }
    }
  }
  return std::sqrt(best);
}

}  // namespace

TEST_CASE("Barrel and shaft gaps and normals are radial", "[dem][walls]") {
  const WallGeometry w = walls();
  const WallPoint b = barrel_point(w, 3.0, 4.0, 1.0);  // r = 5
  CHECK(b.gap == Approx(3.0));
  CHECK(b.n[0] == Approx(-0.6));
  CHECK(b.n[1] == Approx(-0.8));
  CHECK(b.n[2] == 0.0);
  CHECK(b.c[0] == Approx(4.8));
  CHECK(b.c[1] == Approx(6.4));
  const WallPoint s = shaft_point(w, 3.0, 4.0, 1.0);
  CHECK(s.gap == Approx(2.25));
  CHECK(s.n[0] == Approx(0.6));
  CHECK(s.n[1] == Approx(0.8));
  CHECK(s.c[0] == Approx(0.6 * 2.75));
}

TEST_CASE("A point offset along a face normal is at that distance from the flight",
          "[dem][walls]") {
  const WallGeometry w = walls();
  for (double rho : {3.0, 5.0, 7.5}) {
    for (double phi : {0.3, 2.0, -1.0}) {
      for (double s : {0.05, 0.4, -0.7}) {
        const double side = s > 0 ? 1.0 : -1.0;
        double p[3], n[3];
        sheet_point(w, rho, phi, p, side);
        sheet_normal(w, rho, phi, n);
        const double x[3] = {p[0] + s * n[0], p[1] + s * n[1], p[2] + s * n[2]};
        const WallPoint q = flight_at(w, x);
        INFO("rho " << rho << " phi " << phi << " s " << s);
        CHECK(q.gap == Approx(std::fabs(s)).margin(1e-12));
        CHECK(q.n[0] == Approx(side * n[0]).margin(1e-12));
        CHECK(q.n[1] == Approx(side * n[1]).margin(1e-12));
        CHECK(q.n[2] == Approx(side * n[2]).margin(1e-12));
        CHECK(q.rho == Approx(rho).margin(1e-12));
        CHECK(q.c[0] == Approx(p[0]).margin(1e-12));
        CHECK(q.c[1] == Approx(p[1]).margin(1e-12));
        CHECK(std::remainder(q.c[2] - p[2], w.pitch_m) == Approx(0.0).margin(1e-12));
      }
    }
  }
  // The face at radius r lies t/2 above the mid-surface axially: its normal distance from a point
  // on the mid-surface is (t/2) cos(alpha) to first order, and the point is inside (negative gap).
  const double x[3] = {5.0, 0.0, 0.0};
  const WallPoint q = flight_at(w, x);
  CHECK(q.gap < 0);
}

TEST_CASE("Flight distances are continuous across the periodic seam", "[dem][walls]") {
  const WallGeometry w = walls();
  // A point of the lower face at phi = 0.05 has z = -0.05 h - t/2 < 0; offset further down it wraps
  // to z near p.
  double p[3], n[3];
  sheet_point(w, 5.0, 0.05, p, -1.0);
  sheet_normal(w, 5.0, 0.05, n);
  const double s = -0.3;
  const double x[3] = {p[0] + s * n[0], p[1] + s * n[1], p[2] + s * n[2]};
  REQUIRE(x[2] < 0);
  const double wrapped[3] = {x[0], x[1], x[2] + w.pitch_m};
  const WallPoint q = flight_at(w, wrapped);
  CHECK(q.gap == Approx(0.3).margin(1e-12));
  CHECK(q.n[2] == Approx(-n[2]).margin(1e-12));
  CHECK(q.a < 0);  // below the sheet: it is the leading flight for this point
  const double up[3] = {x[0], x[1], x[2] + 2 * w.pitch_m};
  CHECK(flight_at(w, up).gap == Approx(q.gap).margin(1e-12));
}

TEST_CASE("Beyond the flight tip the nearest point is on the tip or its edge", "[dem][walls]") {
  const WallGeometry w = walls();
  const double phi = 0.7, off = 0.08;
  const double r = w.tip_radius_m + off;
  {
    // At the mid-height of the flight: the tip cylinder, gap r - r_tip, normal e_r.
    const double x[3] = {r * std::cos(phi), r * std::sin(phi), -w.lead_m * phi + w.pitch_m};
    const WallPoint q = flight_at(w, x);
    CHECK(q.rho == Approx(w.tip_radius_m));
    CHECK(q.gap == Approx(off).margin(1e-12));
    CHECK(q.n[0] == Approx(std::cos(phi)).margin(1e-12));
    CHECK(q.n[1] == Approx(std::sin(phi)).margin(1e-12));
    CHECK(q.n[2] == Approx(0.0).margin(1e-12));
  }
  {
    // Radially outwards from the upper edge helix at phi: that edge is nearest, at distance off.
    const double x[3] = {r * std::cos(phi), r * std::sin(phi),
                         -w.lead_m * phi + w.half_thickness_m + w.pitch_m};
    const WallPoint q = flight_at(w, x);
    CHECK(q.gap == Approx(off).margin(1e-12));
    CHECK(q.n[0] == Approx(std::cos(phi)).margin(1e-9));
    CHECK(q.n[2] == Approx(0.0).margin(1e-9));
  }
}

TEST_CASE("Turning the screw by Theta turns the flight", "[dem][walls]") {
  const WallGeometry w = walls();
  double p[3], n[3];
  sheet_point(w, 4.0, 1.0, p, 1.0);
  sheet_normal(w, 4.0, 1.0, n);
  const double x[3] = {p[0] + 0.7 * n[0], p[1] + 0.7 * n[1], p[2] + 0.7 * n[2]};
  const WallPoint q0 = flight_at(w, x);
  // Rotate the point and the screw by the same angle: same gap.
  const double T = 0.9;
  const double xr[3] = {x[0] * std::cos(T) - x[1] * std::sin(T),
                        x[0] * std::sin(T) + x[1] * std::cos(T), x[2]};
  CHECK(flight_at(w, xr, T).gap == Approx(q0.gap).margin(1e-12));
  // Rotating the screw alone by Theta is the same as lowering the point by h Theta.
  const double xl[3] = {x[0], x[1], x[2] - w.lead_m * T};
  CHECK(flight_at(w, x, T).gap == Approx(flight_at(w, xl).gap).margin(1e-12));
}

TEST_CASE("Flight distances agree with a brute-force search", "[dem][walls]") {
  const WallGeometry w = walls();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> ur(3.0, 8.0), ut(-kPi, kPi), uz(0.0, 16.0);
  int checked = 0;
  for (int k = 0; k < 16; ++k) {
    const double r = ur(rng), t = ut(rng), z = uz(rng);
    const double x[3] = {r * std::cos(t), r * std::sin(t), z};
    const WallPoint q = flight_at(w, x);
    if (q.gap > 2.0) continue;  // the search grid only covers nearby feet
    const double brute = brute_distance(w, x);
    INFO("r " << r << " theta " << t << " z " << z);
    CHECK(q.gap <= brute + 1e-9);                // exact is never worse than the grid
    CHECK(q.gap == Approx(brute).margin(2e-3));  // grid spacing ~ 0.02 in rho and angle
    ++checked;
  }
  CHECK(checked >= 3);
}

TEST_CASE("The approximate angle's pre-test never rejects what the exact test accepts",
          "[dem][walls]") {
  // fast_atan2 against std::atan2 on a fine circle (the error bound), and the pre-test against
  // flight_may_touch at random centres, screw angles and reaches.
  double worst = 0;
  for (int k = 0; k <= 100000; ++k) {
    const double phi = -kPi + 2 * kPi * k / 100000.0;
    const double x = std::cos(phi), y = std::sin(phi);
    double d = std::fabs(fast_atan2(y, x) - std::atan2(y, x));
    d = std::min(d, std::fabs(d - 2 * kPi));
    worst = std::max(worst, d);
  }
  CHECK(worst < kFastAtan2Error);
  CHECK(worst > 1e-3);  // the bound is not vacuous: the approximation is coarse
  const WallGeometry w = walls();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  long long accepted = 0, rejected = 0;
  for (int k = 0; k < 200000; ++k) {
    const double r = w.shaft_radius_m + (w.barrel_radius_m - w.shaft_radius_m) * u(rng);
    const double phi = 2 * kPi * u(rng) - kPi;
    const double x = r * std::cos(phi), y = r * std::sin(phi), z = w.pitch_m * u(rng);
    const double theta = 20 * u(rng), reach = w.pitch_m * 0.2 * u(rng);
    const bool exact = flight_may_touch(w, flight_offset(w, theta, x, y, z), r, reach);
    const bool approx = flight_may_touch_approx(w, theta, x, y, z, r, reach);
    if (exact) REQUIRE(approx);
    (approx ? accepted : rejected) += 1;
  }
  CHECK(rejected > 10000);  // and it does reject
  CHECK(accepted > 10000);
}

namespace {

// The distance from x to the solid flight (every sheet) at screw angle theta, computed
// independently of flight_point: the flight's section by the half-plane at angle psi is the
// rectangle r_s <= rho <= r_tip, |z - z_k(psi)| <= t/2 (z_k = h (theta - psi) + k p), so the
// squared distance to it is r^2 + rho*^2 - 2 r rho* cos(phi - psi) + dz^2 with rho* = r cos(phi -
// psi) clamped to [r_s, r_tip] and dz = max(0, |a(psi)| - t/2), a the axial offset from the
// nearest sheet. Minimised over psi on a grid of 720 over the turn, then on local grids around
// the best, each 5 times finer (18 rounds: a step of 2e-15 rad at the end).
double flight_solid_distance(const WallGeometry& w, double theta, const double x[3]) {
  const double r = std::hypot(x[0], x[1]), phi = std::atan2(x[1], x[0]);
  auto d2 = [&](double psi) {
    const double rho =
        std::min(std::max(r * std::cos(phi - psi), w.shaft_radius_m), w.tip_radius_m);
    double a = x[2] + w.lead_m * (psi - theta);
    a -= w.pitch_m * std::round(a / w.pitch_m);
    const double dz = std::max(0.0, std::fabs(a) - w.half_thickness_m);
    return std::max(0.0, r * r + rho * rho - 2 * r * rho * std::cos(phi - psi)) + dz * dz;
  };
  double step = 2 * kPi / 720, best_psi = 0, best = 1e300;
  for (int i = 0; i < 720; ++i) {
    const double psi = -kPi + step * i, f = d2(psi);
    if (f < best) best = f, best_psi = psi;
  }
  for (int round = 0; round < 18; ++round) {
    const double c = best_psi;
    for (int k = -10; k <= 10; ++k) {
      const double psi = c + step * k, f = d2(psi);
      if (f < best) best = f, best_psi = psi;
    }
    step /= 5;
  }
  return std::sqrt(best);
}

// The bound of one geometry: against the flight test (contacts of radius R), under the margins'
// motion rule, and against the solid's distance (flight_solid_distance) at random screw angles.
void check_flight_distance_bound(const WallGeometry& w, unsigned seed) {
  INFO("r_s " << w.shaft_radius_m << " p " << w.pitch_m << " h " << w.lead_m);
  const double c = w.half_thickness_m + w.lead_m * kFastAtan2Error;
  auto bound = [&](double theta, const double x[3]) {
    const double r = std::hypot(x[0], x[1]);
    return flight_distance_bound(w, std::fabs(flight_offset_approx(w, theta, x[0], x[1], x[2])) - c,
                                 r);
  };
  auto touches = [&](double theta, const double x[3], double R) {
    const double r = std::hypot(x[0], x[1]);
    const double reach = R + w.half_thickness_m;
    if (!flight_may_touch_approx(w, theta, x[0], x[1], x[2], r, reach)) return false;
    const double a = flight_offset(w, theta, x[0], x[1], x[2]);
    if (!flight_may_touch(w, a, r, reach)) return false;
    return flight_point(w, x[0], x[1], x[2], a).gap < R;
  };
  // Centres from the shaft (or 0.05 from the axis) to 1 beyond the barrel, axially within 8 of a
  // sheet (the whole pitch at p = 16).
  const double r_lo = std::max(w.shaft_radius_m, 0.05), band = std::min(w.pitch_m, 16.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto centre = [&](double theta, double x[3]) {
    const double r = r_lo + (w.barrel_radius_m + 1 - r_lo) * u(rng);
    const double phi = 2 * kPi * u(rng) - kPi;
    x[0] = r * std::cos(phi);
    x[1] = r * std::sin(phi);
    x[2] = w.lead_m * (theta - phi) + band * (u(rng) - 0.5);
  };
  int positive = 0, tight = 0, contacts = 0;
  const int n = 100000;
  for (int k = 0; k < n; ++k) {
    const double theta = 20 * u(rng) - 10, R = 0.2 + 0.8 * u(rng);
    double x[3];
    centre(theta, x);
    const double b = bound(theta, x);
    INFO("x " << x[0] << " " << x[1] << " " << x[2] << " theta " << theta << " R " << R);
    REQUIRE(b >= 0);
    if (touches(theta, x, R)) {
      REQUIRE(b < R);
      ++contacts;
    }
    if (b > 0) {
      const double a = flight_offset(w, theta, x[0], x[1], x[2]);
      const double d = flight_point(w, x[0], x[1], x[2], a).gap;
      positive += 1;
      tight += std::fabs(a) < 0.25 * w.pitch_m && b > 0.5 * d;
    }
    // Moved and turned.
    const double e[3] = {0.3 * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5), 0.3 * (u(rng) - 0.5)};
    const double dtheta = 0.2 * (u(rng) - 0.5);
    const double y[3] = {x[0] + e[0], x[1] + e[1], x[2] + e[2]};
    const double moved =
        b - std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - w.lead_m * std::fabs(dtheta);
    if (touches(theta + dtheta, y, R)) REQUIRE(moved < R);
  }
  CHECK(contacts > n / 20);
  CHECK(positive > n / 2);  // not vacuous: most centres are outside the flight by a margin
  CHECK(tight > n / 4);     // and near the flight the bound is within a factor 2
  // Against the distance to the solid flight, at random screw angles: bound <= distance to 1e-9
  // relative. The reference is a distance to points of the flight, so it is at most the gap of
  // flight_point's foot (outside the flight, the foot outside the shaft), to the same tolerance.
  int near = 0, agree = 0;
  for (int k = 0; k < 400; ++k) {
    const double theta = 20 * u(rng) - 10;
    double x[3];
    centre(theta, x);
    const double d = flight_solid_distance(w, theta, x);
    const double b = bound(theta, x);
    INFO("x " << x[0] << " " << x[1] << " " << x[2] << " theta " << theta << " distance " << d
              << " bound " << b);
    CHECK(b <= d * (1 + 1e-9) + 1e-12);
    const double a = flight_offset(w, theta, x[0], x[1], x[2]);
    const WallPoint q = flight_point(w, x[0], x[1], x[2], a);
    INFO("flight_point gap " << q.gap << " foot radius " << q.rho);
    if (q.gap > 0 && q.rho >= w.shaft_radius_m) {
      CHECK(d <= q.gap * (1 + 1e-9) + 1e-12);
      // Within reach of a contact (d < 1.5) and with a shaft, flight_point's foot is the nearest
      // point: the two agree to 1e-9. (Without a shaft, near the axis, flight_point's gap is up to
      // 3 % above the distance to the axis, which the flight's inner edge reaches.)
      if (w.shaft_radius_m > 0 && d < 1.5) {
        CHECK(d >= q.gap * (1 - 1e-9) - 1e-12);
        ++agree;
      }
    }
    near += d > 0 && b > 0.5 * d;
  }
  CHECK(near > 50);  // the bound is not trivially small
  if (w.shaft_radius_m > 0) CHECK(agree > 20);
}

}  // namespace

TEST_CASE("The flight distance bound excludes every contact the flight test finds",
          "[dem][walls]") {
  // flight_distance_bound from the approximate offset (as the wall margins use it): where the
  // flight test (the pre-tests, then flight_point's gap < R, as System::finish_forces does it)
  // finds a contact of radius R, the bound is below R; and it stays so for a centre moved by e and
  // the screw turned by dTheta when the bound less |e| and h |dTheta| is used (the margins' motion
  // rule). Then the bound against the distance to the solid flight. Lengths in d_p.
  WallGeometry w = walls();  // p/D 1, r_s 2.75 > h = 2.55
  check_flight_distance_bound(w, 5);
  w.pitch_m = 80.0;  // p/D 5: h = 12.7 > r_b
  w.lead_m = w.pitch_m / (2 * kPi);
  check_flight_distance_bound(w, 6);
  w = walls();  // no shaft
  w.shaft_radius_m = 0.0;
  check_flight_distance_bound(w, 7);
}

TEST_CASE("Without a shaft, a centre near the axis far from the flight gets no false contact",
          "[dem][walls]") {
  // A shaftless screw (r_s = 0, allowed by the case reader). At r = 0.6, axial offset 6 from the
  // mid-sheet (5.5 beyond the face), the face's Newton iteration ends at |psi| > pi/2, where
  // r cos(psi) < 0 is no radius of the face; the gap must still not be below the true distance.
  WallGeometry w = walls();
  w.shaft_radius_m = 0.0;
  const double x = 0.6, y = 0.0, z = 6.0;
  const double a = flight_offset(w, 0.0, x, y, z);
  REQUIRE(a == Approx(6.0));
  const WallPoint q = flight_point(w, x, y, z, a);
  // The true distance to the upper face (z + h phi = t/2) by brute force over rho in [0, r_tip],
  // phi in one turn around the centre's own angle (the nearer sheet; the next one is 10 away).
  double best = 1e300;
  for (int i = 0; i <= 4000; ++i) {
    const double phi = -kPi + 2 * kPi * i / 4000.0;
    for (int j = 0; j <= 800; ++j) {
      const double rho = w.tip_radius_m * j / 800.0;
      double p[3];
      sheet_point(w, rho, phi, p, +1.0);
      best = std::min(best, std::hypot(x - p[0], y - p[1], z - p[2]));
    }
  }
  INFO("gap " << q.gap << ", brute-force distance " << best);
  // The grid's spacing (about 0.01 in rho and 0.0016 rad) bounds how far its minimum lies above
  // the true distance.
  CHECK(q.gap >= best - 0.02);
  CHECK(q.gap > 0.5);  // a particle of radius 0.5 there does not touch the flight
}
