#pragma once
// The six momentum balances of the wedge element of the rigid plug (docs/physics.md "Balances" and
// "Side faces"; Gupta and Nott, the balances of their section 2 and tables 1-2), per unit dtheta, in
// two forms:
//   corrected: with the resultants of the tractions on the two r-z side faces of the element;
//   paper:     as printed (no side-face terms except Pbar in (Fr)).
// Every balance is homogeneous of degree one in pressure, so any pressure unit (Pa, or the mean
// barrel pressure) may be used; residuals then carry that unit times m^2 (forces) or m^3 (torques).

#include <functional>

#include "screwflow/case/case.hpp"
#include "screwflow/model/solve.hpp"

namespace screwflow {

enum class BalanceForm { corrected, paper };
const char* to_string(BalanceForm f);

// SideResultants (the side-face tractions' resultants): screwflow/core/moments.hpp.

// All six residuals and the exact relation for plug angle phi_b, wall moments m and side resultants
// (corrected form). exact = (Tz) - h (Fz), written out independently as in docs/physics.md "Exact
// power relation": mu_s r_s S_s Ps0 + mu_w int (r^2 + h^2)(P_lw + P_tw) dr - mu_b r_b^2 Pb0 cos(phi +
// alpha_b) / cos(alpha_b). Times the slip rate (omega - Omega): the shaft and flight dissipation minus
// the power of the barrel's friction force seen in the screw frame (omega T - D_barrel, not the
// barrel dissipation D_barrel itself).
BalanceResiduals corrected_residuals(const Geometry& g, const Friction& f, double phi_b_rad,
                                     const PressureMoments& m, const SideResultants& side);

// The printed balances: (Fr) uses m.pbar, the other side terms are absent.
BalanceResiduals paper_residuals(const Geometry& g, const Friction& f, double phi_b_rad,
                                 const PressureMoments& m);

// The side resultants that make (Fr), (Ft), (Tr) and (Tt) of the corrected form hold exactly for
// the given wall moments (the wall moments alone fix them; m.pbar is ignored).
SideResultants side_resultants(const Geometry& g, const Friction& f, double phi_b_rad,
                               const PressureMoments& m);

// Margins of the side-face sign conditions for a compressive sigma_theta_theta: each must be >= 0.
//   pbar >= 0, zbar >= 0, p pbar - zbar >= 0.
struct SideSignMargins {
  double pbar = 0, zbar = 0, p_pbar_minus_zbar = 0;
  bool satisfied(double tol = 0.0) const {
    return pbar >= -tol && zbar >= -tol && p_pbar_minus_zbar >= -tol;
  }
};
SideSignMargins side_sign_margins(const Geometry& g, const SideResultants& side);

// The closed-form upper bound of phi_b over all non-negative pressure fields (PHYSICS.md "Why a
// closure is needed"): cot(phi_UB) = min over r in [r_s, r_b] of (r / r_b)(tan alpha(r) + mu_w) /
// (1 - mu_w tan alpha(r)), attained at r* = h (mu_w + sqrt(1 + mu_w^2)) (clamped into [r_s, r_b]).
// Returns 0 when the flights self-lock at every radius (r_b <= mu_w h). Independent of mu_b and
// mu_s.
double phi_upper_bound_rad(const Geometry& g, const Friction& f);

// A stress-free check of the element's geometry: the net force and torque (about the axis point on
// the leading flight at theta = 0) of an arbitrary traction field over the closed surface of a
// finite wedge theta in [0, dtheta], by tensor Gauss quadrature of `order` points per direction on
// each of the six faces (barrel, shaft, leading flight, trailing flight, two side faces), order
// <= 8. Vectors are Cartesian (x, y, z); traction(face, x, n) gives the traction on the element at
// point x with outward unit normal n.
struct Vec3 {
  double x = 0, y = 0, z = 0;
};
enum class ElementFace { barrel, shaft, leading, trailing, side_start, side_end };
struct ForceTorque {
  Vec3 force;
  Vec3 torque;
};
using TractionField = std::function<Vec3(ElementFace face, const Vec3& x, const Vec3& n)>;
ForceTorque wedge_resultant(const Geometry& g, double dtheta_rad, int order,
                            const TractionField& traction);

}  // namespace screwflow
