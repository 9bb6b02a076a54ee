#include "model/plug_nlp.hpp"

#include <cassert>
#include <cmath>

#include "model/pressure_mass.hpp"
#include "screwflow/pressure_field.hpp"

namespace screwflow::model {

namespace {

enum Moment { pb0, pb1, ps0, ps1, plw0, plw1, plw2, ptw0, ptw1, ptw2 };

constexpr double kInf = 2e19;  // Ipopt's "no bound"

struct Forms {
  MomentForm fz, exact, norm, pbar, ft, tr, tt, zbar, p_pbar_minus_zbar;
};

// The balances of ../shared/PHYSICS.md as moment forms (see balances.cpp for the same in closed
// form; a test checks the two against each other).
Forms make_forms(const Geometry& g, const Friction& f) {
  const double rb = g.barrel_radius_m, rs = g.shaft_radius_m, h = g.lead_m(), p = g.pitch_m;
  const double mub = f.barrel, mus = f.shaft, muw = f.flight;
  const double Ss = std::hypot(rs, h);
  const double sin_as = Ss > 0 ? h / Ss : 1.0, cos_as = Ss > 0 ? rs / Ss : 0.0;
  Forms F;
  F.fz.s[pb0] = -mub * rb;
  F.fz.a[ps0] = -mus * rs * sin_as;
  F.fz.a[plw1] = -1;
  F.fz.a[ptw1] = 1;
  F.fz.a[plw0] = -muw * h;
  F.fz.a[ptw0] = -muw * h;
  // (Tz) - h (Fz) = mu_s r_s S_s Ps0 + mu_w int (r^2 + h^2)(P_lw + P_tw) dr
  //                 - mu_b r_b^2 Pb0 (cos(phi) - (h / r_b) sin(phi))
  F.exact.c[pb0] = -mub * rb * rb;
  F.exact.s[pb0] = mub * rb * h;
  F.exact.a[ps0] = mus * rs * Ss;
  F.exact.a[plw2] = F.exact.a[ptw2] = muw;
  F.exact.a[plw0] = F.exact.a[ptw0] = muw * h * h;
  F.norm.a[pb0] = 1;
  F.pbar.a[pb0] = rb;
  F.pbar.a[ps0] = -rs;
  F.ft.c[pb0] = -mub * rb;
  F.ft.a[ps0] = mus * rs * cos_as;
  F.ft.a[ptw0] = h;
  F.ft.a[plw0] = -h;
  F.ft.a[plw1] = F.ft.a[ptw1] = muw;
  F.tr.c[pb1] = -mub * rb;
  F.tr.a[ps1] = mus * rs * cos_as;
  F.tr.a[ptw0] = p * p / (2 * kPi);
  F.tr.a[ptw1] = muw * p;
  F.tt.a[pb1] = rb;
  F.tt.a[ps1] = -rs;
  F.tt.s[pb0] = mub * rb * rb;
  F.tt.a[ps0] = mus * rs * rs * sin_as;
  F.tt.a[plw2] = 1;
  F.tt.a[ptw2] = -1;
  F.tt.a[plw1] = F.tt.a[ptw1] = muw * h;
  // Corrected (Ft): S^r_00 = -Ft_printed; corrected (Tt): Zbar = Tt_printed - h S^r_00.
  F.zbar = F.tt;
  F.zbar += F.ft * h;
  F.p_pbar_minus_zbar = F.pbar * p;
  F.p_pbar_minus_zbar += F.zbar * -1.0;
  return F;
}

}  // namespace

MomentForm& MomentForm::operator+=(const MomentForm& o) {
  for (int m = 0; m < 10; ++m) {
    a[m] += o.a[m];
    s[m] += o.s[m];
    c[m] += o.c[m];
  }
  return *this;
}

MomentForm MomentForm::operator*(double k) const {
  MomentForm r;
  for (int m = 0; m < 10; ++m) {
    r.a[m] = k * a[m];
    r.s[m] = k * s[m];
    r.c[m] = k * c[m];
  }
  return r;
}

PlugNlp::PlugNlp(const Geometry& g, const Friction& f, int nodes, PlugObjective objective,
                 const PressureProfiles& prior, double phi_start, double ls_weight)
    : rb_si_(g.barrel_radius_m), nodes_(nodes), objective_(objective), ls_weight_(ls_weight) {
  assert(nodes >= 2);
  g_ = g;
  g_.barrel_radius_m = 1.0;
  g_.shaft_radius_m = g.shaft_radius_m / rb_si_;
  g_.pitch_m = g.pitch_m / rb_si_;
  if (objective_ == PlugObjective::least_squares) ls_weight_ = 1.0;
  const int N = nodes;
  n = 1 + 4 * N;
  const Forms F = make_forms(g_, f);
  if (objective_ == PlugObjective::paper) {
    cons_ = {F.fz, F.exact, F.norm, F.pbar};
    residual_ = {F.ft, F.tr, F.tt};
  } else {
    cons_ = {F.fz, F.exact, F.norm, F.pbar, F.zbar, F.p_pbar_minus_zbar};
  }
  m = static_cast<int>(cons_.size());
  g_lower.assign(m, 0.0);
  g_upper.assign(m, 0.0);
  g_lower[2] = g_upper[2] = g_.pitch_m;  // Pb0 = p: mean barrel pressure 1
  for (int k = 3; k < m; ++k) g_upper[k] = kInf;

  x_lower.assign(n, 0.0);
  x_upper.assign(n, kInf);
  x_upper[0] = 0.5 * kPi - g_.barrel_helix_angle_rad();

  // Moment weights on the prior's grids, scaled.
  assert(static_cast<int>(prior.zeta_m.size()) == N && static_cast<int>(prior.r_m.size()) == N);
  zeta_si_ = prior.zeta_m;
  r_si_ = prior.r_m;
  std::vector<double> z(zeta_si_), r(r_si_);
  for (double& v : z) v /= rb_si_;
  for (double& v : r) v /= rb_si_;
  const auto z0 = hat_moment_weights(z, 0), z1 = hat_moment_weights(z, 1);
  const auto r0 = hat_moment_weights(r, 0), r1 = hat_moment_weights(r, 1),
             r2 = hat_moment_weights(r, 2);
  const double h = g_.lead_m();
  const auto Mz = hat_mass_matrix(z, [](double) { return 1.0; });
  const auto Mr = hat_mass_matrix(r, [h](double rr) { return std::hypot(rr, h); });
  var_.assign(n, {});
  prior_.assign(n, 0.0);
  mass_diag_.assign(n, 0.0);
  mass_off_.assign(n, 0.0);
  const std::vector<double>* pri[4] = {&prior.barrel, &prior.shaft, &prior.leading,
                                       &prior.trailing};
  for (int b = 0; b < 4; ++b) {
    assert(static_cast<int>(pri[b]->size()) == N);
    const auto& M = b < 2 ? Mz : Mr;
    const double scale = b == 0 ? 1.0 : (b == 1 ? g_.shaft_radius_m : 1.0);
    for (int i = 0; i < N; ++i) {
      const int j = 1 + b * N + i;
      VarMoments& v = var_[j];
      if (b < 2) {
        v.count = 2;
        v.moment = {b == 0 ? pb0 : ps0, b == 0 ? pb1 : ps1, 0};
        v.weight = {z0[i], z1[i], 0};
      } else {
        v.count = 3;
        v.moment = {b == 2 ? plw0 : ptw0, b == 2 ? plw1 : ptw1, b == 2 ? plw2 : ptw2};
        v.weight = {r0[i], r1[i], r2[i]};
      }
      prior_[j] = (*pri[b])[i];
      mass_diag_[j] = scale * M.diag[i];
      if (i + 1 < N) mass_off_[j] = scale * M.off[i];
    }
  }

  x_start.assign(n, 0.0);
  x_start[0] = std::min(std::max(phi_start, 0.0), x_upper[0]);
  for (int j = 1; j < n; ++j) x_start[j] = std::max(prior_[j], 0.0);

  // Jacobian: dense rows.
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < n; ++j) jacobian.add(k, j);
  // Hessian, lower triangle.
  h_diag_.assign(n, -1);
  h_off_.assign(n, -1);
  if (objective_ == PlugObjective::paper) {
    // The squared residuals make the Hessian dense (rank 3 plus the prior term): exact up to
    // N = 101 nodes (405 variables, 82 k entries), limited-memory beyond.
    exact_hessian = n <= 405;
    if (exact_hessian)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) hessian.add(i, j);
  } else {
    for (int j = 0; j < n; ++j) hessian.add(j, 0);  // (0, 0) and the phi-pressure couplings
    if (ls_weight_ > 0) {
      for (int j = 1; j < n; ++j) {
        h_diag_[j] = static_cast<int>(hessian.size());
        hessian.add(j, j);
        if ((j - 1) % N != N - 1) {
          h_off_[j] = static_cast<int>(hessian.size());
          hessian.add(j + 1, j);
        }
      }
    }
  }
}

std::array<double, 10> PlugNlp::moments(const double* x) const {
  std::array<double, 10> M{};
  for (int j = 1; j < n; ++j) {
    const VarMoments& v = var_[j];
    for (int q = 0; q < v.count; ++q) M[v.moment[q]] += v.weight[q] * x[j];
  }
  return M;
}

double PlugNlp::form_value(const MomentForm& f, double phi, const std::array<double, 10>& M) const {
  const double sn = std::sin(phi), cs = std::cos(phi);
  double s = 0;
  for (int q = 0; q < 10; ++q) s += (f.a[q] + f.s[q] * sn + f.c[q] * cs) * M[q];
  return s;
}

double PlugNlp::form_dp(const MomentForm& f, double sn, double cs, int j) const {
  const VarMoments& v = var_[j];
  double s = 0;
  for (int q = 0; q < v.count; ++q) {
    const int mm = v.moment[q];
    s += (f.a[mm] + f.s[mm] * sn + f.c[mm] * cs) * v.weight[q];
  }
  return s;
}

double PlugNlp::form_dphi(const MomentForm& f, double sn, double cs,
                          const std::array<double, 10>& M) const {
  double s = 0;
  for (int q = 0; q < 10; ++q) s += (f.s[q] * cs - f.c[q] * sn) * M[q];
  return s;
}

double PlugNlp::form_dphi2(const MomentForm& f, double sn, double cs,
                           const std::array<double, 10>& M) const {
  double s = 0;
  for (int q = 0; q < 10; ++q) s += (-f.s[q] * sn - f.c[q] * cs) * M[q];
  return s;
}

double PlugNlp::form_dphi_dp(const MomentForm& f, double sn, double cs, int j) const {
  const VarMoments& v = var_[j];
  double s = 0;
  for (int q = 0; q < v.count; ++q) {
    const int mm = v.moment[q];
    s += (f.s[mm] * cs - f.c[mm] * sn) * v.weight[q];
  }
  return s;
}

double PlugNlp::ls_value(const double* x) const {
  double s = 0;
  for (int j = 1; j < n; ++j) {
    const double d = x[j] - prior_[j];
    s += mass_diag_[j] * d * d;
    if (mass_off_[j] != 0) s += 2 * mass_off_[j] * d * (x[j + 1] - prior_[j + 1]);
  }
  return s;
}

double PlugNlp::objective(const double* x) const {
  double f = ls_weight_ > 0 ? ls_weight_ * ls_value(x) : 0.0;
  switch (objective_) {
    case PlugObjective::least_squares:
      break;
    case PlugObjective::max_phi:
      f -= x[0];
      break;
    case PlugObjective::min_phi:
      f += x[0];
      break;
    case PlugObjective::paper: {
      const auto M = moments(x);
      for (const auto& r : residual_) {
        const double v = form_value(r, x[0], M);
        f += v * v;
      }
      break;
    }
  }
  return f;
}

void PlugNlp::gradient(const double* x, double* grad) const {
  for (int j = 0; j < n; ++j) grad[j] = 0;
  if (ls_weight_ > 0) {
    for (int j = 1; j < n; ++j) {
      const double d = x[j] - prior_[j];
      grad[j] += 2 * ls_weight_ * mass_diag_[j] * d;
      if (mass_off_[j] != 0) {
        grad[j] += 2 * ls_weight_ * mass_off_[j] * (x[j + 1] - prior_[j + 1]);
        grad[j + 1] += 2 * ls_weight_ * mass_off_[j] * d;
      }
    }
  }
  if (objective_ == PlugObjective::max_phi) grad[0] -= 1;
  if (objective_ == PlugObjective::min_phi) grad[0] += 1;
  if (objective_ == PlugObjective::paper) {
    const auto M = moments(x);
    const double sn = std::sin(x[0]), cs = std::cos(x[0]);
    for (const auto& r : residual_) {
      const double v = form_value(r, x[0], M);
      grad[0] += 2 * v * form_dphi(r, sn, cs, M);
      for (int j = 1; j < n; ++j) grad[j] += 2 * v * form_dp(r, sn, cs, j);
    }
  }
}

void PlugNlp::constraints(const double* x, double* g) const {
  const auto M = moments(x);
  for (int k = 0; k < m; ++k) g[k] = form_value(cons_[k], x[0], M);
}

void PlugNlp::jacobian_values(const double* x, double* values) const {
  const auto M = moments(x);
  const double sn = std::sin(x[0]), cs = std::cos(x[0]);
  std::size_t e = 0;
  for (int k = 0; k < m; ++k) {
    values[e++] = form_dphi(cons_[k], sn, cs, M);
    for (int j = 1; j < n; ++j) values[e++] = form_dp(cons_[k], sn, cs, j);
  }
}

void PlugNlp::hessian_values(const double* x, double sigma, const double* lambda,
                             double* values) const {
  const std::size_t nnz = hessian.size();
  for (std::size_t e = 0; e < nnz; ++e) values[e] = 0;
  const auto M = moments(x);
  const double sn = std::sin(x[0]), cs = std::cos(x[0]);
  const bool dense = objective_ == PlugObjective::paper;
  auto at = [&](int i, int j) -> double& {  // i >= j
    if (dense) return values[static_cast<std::size_t>(i) * (i + 1) / 2 + j];
    if (j == 0) return values[i];
    return i == j ? values[h_diag_[j]] : values[h_off_[j]];
  };
  // Constraint curvature: only phi-phi and phi-pressure (the forms are linear in P).
  for (int k = 0; k < m; ++k) {
    if (lambda[k] == 0) continue;
    at(0, 0) += lambda[k] * form_dphi2(cons_[k], sn, cs, M);
    for (int j = 1; j < n; ++j) at(j, 0) += lambda[k] * form_dphi_dp(cons_[k], sn, cs, j);
  }
  if (sigma == 0) return;
  if (ls_weight_ > 0) {
    for (int j = 1; j < n; ++j) {
      at(j, j) += sigma * 2 * ls_weight_ * mass_diag_[j];
      if (mass_off_[j] != 0) at(j + 1, j) += sigma * 2 * ls_weight_ * mass_off_[j];
    }
  }
  if (objective_ == PlugObjective::paper) {
    // f = sum r^2: H = 2 sum (grad r grad r^T + r Hess r).
    std::vector<double> gr(static_cast<std::size_t>(n));
    for (const auto& r : residual_) {
      const double v = form_value(r, x[0], M);
      gr[0] = form_dphi(r, sn, cs, M);
      for (int j = 1; j < n; ++j) gr[j] = form_dp(r, sn, cs, j);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) at(i, j) += sigma * 2 * gr[i] * gr[j];
      at(0, 0) += sigma * 2 * v * form_dphi2(r, sn, cs, M);
      for (int j = 1; j < n; ++j) at(j, 0) += sigma * 2 * v * form_dphi_dp(r, sn, cs, j);
    }
  }
}

PressureProfiles PlugNlp::profiles(const std::vector<double>& x) const {
  const int N = nodes_;
  PressureProfiles p;
  p.zeta_m = zeta_si_;
  p.r_m = r_si_;
  for (auto* v : {&p.barrel, &p.shaft, &p.leading, &p.trailing}) v->assign(N, 0.0);
  std::vector<double>* out[4] = {&p.barrel, &p.shaft, &p.leading, &p.trailing};
  for (int b = 0; b < 4; ++b)
    for (int i = 0; i < N; ++i) (*out[b])[i] = x[1 + b * N + i];
  return p;
}

}  // namespace screwflow::model
