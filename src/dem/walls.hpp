#pragma once
// The analytic walls of one pitch of the conveyor (no triangles), in the lab frame.
//
//   barrel: the inside of the cylinder r = r_b (at rest);
//   shaft:  the outside of the cylinder r = r_s (turning at omega about +e_z);
//   flight: the points within half_thickness of the helicoid mid-surface
//           S = {(rho cos phi, rho sin phi, z) : z + h (phi - Theta) = 0 mod p, 0 <= rho <= r_tip},
//           h = p / (2 pi), r_tip = r_b - clearance, Theta the screw angle (measure.hpp). The
//           flight is thus of uniform normal thickness t with a rounded edge of radius t/2 at the
//           tip; it turns at omega, so a point c of its surface moves with omega e_z x c.
// The domain is periodic in z with period p, and the helicoid is too, so only the nearest sheet
// matters (sheets are p apart axially; contacts need p > t + 2 d_max).
//
// The distance to the mid-surface is exact: for a point at (r, theta) with axial offset a from the
// nearest sheet, a foot point at angle theta + psi and radius rho has squared distance
//   r^2 + rho^2 - 2 r rho cos(psi) + (a + h psi)^2,
// minimal over rho at rho = r cos(psi) (if <= r_tip), leaving f(psi) = r^2 sin^2(psi) + (a + h
// psi)^2, solved for f'(psi) = 0 by Newton's method from the tangent-plane value psi0 = -a h / (r^2
// + h^2). When r cos(psi) > r_tip the foot is on the tip helix, g(psi) = r^2 + r_tip^2 - 2 r r_tip
// cos(psi)
// + (a + h psi)^2, also by Newton.

#include <cmath>

namespace screwflow::dem {

struct WallGeometry {
  double barrel_radius_m = 0;   // r_b
  double shaft_radius_m = 0;    // r_s
  double tip_radius_m = 0;      // r_tip = r_b - clearance
  double half_thickness_m = 0;  // t / 2
  double pitch_m = 0;           // p
  double lead_m = 0;            // h = p / (2 pi)
};

// The nearest point of a wall surface to a particle centre.
struct WallPoint {
  double gap = 0;  // signed distance from the centre to the wall surface (> 0 in free space)
  double n[3] = {0, 0, 0};  // unit normal of the surface at the foot, pointing into the free space
  double c[3] = {0, 0, 0};  // the foot: the point of the wall surface nearest to the centre
  double rho = 0;           // flight: radius of the mid-surface foot
  double a = 0;             // flight: axial offset from the nearest sheet, in [-p/2, p/2)
};

// Barrel: gap = r_b - r, normal -e_r. Precondition: r > 0.
inline WallPoint barrel_point(const WallGeometry& w, double x, double y, double z) {
  WallPoint q;
  const double r = std::sqrt(x * x + y * y);
  const double inv = r > 0 ? 1.0 / r : 0.0;
  q.gap = w.barrel_radius_m - r;
  q.n[0] = -x * inv;
  q.n[1] = -y * inv;
  q.n[2] = 0;
  q.c[0] = x * inv * w.barrel_radius_m;
  q.c[1] = y * inv * w.barrel_radius_m;
  q.c[2] = z;
  return q;
}

// Shaft: gap = r - r_s, normal +e_r.
inline WallPoint shaft_point(const WallGeometry& w, double x, double y, double z) {
  WallPoint q;
  const double r = std::sqrt(x * x + y * y);
  const double inv = r > 0 ? 1.0 / r : 0.0;
  q.gap = r - w.shaft_radius_m;
  q.n[0] = r > 0 ? x * inv : 1.0;
  q.n[1] = y * inv;
  q.n[2] = 0;
  q.c[0] = q.n[0] * w.shaft_radius_m;
  q.c[1] = q.n[1] * w.shaft_radius_m;
  q.c[2] = z;
  return q;
}

// Axial offset of (x, y, z) from the nearest flight sheet at screw angle Theta, in [-p/2, p/2).
inline double flight_offset(const WallGeometry& w, double screw_angle_rad, double x, double y,
                            double z) {
  const double theta = std::atan2(y, x);
  const double a = z + w.lead_m * (theta - screw_angle_rad);
  return a - w.pitch_m * std::floor(a / w.pitch_m + 0.5);
}

// A cheap test: false when the centre is certainly farther than reach from the flight mid-surface.
// From |z - z_foot| = |a + h psi| <= d and r |sin psi| <= d: |a| <= d (1 + (pi/2) h / r).
inline bool flight_may_touch(const WallGeometry& w, double a, double r, double reach) {
  return std::fabs(a) <= reach * (1.0 + 1.5707963267948966 * w.lead_m / r);
}

// Flight: the nearest point of the flight surface (mid-surface offset by t/2 along the normal).
// a: the axial offset from flight_offset(). Precondition: r > 0.
inline WallPoint flight_point(const WallGeometry& w, double x, double y, double z, double a) {
  WallPoint q;
  const double r = std::sqrt(x * x + y * y);
  const double h = w.lead_m, rt = w.tip_radius_m;
  const double ct = x / r, st = y / r;  // cos, sin of theta
  // Face: minimise r^2 sin^2 psi + (a + h psi)^2.
  double psi = -a * h / (r * r + h * h);
  for (int it = 0; it < 12; ++it) {
    const double s2 = std::sin(2 * psi), c2 = std::cos(2 * psi);
    const double g1 = 0.5 * r * r * s2 + h * (a + h * psi);
    const double g2 = r * r * c2 + h * h;
    const double step = g1 / g2;
    psi -= step;
    if (std::fabs(step) < 1e-15) break;
  }
  double rho = r * std::cos(psi);
  if (rho > rt) {
    // Tip: minimise r^2 + rt^2 - 2 r rt cos psi + (a + h psi)^2.
    rho = rt;
    psi = -a * h / (r * rt + h * h);
    for (int it = 0; it < 12; ++it) {
      const double g1 = r * rt * std::sin(psi) + h * (a + h * psi);
      const double g2 = r * rt * std::cos(psi) + h * h;
      const double step = g1 / g2;
      psi -= step;
      if (std::fabs(step) < 1e-15) break;
    }
  }
  const double cp = std::cos(psi), sp = std::sin(psi);
  // Foot on the mid-surface at angle theta + psi, radius rho, axial z - a - h psi.
  const double fx = rho * (ct * cp - st * sp);
  const double fy = rho * (st * cp + ct * sp);
  const double fz = z - a - h * psi;
  double dx = x - fx, dy = y - fy, dz = z - fz;
  double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (!(d > 0)) {
    // On the mid-surface itself: use the face normal on the side of positive a.
    const double s = std::sqrt(rho * rho + h * h);
    const double et[2] = {-st, ct};
    dx = (h / s) * et[0];
    dy = (h / s) * et[1];
    dz = rho / s;
    d = 1.0;
    q.gap = -w.half_thickness_m;
  } else {
    q.gap = d - w.half_thickness_m;
  }
  q.n[0] = dx / d;
  q.n[1] = dy / d;
  q.n[2] = dz / d;
  q.c[0] = fx + w.half_thickness_m * q.n[0];
  q.c[1] = fy + w.half_thickness_m * q.n[1];
  q.c[2] = fz + w.half_thickness_m * q.n[2];
  q.rho = rho;
  q.a = a;
  return q;
}

}  // namespace screwflow::dem
