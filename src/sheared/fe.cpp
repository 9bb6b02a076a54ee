#include "fe.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

namespace screwflow::sheared::detail {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;
// Three-point Gauss-Legendre rule on [-1, 1] (exact for degree 5).
constexpr std::array<double, 3> kGx{-0.77459666924148337704, 0.0, 0.77459666924148337704};
constexpr std::array<double, 3> kGw{5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
// Local dofs: 9 velocity nodes x (3 components, + the fluidity when nonlocal) + 4 pressure nodes;
// component c of node l is local dof nc l + c, pressure node m is 9 nc + m.
constexpr int kLocal = 40;

// Quadratic Lagrange basis on [-1, 1] with nodes -1, 0, 1, and its derivative.
void q2_1d(double x, double n[3], double dn[3]) {
  n[0] = 0.5 * x * (x - 1.0);
  n[1] = 1.0 - x * x;
  n[2] = 0.5 * x * (x + 1.0);
  dn[0] = x - 0.5;
  dn[1] = -2.0 * x;
  dn[2] = x + 0.5;
}

// Shape functions of element (er, ez) at reference (xi, eta): values and physical derivatives.
struct Shape {
  double r = 0.0;
  double n[9], nr[9], nz[9];  // Q2, local node a + 3 b (a along r, b along zeta)
  double m[4];                // Q1, local node A + 2 B
  double jr = 0.0, jz = 0.0;  // dr/dxi, dzeta/deta
};

Shape shape(const Mesh& mesh, int er, int ez, double xi, double eta) {
  Shape s;
  const double r0 = mesh.re[er], r1 = mesh.re[er + 1];
  const double z0 = mesh.ze[ez], z1 = mesh.ze[ez + 1];
  s.jr = 0.5 * (r1 - r0);
  s.jz = 0.5 * (z1 - z0);
  s.r = r0 + (xi + 1.0) * s.jr;
  double a[3], da[3], b[3], db[3];
  q2_1d(xi, a, da);
  q2_1d(eta, b, db);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      s.n[i + 3 * j] = a[i] * b[j];
      s.nr[i + 3 * j] = da[i] * b[j] / s.jr;
      s.nz[i + 3 * j] = a[i] * db[j] / s.jz;
    }
  const double ma[2] = {0.5 * (1.0 - xi), 0.5 * (1.0 + xi)};
  const double mb[2] = {0.5 * (1.0 - eta), 0.5 * (1.0 + eta)};
  for (int j = 0; j < 2; ++j)
    for (int i = 0; i < 2; ++i) s.m[i + 2 * j] = ma[i] * mb[j];
  return s;
}

// B: dq_k / dx_local (kQ x kLocal), dense; nc components per velocity node.
void b_matrix(const Shape& s, int nc, double b[kQ][kLocal]) {
  for (int k = 0; k < kQ; ++k)
    for (int c = 0; c < kLocal; ++c) b[k][c] = 0.0;
  for (int l = 0; l < 9; ++l) {
    for (int c = 0; c < 3; ++c) {
      b[c][nc * l + c] = s.n[l];
      b[3 + c][nc * l + c] = s.nr[l];
      b[6 + c][nc * l + c] = s.nz[l];
    }
    if (nc == 4) {
      b[kG][nc * l + 3] = s.n[l];
      b[kG + 1][nc * l + 3] = s.nr[l];
      b[kG + 2][nc * l + 3] = s.nz[l];
    }
  }
  for (int m = 0; m < 4; ++m) b[9][9 * nc + m] = s.m[m];
}

// Local dof -> global dof of element (er, ez).
std::array<int, kLocal> local_dofs(const Problem& p, int er, int ez) {
  std::array<int, kLocal> d{};
  const int nc = p.components();
  for (int bj = 0; bj < 3; ++bj)
    for (int ai = 0; ai < 3; ++ai)
      for (int c = 0; c < nc; ++c)
        d[nc * (ai + 3 * bj) + c] = p.velocity_dof(2 * er + ai, 2 * ez + bj, c);
  for (int bj = 0; bj < 2; ++bj)
    for (int ai = 0; ai < 2; ++ai) d[9 * nc + ai + 2 * bj] = p.pressure_dof(er + ai, ez + bj);
  return d;
}

// Seeded local unknowns: the first N of q carry derivatives (N = 10 for the local law, whose
// laws never read the fluidity entries; kQ with the fluidity field; 0 for the residual alone).
template <int N>
void seed(const double qv[kQ], Dual<N> q[kQ]) {
  for (int k = 0; k < kQ; ++k) {
    q[k] = Dual<N>(qv[k]);
    if constexpr (N > 0)
      if (k < N) q[k].d[k] = 1.0;
  }
}

double smooth_positive(double p, double f) {
  return 0.5 * (p + std::sqrt(p * p + f * f));
}
template <int N>
Dual<N> smooth_positive(const Dual<N>& p, double f) {
  return 0.5 * (p + sqrt(p * p + f * f));
}

// Outward unit normal (cylindrical components) of the material at a wall.
std::array<double, 3> outward_normal(Side side, const Helix& x) {
  switch (side) {
    case Side::barrel:
      return {1.0, 0.0, 0.0};
    case Side::shaft:
      return {-1.0, 0.0, 0.0};
    case Side::leading:  // -n_h: the leading flight lies at smaller zeta (larger z)
      return {0.0, x.s, x.c};
    case Side::trailing:  // +n_h
      return {0.0, -x.s, -x.c};
  }
  return {0.0, 0.0, 0.0};
}

// Wall friction at a wall point: the force density F = mu_w P_n s_hat (the residual's wall term is
// +int F . w dA), P_n = P - n.tau.n (positive part), s_hat = s / sqrt(|s|^2 + delta^2), s the slip
// velocity of the material against the wall (barrel: moving at -1 e_theta in the screw frame).
// mu_w is the wall's friction, or with the wall-layer law (wall.lateral not empty)
//   mu_w = smooth_min(friction, f(K)),  K = sigma_ss / sigma_nn = (P - s_hat.tau.s_hat) / P_n+,
// the lateral stress ratio of the compressive stress sigma = P I - tau along the slip direction
// (s_hat regularised, so that at rest, s_hat -> 0, sigma_ss -> P). K_perp is the same along
// p = n x s_hat (reported only). With wall.rate instead: mu_w = smooth_min(friction, f(E)),
//   E = (s_hat.D.s_hat) d_p / sqrt(|s|^2 + delta^2) = (s.D.s) d_p / (|s|^2 + delta^2)^(3/2),
// the in-plane strain rate along the slip (D the symmetric part of L, compression negative) over
// the slip speed, regularised like s_hat (E -> 0 at rest).
template <class T>
struct Friction {
  T pn;                  // normal stress (not clipped)
  std::array<T, 3> f;    // F, cylindrical
  std::array<T, 3> dir;  // s_hat
  T mu;                  // mu_w
  T k, k_perp;           // K and K_perp (0 in the Jacobian path without a layer law)
  T e;                   // E (0 in the Jacobian path without the rate law, or without d_p)
};

template <class T>
Friction<T> wall_friction(const T* q, const Helix& x, const Law& law, Side side, double mu,
                          const SlipLimitCurve* lateral = nullptr,
                          const SlipLimitCurve* rate = nullptr) {
  using std::sqrt;
  T tau[3][3], div;
  deviatoric_stress(q, x, law, tau, div);
  const auto n = outward_normal(side, x);
  T tnn = T(0.0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) tnn = tnn + n[i] * n[j] * tau[i][j];
  Friction<T> out;
  out.pn = q[9] - tnn;
  auto v = cylindrical(q, x);
  if (side == Side::barrel) v[1] = v[1] + 1.0;
  const T norm = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + law.delta * law.delta);
  for (int i = 0; i < 3; ++i) out.dir[i] = v[i] / norm;
  const T pn_pos = smooth_positive(out.pn, law.p_floor);
  out.mu = T(mu);
  out.k = T(0.0);
  out.k_perp = T(0.0);
  out.e = T(0.0);
  const bool rate_on = rate && !rate->empty() && mu > 0.0;
  if ((rate_on || std::is_same<T, double>::value) && law.dp > 0.0) {
    T L[3][3];
    velocity_gradient(q, x, L);
    T dss = T(0.0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) dss = dss + out.dir[i] * out.dir[j] * L[i][j];
    out.e = law.dp * dss / norm;
    if (rate_on)
      out.mu = smooth_min(mu, curve_value(*rate, out.e, law.wall_ratio_width), law.wall_min_width);
  }
  const bool law_on = lateral && !lateral->empty() && mu > 0.0;
  if (law_on || std::is_same<T, double>::value) {
    // p = n x s_hat (cylindrical components are right-handed: e_r x e_theta = e_z).
    const std::array<T, 3> pv = {n[1] * out.dir[2] - n[2] * out.dir[1],
                                 n[2] * out.dir[0] - n[0] * out.dir[2],
                                 n[0] * out.dir[1] - n[1] * out.dir[0]};
    T tss = T(0.0), tpp = T(0.0);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        tss = tss + out.dir[i] * out.dir[j] * tau[i][j];
        tpp = tpp + pv[i] * pv[j] * tau[i][j];
      }
    out.k = (q[9] - tss) / pn_pos;
    out.k_perp = (q[9] - tpp) / pn_pos;
    if (law_on)
      out.mu =
          smooth_min(mu, curve_value(*lateral, out.k, law.wall_ratio_width), law.wall_min_width);
  }
  const T load = out.mu * pn_pos;
  for (int i = 0; i < 3; ++i) out.f[i] = load * out.dir[i];
  return out;
}

}  // namespace

double Mesh::node_r(int i) const {
  const int e = std::min(i / 2, nr - 1);
  const int a = i - 2 * e;
  return re[e] + 0.5 * a * (re[e + 1] - re[e]);
}

double Mesh::node_z(int j) const {
  const int e = std::min(j / 2, nz - 1);
  const int b = j - 2 * e;
  return ze[e] + 0.5 * b * (ze[e + 1] - ze[e]);
}

std::vector<double> graded_edges(double a, double b, int n, double grading) {
  const double beta = (grading - 1.0) / (grading + 1.0);
  std::vector<double> e(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    e[k] = a + (b - a) * (s - beta * std::sin(kTwoPi * s) / kTwoPi);
  }
  e[0] = a;
  e[n] = b;
  return e;
}

Problem::Problem(Mesh mesh, double lead, const WallSpec walls[4], double lz, bool fluidity)
    : mesh_(std::move(mesh)), h_(lead), lz_(lz), nc_(fluidity ? 4 : 3) {
  for (int k = 0; k < 4; ++k) walls_[k] = walls[k];
  nv_ = mesh_.vr() * mesh_.vz();
  np_ = mesh_.pr() * mesh_.pz();
  n_ = nc_ * nv_ + np_;
  nl_ = 9 * nc_ + 4;
  vdof_.resize(nv_);
  pdof_.resize(np_);
  is_p_.assign(n_, 0);
  is_g_.assign(n_, 0);
  int next = 0;
  for (int j = 0; j < mesh_.vz(); ++j)
    for (int i = 0; i < mesh_.vr(); ++i) {
      vdof_[j * mesh_.vr() + i] = next;
      if (nc_ == 4) is_g_[next + 3] = 1;
      next += nc_;
      if (i % 2 == 0 && j % 2 == 0) {
        pdof_[(j / 2) * mesh_.pr() + i / 2] = next;
        is_p_[next++] = 1;
      }
    }
  fixed_.assign(n_, 0);
  fixed_value_.assign(n_, 0.0);
  auto fix = [&](int dof, double value) {
    fixed_[dof] = 1;
    fixed_value_[dof] = value;
  };
  const int nr = mesh_.vr(), nz = mesh_.vz();
  // No-slip walls first, then no penetration (which wins at the corners).
  for (int j = 0; j < nz; ++j) {
    if (walls_[static_cast<int>(Side::shaft)].no_slip) {
      fix(velocity_dof(0, j, 1), 0.0);
      fix(velocity_dof(0, j, 2), 0.0);
    }
    if (walls_[static_cast<int>(Side::barrel)].no_slip) {
      // v = -e_theta: u_t = -cos a, u_n = sin a, W = u_t / rho.
      const Helix x(mesh_.node_r(nr - 1), h_);
      fix(velocity_dof(nr - 1, j, 1), -x.c / x.rho);
      fix(velocity_dof(nr - 1, j, 2), x.s);
    }
  }
  for (int i = 0; i < nr; ++i) {
    for (int j : {0, nz - 1}) {
      const Side side = j == 0 ? Side::leading : Side::trailing;
      if (walls_[static_cast<int>(side)].no_slip) {
        fix(velocity_dof(i, j, 0), 0.0);
        fix(velocity_dof(i, j, 1), 0.0);
      }
    }
  }
  for (int j = 0; j < nz; ++j) {
    fix(velocity_dof(0, j, 0), 0.0);
    fix(velocity_dof(nr - 1, j, 0), 0.0);
  }
  for (int i = 0; i < nr; ++i) {
    fix(velocity_dof(i, 0, 2), 0.0);
    fix(velocity_dof(i, nz - 1, 2), 0.0);
  }
  build_pattern();
}

void Problem::build_pattern() {
  // The entries assemble_with writes: every element's free rows (not fixed, not the
  // normalisation row) against all its local dofs, a fixed dof's unit diagonal, and the
  // normalisation row against every dof of the barrel's elements.
  const int nl = nl_;
  std::vector<Eigen::Triplet<double>> trip;
  std::vector<char> barrel_dof(n_, 0);
  for (int ez = 0; ez < mesh_.nz; ++ez)
    for (int er = 0; er < mesh_.nr; ++er) {
      const auto dofs = local_dofs(*this, er, ez);
      for (int rr = 0; rr < nl; ++rr) {
        if (!assembled_row(dofs[rr])) continue;
        for (int c = 0; c < nl; ++c) trip.emplace_back(dofs[rr], dofs[c], 1.0);
      }
      if (er == mesh_.nr - 1)
        for (int c = 0; c < nl; ++c) barrel_dof[dofs[c]] = 1;
    }
  for (int k = 0; k < n_; ++k) {
    if (fixed_[k]) trip.emplace_back(k, k, 1.0);
    if (barrel_dof[k]) trip.emplace_back(normalisation_row(), k, 1.0);
  }
  pattern_.resize(n_, n_);
  pattern_.setFromTriplets(trip.begin(), trip.end());
  pattern_.makeCompressed();
  auto slot = [&](int row, int col) {
    const int* begin = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col];
    const int* end = pattern_.innerIndexPtr() + pattern_.outerIndexPtr()[col + 1];
    return static_cast<int>(std::lower_bound(begin, end, row) - pattern_.innerIndexPtr());
  };
  slot_.assign(static_cast<std::size_t>(mesh_.nr) * mesh_.nz * nl * nl, -1);
  for (int ez = 0; ez < mesh_.nz; ++ez)
    for (int er = 0; er < mesh_.nr; ++er) {
      const auto dofs = local_dofs(*this, er, ez);
      int* out = &slot_[static_cast<std::size_t>(ez * mesh_.nr + er) * nl * nl];
      for (int rr = 0; rr < nl; ++rr) {
        if (!assembled_row(dofs[rr])) continue;
        for (int c = 0; c < nl; ++c) out[rr * nl + c] = slot(dofs[rr], dofs[c]);
      }
    }
  diagonal_slot_.assign(n_, -1);
  norm_slot_.assign(n_, -1);
  for (int k = 0; k < n_; ++k) {
    if (fixed_[k]) diagonal_slot_[k] = slot(k, k);
    if (barrel_dof[k]) norm_slot_[k] = slot(normalisation_row(), k);
  }
  std::fill(pattern_.valuePtr(), pattern_.valuePtr() + pattern_.nonZeros(), 0.0);
}

void Problem::apply_dirichlet(std::vector<double>& x) const {
  for (int k = 0; k < n_; ++k)
    if (fixed_[k]) x[k] = fixed_value_[k];
}

void Problem::evaluate(const std::vector<double>& x, int er, int ez, double xi, double eta,
                       double q[kQ], double& r) const {
  const Shape s = shape(mesh_, er, ez, xi, eta);
  const auto dofs = local_dofs(*this, er, ez);
  double b[kQ][kLocal];
  b_matrix(s, nc_, b);
  for (int k = 0; k < kQ; ++k) {
    q[k] = 0.0;
    for (int c = 0; c < nl_; ++c) q[k] += b[k][c] * x[dofs[c]];
  }
  r = s.r;
}

void Problem::assemble(const std::vector<double>& x, const Law& law, std::vector<double>& f,
                       Eigen::SparseMatrix<double>* jac) const {
  // Dual numbers over the local unknowns that the problem has: 10 without the fluidity field;
  // none for the residual alone (the same arithmetic on the values).
  if (!jac)
    assemble_with<0>(x, law, f, nullptr);
  else if (nc_ == 4)
    assemble_with<kQ>(x, law, f, jac);
  else
    assemble_with<kG>(x, law, f, jac);
}

template <int N>
void Problem::assemble_with(const std::vector<double>& x, const Law& law, std::vector<double>& f,
                            Eigen::SparseMatrix<double>* jac) const {
  using QN = Dual<N>;
  f.assign(n_, 0.0);
  const int nl = nl_, nc = nc_;
  double* values = nullptr;  // the Jacobian's entries, in pattern_'s order
  if (jac) {
    if (jac->rows() != n_ || jac->cols() != n_ || jac->nonZeros() != pattern_.nonZeros() ||
        !jac->isCompressed())
      *jac = pattern_;
    values = jac->valuePtr();
    std::fill(values, values + jac->nonZeros(), 0.0);
  }
  double g = -1.0;

  for (int ez = 0; ez < mesh_.nz; ++ez)
    for (int er = 0; er < mesh_.nr; ++er) {
      const auto dofs = local_dofs(*this, er, ez);
      double xl[kLocal];
      for (int c = 0; c < nl; ++c) xl[c] = x[dofs[c]];
      double rl[kLocal] = {};
      double kl[kLocal][kLocal] = {};

      // A pointwise output y(q) as its value and its derivative by the local dofs (dy/dq B);
      // add() accumulates coef * y into a local row, with the Jacobian.
      double b[kQ][kLocal];
      struct Out {
        double v;
        double d[kLocal];
      };
      // dy/dx_c = sum_k dy/dq_k B[k][c] over the entries of B that can be nonzero (the other
      // products are exact zeros): the value, d/dr and d/dzeta of the column's velocity component
      // (or fluidity) at its node, the Q1 value at a pressure node.
      auto chain = [&](const QN& y, Out& o) {
        o.v = y.v;
        if constexpr (N > 0) {
          if (!jac) return;
          for (int l = 0; l < 9; ++l) {
            for (int c = 0; c < 3; ++c) {
              const int col = nc * l + c;
              o.d[col] =
                  y.d[c] * b[c][col] + y.d[3 + c] * b[3 + c][col] + y.d[6 + c] * b[6 + c][col];
            }
            if constexpr (N > kG) {
              const int col = nc * l + 3;
              if (nc == 4)
                o.d[col] = y.d[kG] * b[kG][col] + y.d[kG + 1] * b[kG + 1][col] +
                           y.d[kG + 2] * b[kG + 2][col];
            }
          }
          for (int m = 0; m < 4; ++m) o.d[9 * nc + m] = y.d[9] * b[9][9 * nc + m];
        }
      };
      auto add = [&](int row, double coef, const Out& y) {
        rl[row] += coef * y.v;
        if constexpr (N > 0) {
          if (!jac) return;
          for (int c = 0; c < nl; ++c) kl[row][c] += coef * y.d[c];
        }
      };

      for (int gj = 0; gj < 3; ++gj)
        for (int gi = 0; gi < 3; ++gi) {
          const Shape s = shape(mesh_, er, ez, kGx[gi], kGx[gj]);
          b_matrix(s, nc, b);
          double qv[kQ] = {};
          for (int k = 0; k < kQ; ++k)
            for (int c = 0; c < nl; ++c) qv[k] += b[k][c] * xl[c];
          QN q[kQ];
          seed(qv, q);
          const Helix hx(s.r, h_);
          QN tau[3][3], div, gdot;
          deviatoric_stress(q, hx, law, tau, div, &gdot);
          // sigma : L(e_k) for the nine test kinematics e_k (L is linear in them).
          QN fk[9];
          for (int k = 0; k < 9; ++k) {
            double e[9] = {};
            e[k] = 1.0;
            double lk[3][3];
            velocity_gradient(e, hx, lk);
            QN acc = -(q[9] * (lk[0][0] + lk[1][1] + lk[2][2]));
            for (int i = 0; i < 3; ++i)
              for (int j = 0; j < 3; ++j)
                if (lk[i][j] != 0.0) acc = acc + lk[i][j] * tau[i][j];
            fk[k] = acc;
          }
          Out fo[9], dv;
          for (int k = 0; k < 9; ++k) chain(fk[k], fo[k]);
          chain(div, dv);
          const double wv = kGw[gi] * kGw[gj] * s.jr * s.jz * s.r;  // r dr dzeta
          for (int l = 0; l < 9; ++l)
            for (int c = 0; c < 3; ++c) {
              const int row = nc * l + c;
              add(row, wv * s.n[l], fo[c]);
              add(row, wv * s.nr[l], fo[3 + c]);
              add(row, wv * s.nz[l], fo[6 + c]);
            }
          for (int m = 0; m < 4; ++m) {
            add(9 * nc + m, -wv * s.m[m], dv);
          }
          if (nc == 4) {
            // The fluidity equation (kernels.hpp, fluidity_source): S phi + (A d)^2 grad g . grad
            // phi, grad g . grad phi = g_r phi_r + (1 + h^2 / r^2) g_zeta phi_zeta.
            const QN src = fluidity_source(q, gdot, law);
            const double kz = law.a2 * (1.0 + h_ * h_ / (s.r * s.r));
            Out so, gr, gz;
            chain(src, so);
            chain(law.a2 * q[kG + 1], gr);
            chain(kz * q[kG + 2], gz);
            for (int l = 0; l < 9; ++l) {
              const int row = nc * l + 3;
              add(row, wv * s.n[l], so);
              add(row, wv * s.nr[l], gr);
              add(row, wv * s.nz[l], gz);
            }
          }
        }

      // Wall edges: (side, fixed reference coordinate, whether it is xi).
      struct Edge {
        Side side;
        double at;
        bool on_xi;
      };
      Edge edges[4];
      int ne = 0;
      if (er == 0) edges[ne++] = {Side::shaft, -1.0, true};
      if (er == mesh_.nr - 1) edges[ne++] = {Side::barrel, 1.0, true};
      if (ez == 0) edges[ne++] = {Side::leading, -1.0, false};
      if (ez == mesh_.nz - 1) edges[ne++] = {Side::trailing, 1.0, false};
      for (int e = 0; e < ne; ++e) {
        const WallSpec& wall = walls_[static_cast<int>(edges[e].side)];
        const bool barrel = edges[e].side == Side::barrel;
        if ((wall.no_slip || wall.friction == 0.0) && !barrel) continue;
        for (int gk = 0; gk < 3; ++gk) {
          const double xi = edges[e].on_xi ? edges[e].at : kGx[gk];
          const double eta = edges[e].on_xi ? kGx[gk] : edges[e].at;
          const Shape s = shape(mesh_, er, ez, xi, eta);
          b_matrix(s, nc, b);
          double qv[kQ] = {};
          for (int k = 0; k < kQ; ++k)
            for (int c = 0; c < nl; ++c) qv[k] += b[k][c] * xl[c];
          QN q[kQ];
          seed(qv, q);
          const Helix hx(s.r, h_);
          // dA per unit dtheta: r dzeta on barrel and shaft, sqrt(r^2 + h^2) dr on the flights.
          const double da = edges[e].on_xi ? kGw[gk] * s.jz * s.r : kGw[gk] * s.jr * hx.rho;
          const auto fr =
              wall_friction(q, hx, law, edges[e].side, wall.friction, &wall.lateral, &wall.rate);
          if (barrel) {
            // g = (1 / L_zeta) int_barrel P_n dzeta - 1.
            const double wz = kGw[gk] * s.jz / lz_;
            g += wz * fr.pn.v;
            if (jac) {
              Out pn;
              chain(fr.pn, pn);
              for (int c = 0; c < nl; ++c) values[norm_slot_[dofs[c]]] += wz * pn.d[c];
            }
            if (wall.no_slip || wall.friction == 0.0) continue;
          }
          // F . w with w = (w_r, W, w_n): w_theta = r W - s w_n, w_z = -h W - c w_n.
          const QN coef[3] = {fr.f[0], hx.r * fr.f[1] - h_ * fr.f[2],
                              -hx.s * fr.f[1] - hx.c * fr.f[2]};
          Out co[3];
          for (int c = 0; c < 3; ++c) chain(coef[c], co[c]);
          for (int l = 0; l < 9; ++l) {
            if (s.n[l] == 0.0) continue;
            for (int c = 0; c < 3; ++c) add(nc * l + c, da * s.n[l], co[c]);
          }
        }
      }

      const int* slots = &slot_[static_cast<std::size_t>(ez * mesh_.nr + er) * nl * nl];
      for (int rr = 0; rr < nl; ++rr) {
        const int gr = dofs[rr];
        if (!assembled_row(gr)) continue;
        f[gr] += rl[rr];
        if (jac)
          for (int c = 0; c < nl; ++c) values[slots[rr * nl + c]] += kl[rr][c];
      }
    }

  for (int k = 0; k < n_; ++k)
    if (fixed_[k]) {
      f[k] = x[k] - fixed_value_[k];
      if (jac) values[diagonal_slot_[k]] = 1.0;
    }
  f[normalisation_row()] = g;
}

Problem::WallTerms Problem::wall_terms(const std::vector<double>& x, const Law& law) const {
  WallTerms t;
  for (int ez = 0; ez < mesh_.nz; ++ez)
    for (int er = 0; er < mesh_.nr; ++er) {
      struct Edge {
        Side side;
        double at;
        bool on_xi;
      };
      Edge edges[4];
      int ne = 0;
      if (er == 0) edges[ne++] = {Side::shaft, -1.0, true};
      if (er == mesh_.nr - 1) edges[ne++] = {Side::barrel, 1.0, true};
      if (ez == 0) edges[ne++] = {Side::leading, -1.0, false};
      if (ez == mesh_.nz - 1) edges[ne++] = {Side::trailing, 1.0, false};
      for (int e = 0; e < ne; ++e) {
        const WallSpec& wall = walls_[static_cast<int>(edges[e].side)];
        for (int gk = 0; gk < 3; ++gk) {
          const double xi = edges[e].on_xi ? edges[e].at : kGx[gk];
          const double eta = edges[e].on_xi ? kGx[gk] : edges[e].at;
          double q[kQ], r;
          evaluate(x, er, ez, xi, eta, q, r);
          const Helix hx(r, h_);
          const Shape s = shape(mesh_, er, ez, xi, eta);
          const double da = edges[e].on_xi ? kGw[gk] * s.jz * r : kGw[gk] * s.jr * hx.rho;
          const double mu = wall.no_slip ? 0.0 : wall.friction;
          const auto fr = wall_friction(q, hx, law, edges[e].side, mu, &wall.lateral, &wall.rate);
          const double pw = da * (fr.f[1] * r - h_ * fr.f[2]);
          const int side = static_cast<int>(edges[e].side);
          t.shear[side] +=
              da * std::sqrt(fr.f[0] * fr.f[0] + fr.f[1] * fr.f[1] + fr.f[2] * fr.f[2]);
          const double pn_pos = smooth_positive(fr.pn, law.p_floor);
          t.normal[side] += da * pn_pos;
          t.area[side] += da;
          t.k[side] += da * pn_pos * fr.k;
          t.k_perp[side] += da * pn_pos * fr.k_perp;
          t.e[side] += da * pn_pos * fr.e;
          t.axial[side] -= da * fr.f[2];  // fr.f = mu P_n s_hat, the traction is its opposite
          Result::WallPoint wp;
          wp.wall = side;
          wp.r_m = r;
          wp.zeta_m = mesh_.ze[ez] + 0.5 * (eta + 1.0) * (mesh_.ze[ez + 1] - mesh_.ze[ez]);
          wp.area_m2 = da;
          wp.normal_stress = fr.pn;
          wp.shear_stress = std::sqrt(fr.f[0] * fr.f[0] + fr.f[1] * fr.f[1] + fr.f[2] * fr.f[2]);
          wp.friction = fr.mu;
          wp.k = fr.k;
          wp.k_perp = fr.k_perp;
          wp.e = fr.e;
          wp.axial_friction = -fr.f[2];
          t.points.push_back(wp);
          if (edges[e].side == Side::barrel) {
            t.barrel_power += pw;
            t.torque += kGw[gk] * s.jz * fr.f[1];
            t.mean_barrel_pn += kGw[gk] * s.jz * fr.pn / lz_;
          } else {
            t.screw_power += pw;
          }
        }
      }
    }
  return t;
}

}  // namespace screwflow::sheared::detail
