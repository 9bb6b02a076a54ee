#pragma once
// The linear spring-dashpot-slider contact (Gupta and Nott, Appendix), with the definitions of
// LIGGGHTS' `model hooke/stiffness absolute_damping on` and `tangential history`:
//
//   normal:     F_n = (k_n delta - gamma_n v_n) n                 (delta > 0 the overlap; n from
//   the
//                                                                  other body to this one; v_n =
//                                                                  v.n)
//   tangential: xi  <- xi - (xi.n) n + v_t dt                     (the history: elastic tangential
//                                                                  displacement, kept in the
//                                                                  tangent plane of the current
//                                                                  contact)
//               F_t = -k_t xi - gamma_t v_t                       while k_t |xi| <= mu |F_n|,
//               otherwise sliding: xi <- xi mu |F_n| / (k_t |xi|), F_t = -k_t xi (no dashpot).
// v is the velocity of this body's contact point relative to the other's, v_t = v - v_n n.
// gamma_n and gamma_t are absolute (N s/m), the same for every pair and for walls. The normal force
// may turn attractive at the end of a contact (LIGGGHTS' limitForce off); the closed forms of the
// restitution coefficient e = exp(-gamma t_c / (2 m_eff)) assume exactly that.

#include <cmath>

namespace screwflow::dem {

// c = a x b.
inline void cross(const double a[3], const double b[3], double c[3]) {
  c[0] = a[1] * b[2] - a[2] * b[1];
  c[1] = a[2] * b[0] - a[0] * b[2];
  c[2] = a[0] * b[1] - a[1] * b[0];
}

struct ContactLaw {
  double kn = 0;  // N/m
  double kt = 0;  // N/m
  double gn = 0;  // N s/m
  double gt = 0;  // N s/m
  double mu = 0;  // Coulomb coefficient
};

// Contact force on this body (f, N) for overlap delta (m, > 0), unit normal n (pointing towards
// this body), relative contact-point velocity v (m/s) and time step dt; updates the history xi (m).
// Returns the normal force component F_n (N, > 0 repulsive).
inline double contact_force(const ContactLaw& law, double delta, const double n[3],
                            const double v[3], double dt, double xi[3], double f[3]) {
  const double vn = v[0] * n[0] + v[1] * n[1] + v[2] * n[2];
  const double fn = law.kn * delta - law.gn * vn;
  const double vt0 = v[0] - vn * n[0], vt1 = v[1] - vn * n[1], vt2 = v[2] - vn * n[2];
  if (law.mu <= 0 || law.kt <= 0) {
    xi[0] = xi[1] = xi[2] = 0;
    f[0] = fn * n[0];
    f[1] = fn * n[1];
    f[2] = fn * n[2];
    return fn;
  }
  const double xn = xi[0] * n[0] + xi[1] * n[1] + xi[2] * n[2];
  xi[0] += vt0 * dt - xn * n[0];
  xi[1] += vt1 * dt - xn * n[1];
  xi[2] += vt2 * dt - xn * n[2];
  const double spring2 = law.kt * law.kt * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
  const double limit = law.mu * std::fabs(fn);
  double ft0, ft1, ft2;
  if (spring2 > limit * limit) {
    const double ratio = limit / std::sqrt(spring2);
    xi[0] *= ratio;
    xi[1] *= ratio;
    xi[2] *= ratio;
    ft0 = -law.kt * xi[0];
    ft1 = -law.kt * xi[1];
    ft2 = -law.kt * xi[2];
  } else {
    ft0 = -law.kt * xi[0] - law.gt * vt0;
    ft1 = -law.kt * xi[1] - law.gt * vt1;
    ft2 = -law.kt * xi[2] - law.gt * vt2;
  }
  f[0] = fn * n[0] + ft0;
  f[1] = fn * n[1] + ft1;
  f[2] = fn * n[2] + ft2;
  return fn;
}

// The same law for a friction law (mu > 0, k_t > 0) on scalar arguments, with the sliding test as
// selects rather than a branch, for loops over many contacts that the compiler vectorises. The
// results are bit-identical to contact_force() with the same arguments (the same operations in the
// same order; the other branch's values are computed and discarded). Returns F_n (N).
inline double contact_force_select(const ContactLaw& law, double delta, double n0, double n1,
                                   double n2, double v0, double v1, double v2, double dt,
                                   double& x0, double& x1, double& x2, double& f0, double& f1,
                                   double& f2) {
  const double vn = v0 * n0 + v1 * n1 + v2 * n2;
  const double fn = law.kn * delta - law.gn * vn;
  const double vt0 = v0 - vn * n0, vt1 = v1 - vn * n1, vt2 = v2 - vn * n2;
  const double xn = x0 * n0 + x1 * n1 + x2 * n2;
  const double y0 = x0 + (vt0 * dt - xn * n0);
  const double y1 = x1 + (vt1 * dt - xn * n1);
  const double y2 = x2 + (vt2 * dt - xn * n2);
  const double spring2 = law.kt * law.kt * (y0 * y0 + y1 * y1 + y2 * y2);
  const double limit = law.mu * std::fabs(fn);
  const bool slide = spring2 > limit * limit;
  const double ratio = limit / std::sqrt(slide ? spring2 : 1.0);  // used only when sliding
  const double z0 = slide ? y0 * ratio : y0, z1 = slide ? y1 * ratio : y1,
               z2 = slide ? y2 * ratio : y2;
  const double ft0 = slide ? -law.kt * z0 : -law.kt * z0 - law.gt * vt0;
  const double ft1 = slide ? -law.kt * z1 : -law.kt * z1 - law.gt * vt1;
  const double ft2 = slide ? -law.kt * z2 : -law.kt * z2 - law.gt * vt2;
  x0 = z0;
  x1 = z1;
  x2 = z2;
  f0 = fn * n0 + ft0;
  f1 = fn * n1 + ft1;
  f2 = fn * n2 + ft2;
  return fn;
}

}  // namespace screwflow::dem
