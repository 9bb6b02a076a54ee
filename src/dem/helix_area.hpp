#pragma once
// int sqrt(r^2 + h^2) dr: the helicoid's area per unit turn angle between two radii is
// F(r2) - F(r1) (the flight area element is sqrt(r^2 + h^2) dr dtheta).

#include <cmath>

namespace screwflow::dem {

// F(r) = (r sqrt(r^2 + h^2) + h^2 asinh(r / h)) / 2, an antiderivative of sqrt(r^2 + h^2).
inline double helix_arc_integral(double r, double h) {
  const double s = std::sqrt(r * r + h * h);
  return 0.5 * (r * s + (h > 0 ? h * h * std::asinh(r / h) : 0.0));
}

}  // namespace screwflow::dem
