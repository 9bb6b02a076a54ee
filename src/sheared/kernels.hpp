#pragma once
// Pointwise laws of the sheared-flow model (include/screwflow/sheared/sheared.hpp), templated on
// the scalar so that one code gives the residual (double) and its exact Jacobian (Dual).
// Everything is scaled: lengths by r_b, velocities by omega r_b, stresses by the mean barrel
// normal stress, rates by omega.

#include <array>
#include <cmath>
#include <vector>

#include "screwflow/core/slip_limit_curve.hpp"

namespace screwflow::sheared::detail {

// Forward-mode dual number with N partial derivatives.
template <int N>
struct Dual {
  double v = 0.0;
  std::array<double, N> d{};
  Dual() = default;
  Dual(double x) : v(x) {}  // NOLINT: a constant promotes implicitly, as in arithmetic
};

template <int N>
Dual<N> operator+(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v + b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] + b.d[i];
  return r;
}
template <int N>
Dual<N> operator-(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v - b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] - b.d[i];
  return r;
}
template <int N>
Dual<N> operator-(const Dual<N>& a) {
  Dual<N> r(-a.v);
  for (int i = 0; i < N; ++i) r.d[i] = -a.d[i];
  return r;
}
template <int N>
Dual<N> operator*(const Dual<N>& a, const Dual<N>& b) {
  Dual<N> r(a.v * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a.d[i] * b.v + a.v * b.d[i];
  return r;
}
template <int N>
Dual<N> operator*(double a, const Dual<N>& b) {
  Dual<N> r(a * b.v);
  for (int i = 0; i < N; ++i) r.d[i] = a * b.d[i];
  return r;
}
template <int N>
Dual<N> operator*(const Dual<N>& b, double a) {
  return a * b;
}
template <int N>
Dual<N> operator+(const Dual<N>& a, double b) {
  Dual<N> r = a;
  r.v += b;
  return r;
}
template <int N>
Dual<N> operator+(double b, const Dual<N>& a) {
  return a + b;
}
template <int N>
Dual<N> operator-(const Dual<N>& a, double b) {
  return a + (-b);
}
template <int N>
Dual<N> operator-(double b, const Dual<N>& a) {
  return (-a) + b;
}
template <int N>
Dual<N> operator/(const Dual<N>& a, const Dual<N>& b) {
  const double inv = 1.0 / b.v;
  Dual<N> r(a.v * inv);
  for (int i = 0; i < N; ++i) r.d[i] = (a.d[i] - r.v * b.d[i]) * inv;
  return r;
}
template <int N>
Dual<N> operator/(const Dual<N>& a, double b) {
  return a * (1.0 / b);
}
template <int N>
Dual<N> operator/(double a, const Dual<N>& b) {
  return Dual<N>(a) / b;
}
template <int N>
Dual<N> sqrt(const Dual<N>& a) {
  const double s = std::sqrt(a.v);
  Dual<N> r(s);
  const double k = 0.5 / s;
  for (int i = 0; i < N; ++i) r.d[i] = k * a.d[i];
  return r;
}
inline double value(double x) {
  return x;
}
template <int N>
double value(const Dual<N>& x) {
  return x.v;
}

// The local unknowns at a point: q = (u_r, W, u_n, their d/dr, their d/dzeta, P, g, dg/dr,
// dg/dzeta), u_t = rho W, g the granular fluidity of the nonlocal law (zero and unused when local).
constexpr int kQ = 13;
constexpr int kG = 10;  // index of g in q; q[kG + 1] = dg/dr, q[kG + 2] = dg/dzeta
using Q = Dual<kQ>;

// Rheology and regularisation constants, scaled.
struct Law {
  bool newtonian = false;
  double eta = 1.0;       // newtonian viscosity
  double mu_s = 0.38;     // bulk friction, quasi-static
  double mu_2 = 0.38;     // at large I
  double i0 = 0.3;        // I_0
  double i_scale = 0.0;   // I = i_scale |gdot| / sqrt(P): omega d_p sqrt(rho_p / P_scale)
  double eps = 1e-3;      // rate regularisation
  double delta = 1e-3;    // slip regularisation
  double p_floor = 1e-3;  // positive part of P for the yield stress: (P + sqrt(P^2 + f^2)) / 2
  // Wall-layer law (WallSpec::lateral): the width of the rounded kinks of f(K), in K, and of the
  // smooth minimum with the contact friction, in friction.
  double wall_ratio_width = 0.05;
  double wall_min_width = 0.01;
  double dp = 0.0;  // d_p / r_b, for the strain-rate variable E of the wall-layer law
  // Nonlocal granular fluidity (Kamrin and Koval 2012) in its quasi-static limit: tau = P gdot / g,
  // g = g_loc(mu) + xi^2 lap g, xi^2 = A^2 d^2 / |mu - mu_s|, mu = |gdot| / g, with the local part
  // g_loc = k_loc (mu - mu_s)_+ / mu_s a stiff penalty (k_loc -> infinity: mu -> mu_s where the local
  // law flows; docs/sheared.md section 3 shows that the limit needs neither P in Pa nor b).
  bool nonlocal = false;
  double a2 = 0.0;     // (A d_p / r_b)^2
  double k_loc = 1e3;  // local-fluidity penalty, units of omega
  double dmu = 1e-2;   // |mu - mu_s| -> sqrt((mu - mu_s)^2 + dmu^2) in 1 / xi^2
};

// The smooth positive part sp(x) = (x + sqrt(x^2 + w^2)) / 2 of width w: C-infinity, sp(0) = w / 2,
// within w^2 / (4 |x|) of max(x, 0) away from 0.
template <class T>
T soft_plus(const T& x, double w) {
  using std::sqrt;
  return 0.5 * (x + sqrt(x * x + w * w));
}

// A wall layer's slip limit against a stress ratio, f(K): the piecewise-linear curve through
// (k_i, f_i), k strictly increasing, held at f_0 below k_0 and at f_last above k_last, with every
// kink rounded over a width w in K:
//   f(K) = f_0 + sum_i m_i [sp(K - k_i) - sp(K - k_{i+1})],  m_i = (f_{i+1} - f_i) / (k_{i+1} - k_i),
// each bracket a smooth ramp from 0 to k_{i+1} - k_i (monotone in K). At a kink the rounding
// changes f by (m_i - m_{i-1}) w / 2; a point a distance d from every kink is within
// sum |m| w^2 / (4 d) of the table's linear interpolation. One point: the constant f_0.
// (k_i, f_i) = (c.ratio[i], c.slip_limit[i]), a valid curve (SlipLimitCurve::check()).
template <class T>
T curve_value(const SlipLimitCurve& c, const T& kk, double w) {
  const std::vector<double>& k = c.ratio;
  const std::vector<double>& f = c.slip_limit;
  T out = T(f.front());
  for (std::size_t i = 0; i + 1 < k.size(); ++i) {
    const double m = (f[i + 1] - f[i]) / (k[i + 1] - k[i]);
    out = out + m * (soft_plus(kk - k[i], w) - soft_plus(kk - k[i + 1], w));
  }
  return out;
}

// The smooth minimum of a constant a and b, a - sp(a - b) = (a + b - sqrt((a - b)^2 + w^2)) / 2:
// C-infinity, below min(a, b) by w / 2 at a = b and by w^2 / (4 |a - b|) away from it.
template <class T>
T smooth_min(double a, const T& b, double w) {
  return a - soft_plus(a - b, w);
}

// Helix quantities at radius r (lead h): rho = sqrt(r^2 + h^2), cos a = r / rho, sin a = h / rho.
struct Helix {
  double r, h, rho, c, s, dc, ds;  // dc = d(cos a)/dr = h^2/rho^3, ds = d(sin a)/dr = -h r/rho^3
  Helix(double r_, double h_) : r(r_), h(h_) {
    rho = std::sqrt(r * r + h * h);
    c = r / rho;
    s = h / rho;
    dc = h * h / (rho * rho * rho);
    ds = -h * r / (rho * rho * rho);
  }
};

// Cylindrical velocity components (v_r, v_theta, v_z) in the screw frame from the helical ones.
template <class T>
std::array<T, 3> cylindrical(const T* q, const Helix& x) {
  return {q[0], x.r * q[1] - x.s * q[2], -x.h * q[1] - x.c * q[2]};
}

// Velocity gradient L_ij = d v_i / d x_j (physical cylindrical components, i, j = r, theta, z)
// of a helically symmetric field, from q[0..8]. With d/dtheta = -h d/dzeta, d/dz = -d/dzeta:
//   L_rr = dv_r/dr,       L_rt = -(h/r) dv_r/dzeta - v_t/r,   L_rz = -dv_r/dzeta,
//   L_tr = dv_t/dr,       L_tt = -(h/r) dv_t/dzeta + v_r/r,   L_tz = -dv_t/dzeta,
//   L_zr = dv_z/dr,       L_zt = -(h/r) dv_z/dzeta,           L_zz = -dv_z/dzeta,
// v_t = r W - sin(a) u_n, v_z = -h W - cos(a) u_n.
template <class T>
void velocity_gradient(const T* q, const Helix& x, T L[3][3]) {
  const T& ur = q[0];
  const T& w = q[1];
  const T& un = q[2];
  const T& ur_r = q[3];
  const T& w_r = q[4];
  const T& un_r = q[5];
  const T& ur_z = q[6];
  const T& w_z = q[7];
  const T& un_z = q[8];
  const double r = x.r, h = x.h, hr = x.h / x.r;
  const T vt = r * w - x.s * un;
  const T vt_r = w + r * w_r - x.ds * un - x.s * un_r;
  const T vt_z = r * w_z - x.s * un_z;
  const T vz_r = -h * w_r - x.dc * un - x.c * un_r;
  const T vz_z = -h * w_z - x.c * un_z;
  L[0][0] = ur_r;
  L[0][1] = -hr * ur_z - vt / r;
  L[0][2] = -ur_z;
  L[1][0] = vt_r;
  L[1][1] = -hr * vt_z + ur / r;
  L[1][2] = -vt_z;
  L[2][0] = vz_r;
  L[2][1] = -hr * vz_z;
  L[2][2] = -vz_z;
}

// The regularised fluidity sqrt(g^2 + g_0^2), g_0 = eps / mu_s.
template <class T>
T fluidity_norm(const T* q, const Law& law) {
  using std::sqrt;
  const double g0 = law.eps / law.mu_s;
  return sqrt(q[kG] * q[kG] + g0 * g0);
}

// Deviatoric stress tau (symmetric) and the divergence, from q; gdot_out (if given) receives the
// strain-rate norm, regularised as sqrt(|gdot|^2 + eps^2) by the local law and as
// sqrt(|gdot|^2 + (1e-3 eps)^2) by the nonlocal one (where it gives the stress ratio
// mu = |tau| / P = |gdot| / g, which must fall below mu_s in a rigid zone).
template <class T>
void deviatoric_stress(const T* q, const Helix& x, const Law& law, T tau[3][3], T& div,
                       T* gdot_out = nullptr) {
  using std::sqrt;
  T L[3][3];
  velocity_gradient(q, x, L);
  div = L[0][0] + L[1][1] + L[2][2];
  T d[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d[i][j] = 0.5 * (L[i][j] + L[j][i]);
  const T third = div / 3.0;
  for (int i = 0; i < 3; ++i) d[i][i] = d[i][i] - third;
  T eta;
  if (law.newtonian) {
    eta = T(law.eta);
  } else {
    T dd = d[0][0] * d[0][0] + d[1][1] * d[1][1] + d[2][2] * d[2][2] +
           2.0 * (d[0][1] * d[0][1] + d[0][2] * d[0][2] + d[1][2] * d[1][2]);
    const T gdot = sqrt(2.0 * dd + law.eps * law.eps);  // regularised |gdot|
    if (gdot_out) *gdot_out = law.nonlocal ? sqrt(2.0 * dd + 1e-6 * law.eps * law.eps) : gdot;
    const T& p = q[9];
    const T ppos = 0.5 * (p + sqrt(p * p + law.p_floor * law.p_floor));
    if (law.nonlocal) {
      // tau = P gdot / g, g regularised to sqrt(g^2 + (eps / mu_s)^2): a rigid zone (g = 0) is
      // the local law's very viscous fluid of viscosity mu_s P / eps.
      eta = ppos / fluidity_norm(q, law);
    } else {
      T mu = T(law.mu_s);
      if (law.i_scale > 0.0 && law.mu_2 > law.mu_s) {
        const T inertial = law.i_scale * gdot / sqrt(ppos);
        mu = law.mu_s + (law.mu_2 - law.mu_s) * inertial / (inertial + law.i0);
      }
      eta = mu * ppos / gdot;
    }
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) tau[i][j] = 2.0 * eta * d[i][j];
}

// The pointwise source of the fluidity equation in weak form (times (A d)^2, so that its rows are
// of the order of the fluidity),
//   int [ S phi + (A d)^2 (dg/dr dphi/dr + (1 + h^2 / r^2) dg/dzeta dphi/dzeta) ] r dr dzeta = 0,
// S = (A d)^2 (g - g_loc(mu)) / xi^2 = sqrt((mu - mu_s)^2 + dmu^2) (g - k_loc (mu - mu_s)_+ / mu_s),
// mu = |gdot| / g (both regularised): the steady fluidity equation g = g_loc + xi^2 lap g of Kamrin
// and Koval (2012) divided by xi^2, lap the helically symmetric Laplacian
// d2/dr2 + (1/r) d/dr + (1 + h^2 / r^2) d2/dzeta2 (grad g = (g_r, -(h/r) g_zeta, -g_zeta)); zero
// flux through every wall (natural condition).
template <class T>
T fluidity_source(const T* q, const T& gdot, const Law& law) {
  using std::sqrt;
  const T g = fluidity_norm(q, law);
  const T mu = gdot / g;
  const T dm = mu - law.mu_s;
  const T weight = sqrt(dm * dm + law.dmu * law.dmu);
  // Smooth (mu - mu_s)_+ over 1 / k_loc in mu (one unit of fluidity), so that below yield the
  // spurious local fluidity k_loc dp^2 / (4 |mu - mu_s| mu_s), dp = 1 / k_loc, stays below 1e-2.
  const double dp = 1.0 / law.k_loc;
  const T excess = 0.5 * (dm + sqrt(dm * dm + dp * dp));
  // g_loc = k_loc (mu - mu_s)_+ / mu_s: Kamrin and Koval's 1 / mu taken at mu_s, which is the
  // same in the quasi-static limit (mu -> mu_s where g_loc > 0) and keeps a rigid zone (mu -> 0)
  // free of a spurious source.
  return weight * (q[kG] - law.k_loc * excess / law.mu_s);
}

}  // namespace screwflow::sheared::detail
