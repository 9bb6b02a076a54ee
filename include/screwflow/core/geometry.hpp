#pragma once
// Screw geometry and the helix frames of Gupta and Nott (section 2).
//
// Coordinates are cylindrical (r, theta, z) about the screw axis e_z. The flights are the helicoids
// z = -h theta + const with lead h = p / (2 pi), so the helix angle at radius r is tan(alpha) = h /
// r.

#include <array>

namespace screwflow {

inline constexpr double kPi = 3.14159265358979323846;
// Standard gravity, m/s^2 (ISO 80000-3): the inlet head's pressure nu rho_p g H.
inline constexpr double kStandardGravity = 9.80665;

// A vector in the local cylindrical basis (e_r, e_theta, e_z).
struct CylVec {
  double r = 0.0;
  double theta = 0.0;
  double z = 0.0;
};

struct Geometry {
  double barrel_radius_m = 0.0;     // r_b
  double shaft_radius_m = 0.0;      // r_s
  double pitch_m = 0.0;             // p, axial distance between flights
  double flight_thickness_m = 0.0;  // used by the DEM only; the plug model neglects it
  double clearance_m = 0.0;         // flight tip to barrel gap, DEM only

  double lead_m() const { return pitch_m / (2.0 * kPi); }                   // h = p / (2 pi)
  double pitch_ratio() const { return pitch_m / (2.0 * barrel_radius_m); }  // p / D_b
  double gap_m() const { return barrel_radius_m - shaft_radius_m; }         // H = r_b - r_s
  double annulus_area_m2() const;                                           // pi (r_b^2 - r_s^2)
  double helix_angle_rad(double r_m) const;  // alpha(r) = atan(h / r)
  double barrel_helix_angle_rad() const { return helix_angle_rad(barrel_radius_m); }
};

// The paper's unit vectors on the flight at radius r (eqs. 2.4-2.7):
//   t_h = cos(alpha) e_theta - sin(alpha) e_z   (along the helix)
//   s_h = e_r                                   (across the flight, in its surface)
//   n_h = t_h x s_h = -sin(alpha) e_theta - cos(alpha) e_z
struct HelixFrame {
  CylVec t;
  CylVec s;
  CylVec n;
};
HelixFrame helix_frame(const Geometry& g, double r_m);

}  // namespace screwflow
