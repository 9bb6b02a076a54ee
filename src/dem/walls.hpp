#pragma once
// The analytic walls of one pitch of the conveyor (no triangles), in the lab frame.
//
//   barrel: the inside of the cylinder r = r_b (at rest);
//   shaft:  the outside of the cylinder r = r_s (turning at omega about +e_z);
//   flight: the solid between the two helicoids z + h (theta - Theta) = +-t/2 (mod p), for radii
//           up to r_tip = r_b - clearance, h = p / (2 pi), Theta the screw angle (measure.hpp): a
//           flight of axial thickness t (its normal thickness is t cos(alpha(r))) with a flat
//           cylindrical tip r = r_tip, the same solid as the exported LIGGGHTS mesh
//           (src/liggghts/mesh.cpp). It turns at omega, so a point c of its surface moves with
//           omega e_z x c. Its volume per pitch is pi (r_tip^2 - r_s^2) t.
// The domain is periodic in z with period p, and the helicoid is too, so only the nearest sheet
// matters (sheets are p apart axially; contacts need p > t + 2 d_max).
//
// The distance to a face is exact: a face is a helicoid, and for a point at (r, theta) with axial
// offset a' from it, a foot point at angle theta + psi and radius rho has squared distance
//   r^2 + rho^2 - 2 r rho cos(psi) + (a' + h psi)^2,
// minimal over rho at rho = r cos(psi) (if <= r_tip), leaving f(psi) = r^2 sin^2(psi) + (a' + h
// psi)^2, solved for f'(psi) = 0 by Newton's method from the tangent-plane value psi0 = -a' h /
// (r^2 + h^2). When r cos(psi) > r_tip the foot is on the face's edge helix, g(psi) = r^2 + r_tip^2
// - 2 r r_tip cos(psi) + (a' + h psi)^2, also by Newton. Beyond the tip within the flight's axial
// span the nearest point is on the tip cylinder.

#include <algorithm>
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

// A cheap test: false when a centre at axial offset a from the mid-surface is certainly farther
// than reach from the flight. For a face at offset a' = |a| - t/2 and a foot at |psi| <= pi/2 (rho
// >= 0): d^2 = r^2 sin^2 psi + (a' + h psi)^2 >= (2 r psi / pi)^2 + (a' + h psi)^2 >= a'^2 q^2 /
// (q^2 + h^2), q = 2 r / pi; so d < reach needs |a'| < reach sqrt(1 + (h / q)^2).
inline bool flight_may_touch(const WallGeometry& w, double a, double r, double reach) {
  const double x = 1.5707963267948966 * w.lead_m / r;
  const double ap = std::fabs(a) - w.half_thickness_m;
  return ap <= 0 || ap * ap <= reach * reach * (1.0 + x * x);
}

// atan2(y, x) to within kFastAtan2Error rad, for pre-tests: octant reduction and atan(t) ~ t (pi/4
// + 0.273 (1 - t)) on [0, 1] (Rajan, Wang, Inkol and Joyal, IEEE Signal Process. Mag. 2006: error
// below 0.0038 rad). Results may differ from atan2 by 2 pi at the negative x axis.
inline constexpr double kFastAtan2Error = 0.005;
inline double fast_atan2(double y, double x) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
  const double t = hi > 0 ? lo / hi : 0.0;
  double a = t * (0.7853981633974483 + 0.273 * (1.0 - t));
  if (ay > ax) a = 1.5707963267948966 - a;
  if (x < 0) a = 3.141592653589793 - a;
  return y < 0 ? -a : a;
}

// A cheaper pre-test of flight_may_touch(w, flight_offset(w, Theta, x, y, z), r, reach): false only
// when that is false. The approximate angle moves the offset by at most h kFastAtan2Error (a
// difference of 2 pi is a whole pitch, which the reduction to the nearest sheet removes).
// flight_offset() with fast_atan2: within h kFastAtan2Error of it in magnitude (|a| moves by at
// most that; a difference of 2 pi is a whole pitch, which the reduction to the nearest sheet
// removes).
inline double flight_offset_approx(const WallGeometry& w, double screw_angle_rad, double x,
                                   double y, double z) {
  const double a0 = z + w.lead_m * (fast_atan2(y, x) - screw_angle_rad);
  return a0 - w.pitch_m * std::floor(a0 / w.pitch_m + 0.5);
}

// flight_may_touch_approx() given a = flight_offset_approx().
inline bool flight_may_touch_approx_at(const WallGeometry& w, double a, double r, double reach) {
  // flight_may_touch's test times r^2 (no division): ap^2 r^2 <= reach^2 (r^2 + (pi h / 2)^2).
  const double c = 1.5707963267948966 * w.lead_m;
  const double ap = std::fabs(a) - w.half_thickness_m - w.lead_m * kFastAtan2Error;
  return ap <= 0 || ap * ap * (r * r) <= reach * reach * (r * r + c * c);
}

inline bool flight_may_touch_approx(const WallGeometry& w, double screw_angle_rad, double x,
                                    double y, double z, double r, double reach) {
  return flight_may_touch_approx_at(w, flight_offset_approx(w, screw_angle_rad, x, y, z), r, reach);
}

// A lower bound on the distance from a centre at radius r > 0 to the flight, given ap <= |a| - t/2
// (a: the axial offset from the nearest sheet). It bounds the distance to the infinite thick
// helicoid (all radii, every sheet), which contains the flight and every foot flight_point() takes
// (faces and edge helices lie on its faces). A face point at angle theta + psi, radius rho >= 0:
// for |psi| <= pi/2, d^2 >= r^2 sin^2 psi + (A + h psi)^2 >= (2 r psi / pi)^2 + (A + h psi)^2 >=
// A^2 r^2 / (r^2 + (pi h / 2)^2), A >= ap the face's axial offset (the other face's is ap + t); for
// |psi| > pi/2, cos psi < 0 and d^2 >= r^2. So d >= min(ap r / sqrt(r^2 + (pi h / 2)^2), r), and 0
// when ap <= 0. The helicoid is invariant under the screw motion, so turning the screw by dTheta
// moves it by h |dTheta| at most (an axial translation), and the bound is 1-Lipschitz in the
// centre.
inline double flight_distance_bound(const WallGeometry& w, double ap, double r) {
  if (!(ap > 0)) return 0.0;
  const double c = 1.5707963267948966 * w.lead_m;
  return std::min(ap * r / std::sqrt(r * r + c * c), r);
}

// Flight: the nearest point of the flight surface. a: the axial offset from flight_offset().
// Precondition: r > 0. A centre inside the solid gets a negative gap.
inline WallPoint flight_point(const WallGeometry& w, double x, double y, double z, double a) {
  WallPoint q;
  q.a = a;
  const double r = std::sqrt(x * x + y * y);
  const double h = w.lead_m, rt = w.tip_radius_m, ht = w.half_thickness_m;
  const double ct = x / r, st = y / r;  // cos, sin of theta
  const double sgn = a >= 0 ? 1.0 : -1.0;
  const double ah = std::fabs(a);
  if (ah <= ht) {
    if (r > rt) {  // beside the tip cylinder
      q.gap = r - rt;
      q.n[0] = ct;
      q.n[1] = st;
      q.n[2] = 0;
      q.c[0] = rt * ct;
      q.c[1] = rt * st;
      q.c[2] = z;
      q.rho = rt;
    } else {  // inside the flight: push out through the nearer face
      const double s = std::sqrt(r * r + h * h);
      q.gap = -(ht - ah) * r / s;
      q.n[0] = -sgn * (h / s) * st;
      q.n[1] = sgn * (h / s) * ct;
      q.n[2] = sgn * r / s;
      q.c[0] = x;
      q.c[1] = y;
      q.c[2] = z - a + sgn * ht;
      q.rho = r;
    }
    return q;
  }
  const double ap = sgn * (ah - ht);  // offset from the face on this side
  // Face: minimise r^2 sin^2 psi + (ap + h psi)^2.
  double psi = -ap * h / (r * r + h * h);
  for (int it = 0; it < 12; ++it) {
    const double s2 = std::sin(2 * psi), c2 = std::cos(2 * psi);
    const double g1 = 0.5 * r * r * s2 + h * (ap + h * psi);
    const double g2 = r * r * c2 + h * h;
    const double step = g1 / g2;
    psi -= step;
    if (std::fabs(step) < 1e-12) break;  // the next error would be ~1e-24
  }
  // Where cos psi < 0 (a centre near the axis, far from the face: possible without a shaft) the
  // nearest face point for this psi is on the axis (rho = 0), which lies on the helicoid; the gap is
  // then the distance to a point of the face, never less than the true distance.
  double rho = std::max(0.0, r * std::cos(psi));
  if (rho > rt) {
    // Edge: minimise r^2 + rt^2 - 2 r rt cos psi + (ap + h psi)^2.
    rho = rt;
    psi = -ap * h / (r * rt + h * h);
    for (int it = 0; it < 12; ++it) {
      const double g1 = r * rt * std::sin(psi) + h * (ap + h * psi);
      const double g2 = r * rt * std::cos(psi) + h * h;
      const double step = g1 / g2;
      psi -= step;
      if (std::fabs(step) < 1e-12) break;  // the next error would be ~1e-24
    }
  }
  const double cp = std::cos(psi), sp = std::sin(psi);
  // Foot on the face at angle theta + psi, radius rho, axial z - ap - h psi.
  q.c[0] = rho * (ct * cp - st * sp);
  q.c[1] = rho * (st * cp + ct * sp);
  q.c[2] = z - ap - h * psi;
  const double dx = x - q.c[0], dy = y - q.c[1], dz = z - q.c[2];
  const double d = std::sqrt(dx * dx + dy * dy + dz * dz);
  q.gap = d;
  if (d > 0) {
    q.n[0] = dx / d;
    q.n[1] = dy / d;
    q.n[2] = dz / d;
  } else {  // on the face: its normal
    const double s = std::sqrt(rho * rho + h * h);
    q.n[0] = -sgn * (h / s) * st;
    q.n[1] = sgn * (h / s) * ct;
    q.n[2] = sgn * rho / s;
  }
  q.rho = rho;
  return q;
}

}  // namespace screwflow::dem
