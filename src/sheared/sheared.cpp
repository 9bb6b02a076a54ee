// The sheared-flow model: options check, continuation, Newton with a line search, results.

#include "screwflow/sheared/sheared.hpp"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>

#include "fe.hpp"

namespace screwflow::sheared {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged:
      return "converged";
    case Status::not_converged:
      return "not_converged";
    case Status::failed:
      return "failed";
  }
  return "?";
}

namespace {

std::string rule(const char* field, double value, const char* what) {
  std::ostringstream os;
  os << field << " = " << value << ": " << what;
  return os.str();
}

// Empty when the wall-layer curve is valid (SlipLimitCurve::check()), else its first broken rule
// ("name.ratio = value: rule").
std::string curve_rule(const std::string& name, const SlipLimitCurve& c) {
  const SlipLimitCheck bad = c.check();
  const std::size_t i = bad.index;
  switch (bad.broken) {
    case SlipLimitRule::none:
      return {};
    case SlipLimitRule::equal_lengths:
      return name + ": ratio and slip_limit must have the same length (" +
             std::to_string(c.ratio.size()) + " and " + std::to_string(c.slip_limit.size()) + ")";
    case SlipLimitRule::finite_ratio:
      return rule((name + ".ratio").c_str(), c.ratio[i], "finite");
    case SlipLimitRule::increasing_ratio:
      return rule((name + ".ratio").c_str(), c.ratio[i], "strictly increasing");
    case SlipLimitRule::valid_slip_limit:
      break;
  }
  return rule((name + ".slip_limit").c_str(), c.slip_limit[i], ">= 0 and finite");
}

double lead_of(const Options& o) {
  return o.lead_m >= 0.0 ? o.lead_m : o.geometry.pitch_m / (2.0 * kPi);
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

double norm2(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s);
}

// Continuation from a solved t = 1 down to t = 0: solve_at(t) is tried at t - dt; on success dt grows
// by 1.5 (up to max_step), on failure the state is restored and dt halved, and the march gives up
// (why = what, unless a cause is already known) below min_step or at max_steps solves in all.
template <class Solve>
bool march_down(std::vector<double>& state, double first_step, double max_step, double min_step,
                const int& steps, int max_steps, Solve solve_at, std::string& why,
                const char* what) {
  double at = 1.0, ds = first_step;
  std::vector<double> saved;
  while (at > 0.0) {
    if (steps >= max_steps) {
      why = "continuation step limit reached";
      return false;
    }
    const double next = std::max(0.0, at - ds);
    saved = state;
    if (solve_at(next)) {
      at = next;
      ds = std::min(ds * 1.5, max_step);
    } else {
      state = saved;
      ds *= 0.5;
      if (ds < min_step) {
        if (why.empty()) why = what;
        return false;
      }
    }
  }
  return true;
}

// One continuation stage: Newton with backtracking on ||F||_2 (Armijo, c = 1e-4, halving down to
// 2^-12). Converged when ||F||_inf <= tol, or when the step's max-norm is below 10 tol with
// ||F||_inf <= 1e3 tol (the residual then sits at round-off of the assembled rows). With a stall
// window W > 0 it gives up once ||F||_2 has fallen by less than 10 % over the last W iterations
// (for a solve that has another way to start).
// The message of a singular Newton system, which also decides the status (failed, not
// not_converged) and whether another start is worth trying.
constexpr const char* kSingularJacobian = "singular Jacobian";

struct NewtonOutcome {
  bool converged = false;
  bool singular = false;
  int iterations = 0;
  double residual = 0.0;
};

// The Newton step J dx = -F. The fixed dofs' rows are unit rows, so dx_K = -F_K there and the free
// dofs solve J_FF dx_F = -F_F - J_FK dx_K: sparse LU (COLAMD) of the free block, which fills a
// third less than the full matrix (the fixed dofs' columns stay coupled in it), then iterative
// refinement. The Jacobian's pattern is the same at every call (Problem::assemble).
class StepSolver {
 public:
  explicit StepSolver(const detail::Problem& p) : fixed_(p.fixed()), index_(p.size(), -1) {
    for (int k = 0; k < p.size(); ++k)
      if (!fixed_[k]) {
        index_[k] = static_cast<int>(free_.size());
        free_.push_back(k);
      }
  }

  // dx for jac and f; false when the free block is singular.
  bool solve(const Eigen::SparseMatrix<double>& jac, const std::vector<double>& f,
             Eigen::VectorXd& dx) {
    const Eigen::Index n = jac.rows(), m = static_cast<Eigen::Index>(free_.size());
    dx.setZero(n);
    bool fixed_step = false;
    for (Eigen::Index k = 0; k < n; ++k)
      if (fixed_[k] && f[k] != 0.0) {
        dx[k] = -f[k];
        fixed_step = true;
      }
    Eigen::VectorXd coupled;
    if (fixed_step) coupled = jac * dx;  // J_FK dx_K in the free rows
    Eigen::VectorXd rhs(m);
    for (Eigen::Index i = 0; i < m; ++i)
      rhs[i] = -f[free_[i]] - (fixed_step ? coupled[free_[i]] : 0.0);
    free_block(jac);
    if (!analysed_) {
      lu_.analyzePattern(block_);
      analysed_ = true;
    }
    lu_.factorize(block_);
    if (lu_.info() != Eigen::Success) return false;
    Eigen::VectorXd y = lu_.solve(rhs);
    if (lu_.info() != Eigen::Success || !y.allFinite()) return false;
    refine(rhs, y);
    for (Eigen::Index i = 0; i < m; ++i) dx[free_[i]] = y[i];
    return true;
  }

 private:
  // Iterative refinement with the same factors (Wilkinson): near a yield or slip transition the
  // Jacobian is ill-conditioned and one LU solve is accurate only to about cond(J) times the
  // round-off, which stalled Newton at residuals of 1e-7; each pass solves J c = rhs - J y for
  // the correction c and stops when it no longer shrinks.
  void refine(const Eigen::VectorXd& rhs, Eigen::VectorXd& y) {
    double last = std::numeric_limits<double>::infinity();
    for (int pass = 0; pass < 3; ++pass) {
      const Eigen::VectorXd r = rhs - block_ * y;
      const Eigen::VectorXd c = lu_.solve(r);
      if (!c.allFinite()) break;
      const double cn = c.lpNorm<Eigen::Infinity>();
      if (!(cn < last)) break;
      y += c;
      last = cn;
      if (cn <= 1e-14 * y.lpNorm<Eigen::Infinity>()) break;
    }
  }

  // J_FF into block_: its pattern and the source of each entry at the first call (or when the
  // pattern changes), the values at every call.
  void free_block(const Eigen::SparseMatrix<double>& jac) {
    if (jac.nonZeros() != pattern_nnz_) {
      source_.clear();
      std::vector<int> outer(1, 0), inner;
      for (int c : free_) {
        for (Eigen::SparseMatrix<double>::InnerIterator it(jac, c); it; ++it)
          if (index_[it.row()] >= 0) {
            inner.push_back(index_[it.row()]);
            source_.push_back(static_cast<int>(&it.value() - jac.valuePtr()));
          }
        outer.push_back(static_cast<int>(inner.size()));
      }
      const Eigen::Index m = static_cast<Eigen::Index>(free_.size());
      block_ = Eigen::SparseMatrix<double>(m, m);
      block_.resizeNonZeros(static_cast<Eigen::Index>(inner.size()));
      std::copy(outer.begin(), outer.end(), block_.outerIndexPtr());
      std::copy(inner.begin(), inner.end(), block_.innerIndexPtr());
      pattern_nnz_ = jac.nonZeros();
      analysed_ = false;
    }
    for (std::size_t k = 0; k < source_.size(); ++k)
      block_.valuePtr()[k] = jac.valuePtr()[source_[k]];
  }

  const std::vector<char>& fixed_;
  std::vector<int> index_;   // dof -> its free index (-1: fixed)
  std::vector<int> free_;    // free index -> dof
  std::vector<int> source_;  // block_'s entry k is jac's entry source_[k]
  Eigen::Index pattern_nnz_ = -1;
  Eigen::SparseMatrix<double> block_;
  Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu_;
  bool analysed_ = false;
};

class Newton {
 public:
  explicit Newton(const detail::Problem& p) : p_(p), step_(p) {}

  NewtonOutcome run(std::vector<double>& x, const detail::Law& law, int max_it, double tol,
                    int stall_window = 0) {
    NewtonOutcome out;
    std::vector<double> f, ft, xt(x.size());
    Eigen::SparseMatrix<double> jac;
    p_.assemble(x, law, f, &jac);
    double fn = norm2(f);
    std::vector<double> history;  // ||F||_2 before each iteration
    for (int it = 0; it < max_it; ++it) {
      history.push_back(fn);
      if (stall_window > 0 && it >= stall_window && fn > 0.9 * history[it - stall_window]) break;
      out.residual = max_abs(f);
      if (out.residual <= tol) {
        out.converged = true;
        return out;
      }
      Eigen::VectorXd dx;
      if (!step_.solve(jac, f, dx)) {
        out.singular = true;
        return out;
      }
      // Step limit (nonlinear laws only): no velocity moves by more than 0.5 omega r_b, no
      // pressure by more than half the largest pressure (or 0.5).
      double alpha = 1.0;
      if (!law.newtonian) {
        double dv = 0.0, dp = 0.0, pmax = 1.0, dg = 0.0, gmax = 1.0;
        for (int k = 0; k < p_.size(); ++k) {
          if (p_.is_pressure(k)) {
            dp = std::max(dp, std::abs(dx[k]));
            pmax = std::max(pmax, std::abs(x[k]));
          } else if (p_.is_fluidity(k)) {
            dg = std::max(dg, std::abs(dx[k]));
            gmax = std::max(gmax, std::abs(x[k]));
          } else {
            dv = std::max(dv, std::abs(dx[k]));
          }
        }
        // The fluidity (units of omega) as the pressure: by at most half its largest value.
        alpha = std::min({1.0, 0.5 / std::max(dv, 1e-300), 0.5 * pmax / std::max(dp, 1e-300),
                          0.5 * gmax / std::max(dg, 1e-300)});
      }
      double ftn = 0.0;
      for (int ls = 0; ls <= 12; ++ls) {
        for (std::size_t k = 0; k < x.size(); ++k) xt[k] = x[k] + alpha * dx[k];
        p_.assemble(xt, law, ft, nullptr);
        ftn = norm2(ft);
        if (std::isfinite(ftn) && ftn <= (1.0 - 1e-4 * alpha) * fn) break;
        alpha *= 0.5;
      }
      ++out.iterations;
      double step = alpha * dx.lpNorm<Eigen::Infinity>();
      if (!(std::isfinite(ftn) && ftn <= (1.0 - 1e-4 * alpha) * fn)) {
        // The Newton direction made no progress (a nearly singular Jacobian, where the bulk
        // yields at about the wall's friction): Levenberg-Marquardt steps
        // (J^T J + sigma diag(J^T J)) d = -J^T F, which descend on ||F||^2 for any sigma > 0.
        if (!marquardt(x, law, jac, f, fn, xt, ftn, step)) return out;
      }
      x.swap(xt);
      p_.assemble(x, law, f, &jac);
      fn = norm2(f);
      out.residual = max_abs(f);
      if (out.residual <= tol || (step <= 10.0 * tol && out.residual <= 1e3 * tol)) {
        out.converged = true;
        return out;
      }
    }
    out.residual = max_abs(f);
    return out;
  }

 private:
  bool marquardt(const std::vector<double>& x, const detail::Law& law,
                 const Eigen::SparseMatrix<double>& jac, const std::vector<double>& f, double fn,
                 std::vector<double>& xt, double& ftn, double& step) {
    Eigen::Map<const Eigen::VectorXd> fv(f.data(), static_cast<Eigen::Index>(f.size()));
    const Eigen::SparseMatrix<double> jt = jac.transpose();
    Eigen::SparseMatrix<double> jtj = jt * jac;
    const Eigen::VectorXd g = jt * fv;
    Eigen::VectorXd diag = jtj.diagonal();
    for (Eigen::Index k = 0; k < diag.size(); ++k) diag[k] = std::max(diag[k], 1e-12);
    std::vector<double> ft;
    for (int attempt = 0; attempt < 12; ++attempt) {
      Eigen::SparseMatrix<double> a = jtj;
      for (Eigen::Index k = 0; k < diag.size(); ++k) a.coeffRef(k, k) += sigma_ * diag[k];
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(a);
      if (ldlt.info() == Eigen::Success) {
        const Eigen::VectorXd d = ldlt.solve(-g);
        for (std::size_t k = 0; k < x.size(); ++k) xt[k] = x[k] + d[k];
        p_.assemble(xt, law, ft, nullptr);
        ftn = norm2(ft);
        if (std::isfinite(ftn) && ftn < fn) {
          sigma_ = std::max(sigma_ / 3.0, 1e-8);
          step = d.lpNorm<Eigen::Infinity>();
          return true;
        }
      }
      sigma_ *= 10.0;
    }
    return false;
  }

  const detail::Problem& p_;
  StepSolver step_;
  double sigma_ = 1e-3;
};

// The rigid plug of the frictionless closed form, in the screw frame: u_t = -cos^2(a_b) rho.
void initial_guess(const detail::Problem& p, std::vector<double>& x) {
  const auto& m = p.mesh();
  const double h = p.lead();
  const double cb2 = 1.0 / (1.0 + h * h);  // cos^2 of the barrel helix angle (r_b = 1)
  x.assign(p.size(), 0.0);
  for (int j = 0; j < m.vz(); ++j)
    for (int i = 0; i < m.vr(); ++i) x[p.velocity_dof(i, j, 1)] = -cb2;
  for (int j = 0; j < m.pz(); ++j)
    for (int i = 0; i < m.pr(); ++i) x[p.pressure_dof(i, j)] = 1.0;
  p.apply_dirichlet(x);
}

// Simpson weights of a Q2 line of nodes over edges e (integrates quadratics exactly).
std::vector<double> line_weights(const std::vector<double>& e) {
  const int n = static_cast<int>(e.size()) - 1;
  std::vector<double> w(2 * n + 1, 0.0);
  for (int k = 0; k < n; ++k) {
    const double d = e[k + 1] - e[k];
    w[2 * k] += d / 6.0;
    w[2 * k + 1] += 4.0 * d / 6.0;
    w[2 * k + 2] += d / 6.0;
  }
  return w;
}

void fill_results(const Options& o, const detail::Problem& p, const detail::Law& law,
                  const std::vector<double>& x, Result& res) {
  const auto& m = p.mesh();
  const double rb = o.geometry.barrel_radius_m, omega = o.speed_rad_s, h = p.lead();
  const double vscale = omega * rb;
  const int nr = m.vr(), nz = m.vz();
  res.nodes_r = nr;
  res.nodes_zeta = nz;
  const auto wr = line_weights(m.re), wz = line_weights(m.ze);

  // Nodal lab-frame velocities.
  auto cyl = [&](int i, int j) {
    double q[3] = {x[p.velocity_dof(i, j, 0)], x[p.velocity_dof(i, j, 1)],
                   x[p.velocity_dof(i, j, 2)]};
    const detail::Helix hx(m.node_r(i), h);
    auto v = detail::cylindrical(q, hx);
    v[1] += hx.r;  // + omega r e_theta: screw frame -> lab frame
    return v;
  };
  res.field_r_m.resize(nr * nz);
  res.field_zeta_m.resize(nr * nz);
  res.field_v_r_m_s.resize(nr * nz);
  res.field_v_theta_m_s.resize(nr * nz);
  res.field_v_z_m_s.resize(nr * nz);
  res.field_pressure.resize(nr * nz);
  res.r_m.assign(nr, 0.0);
  res.v_r_m_s.assign(nr, 0.0);
  res.v_theta_m_s.assign(nr, 0.0);
  res.v_z_m_s.assign(nr, 0.0);
  const double lz = p.lz();
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nr; ++i) {
      const auto v = cyl(i, j);
      const int k = j * nr + i;
      res.field_r_m[k] = m.node_r(i) * rb;
      res.field_zeta_m[k] = m.node_z(j) * rb;
      res.field_v_r_m_s[k] = v[0] * vscale;
      res.field_v_theta_m_s[k] = v[1] * vscale;
      res.field_v_z_m_s[k] = v[2] * vscale;
      // Q1 pressure at the node: interpolate in its element.
      const int er = std::min(i / 2, m.nr - 1), ez = std::min(j / 2, m.nz - 1);
      const double xi = (i - 2 * er) - 1.0, eta = (j - 2 * ez) - 1.0;
      double q[detail::kQ], r;
      p.evaluate(x, er, ez, xi, eta, q, r);
      res.field_pressure[k] = q[9];
      res.r_m[i] = m.node_r(i) * rb;
      res.v_r_m_s[i] += wz[j] * v[0] * vscale / lz;
      res.v_theta_m_s[i] += wz[j] * v[1] * vscale / lz;
      res.v_z_m_s[i] += wz[j] * v[2] * vscale / lz;
    }

  // Cross-section means by Gauss quadrature (weight r dr dzeta), and the barrel layer.
  const double gx[3] = {-0.77459666924148337704, 0.0, 0.77459666924148337704};
  const double gw[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  const double layer_r = 1.0 - o.barrel_layer_fraction * (1.0 - m.re.front());
  double area = 0.0, vz_int = 0.0, lay_vt = 0.0, lay_vz = 0.0, down = 0.0;
  double pbar = 0.0, zbar = 0.0, sr00 = 0.0, sr01_sz10 = 0.0;  // side face, sigma = -P I + tau
  for (int ez = 0; ez < m.nz; ++ez)
    for (int er = 0; er < m.nr; ++er) {
      const double r0 = m.re[er], r1 = m.re[er + 1];
      const double jz = 0.5 * (m.ze[ez + 1] - m.ze[ez]);
      for (int gj = 0; gj < 3; ++gj)
        for (int gi = 0; gi < 3; ++gi) {
          double q[detail::kQ], r;
          p.evaluate(x, er, ez, gx[gi], gx[gj], q, r);
          const detail::Helix hx(r, h);
          const auto v = detail::cylindrical(q, hx);
          const double w = gw[gi] * gw[gj] * 0.5 * (r1 - r0) * jz;
          area += w * r;
          vz_int += w * r * v[2];
          down += w * v[1];
          double tau[3][3], div;
          detail::deviatoric_stress(q, hx, law, tau, div);
          const double zeta = m.ze[ez] + (gx[gj] + 1.0) * jz;
          pbar += w * (q[9] - tau[1][1]);
          zbar += w * zeta * (q[9] - tau[1][1]);
          sr00 += w * tau[0][1];
          sr01_sz10 += w * (zeta * tau[0][1] + r * tau[2][1]);
        }
      // The part of the element inside the barrel layer.
      const double a = std::max(r0, layer_r);
      if (a < r1)
        for (int gj = 0; gj < 3; ++gj)
          for (int gi = 0; gi < 3; ++gi) {
            const double rr = a + 0.5 * (gx[gi] + 1.0) * (r1 - a);
            const double xi = 2.0 * (rr - r0) / (r1 - r0) - 1.0;
            double q[detail::kQ], r;
            p.evaluate(x, er, ez, xi, gx[gj], q, r);
            const detail::Helix hx(r, h);
            const auto v = detail::cylindrical(q, hx);
            const double w = gw[gi] * gw[gj] * 0.5 * (r1 - a) * jz * r;
            lay_vt += w * (v[1] + r);
            lay_vz += w * v[2];
          }
    }
  res.scaled_axial_velocity = vz_int / area;
  res.axial_velocity_m_s = res.scaled_axial_velocity * vscale;
  res.phi_b_layer_rad = std::atan2(lay_vz, lay_vt);
  res.side_resultants = {pbar * rb * rb, zbar * rb * rb * rb, sr00 * rb * rb,
                         sr01_sz10 * rb * rb * rb};
  {
    double vt = 0.0, vzb = 0.0;
    for (int j = 0; j < nz; ++j) {
      const auto v = cyl(nr - 1, j);
      vt += wz[j] * v[1];
      vzb += wz[j] * v[2];
    }
    res.phi_b_wall_rad = std::atan2(vzb, vt);
  }
  const double annulus = o.geometry.annulus_area_m2();
  res.bulk_discharge_m3_s = res.axial_velocity_m_s * annulus;
  res.solids_discharge_m3_s = o.solid_fraction * res.bulk_discharge_m3_s;
  res.mass_discharge_kg_s = o.particle_density_kg_m3 * res.solids_discharge_m3_s;

  const auto wt = p.wall_terms(x, law);
  // Drive torque on one pitch per unit mean barrel stress: 2 pi r_b^3 int mu P_n s_theta dzeta.
  res.torque_per_pressure_m3 = 2.0 * kPi * rb * rb * rb * wt.torque;
  res.power_per_pressure_m3_s = omega * res.torque_per_pressure_m3;
  res.barrel_power_term = wt.barrel_power;
  res.screw_power_term = wt.screw_power;
  auto mobilised = [&](detail::Side side) {
    const int k = static_cast<int>(side);
    return wt.normal[k] > 0 ? wt.shear[k] / wt.normal[k] : 0.0;
  };
  res.mobilised_barrel = mobilised(detail::Side::barrel);
  res.mobilised_shaft = mobilised(detail::Side::shaft);
  res.mobilised_leading = mobilised(detail::Side::leading);
  res.mobilised_trailing = mobilised(detail::Side::trailing);
  auto mean_pn = [&](detail::Side side) {
    const int k = static_cast<int>(side);
    return wt.area[k] > 0 ? wt.normal[k] / wt.area[k] : 0.0;
  };
  res.mean_pressure_barrel = mean_pn(detail::Side::barrel);
  res.mean_pressure_shaft = mean_pn(detail::Side::shaft);
  res.mean_pressure_leading = mean_pn(detail::Side::leading);
  res.mean_pressure_trailing = mean_pn(detail::Side::trailing);
  auto mean_k = [&](detail::Side side, const double* k) {
    const int i = static_cast<int>(side);
    return wt.normal[i] > 0 ? k[i] / wt.normal[i] : 0.0;
  };
  res.mean_k_barrel = mean_k(detail::Side::barrel, wt.k);
  res.mean_k_shaft = mean_k(detail::Side::shaft, wt.k);
  res.mean_k_leading = mean_k(detail::Side::leading, wt.k);
  res.mean_k_trailing = mean_k(detail::Side::trailing, wt.k);
  res.mean_k_perp_barrel = mean_k(detail::Side::barrel, wt.k_perp);
  res.mean_k_perp_shaft = mean_k(detail::Side::shaft, wt.k_perp);
  res.mean_k_perp_leading = mean_k(detail::Side::leading, wt.k_perp);
  res.mean_k_perp_trailing = mean_k(detail::Side::trailing, wt.k_perp);
  res.mean_e_barrel = mean_k(detail::Side::barrel, wt.e);
  res.mean_e_shaft = mean_k(detail::Side::shaft, wt.e);
  res.mean_e_leading = mean_k(detail::Side::leading, wt.e);
  res.mean_e_trailing = mean_k(detail::Side::trailing, wt.e);
  // The axial friction over the normal force: the same normal-force ratio.
  res.axial_friction_barrel = mean_k(detail::Side::barrel, wt.axial);
  res.axial_friction_shaft = mean_k(detail::Side::shaft, wt.axial);
  res.axial_friction_leading = mean_k(detail::Side::leading, wt.axial);
  res.axial_friction_trailing = mean_k(detail::Side::trailing, wt.axial);
  res.wall_points = wt.points;
  for (auto& w : res.wall_points) {
    w.r_m *= rb;
    w.zeta_m *= rb;
    w.area_m2 *= rb * rb;
  }

  // Net fluxes: r int u_r dzeta through each cylinder, int u_n rho dr through each helicoid.
  double worst = 0.0;
  for (int i = 0; i < nr; ++i) {
    double s = 0.0;
    for (int j = 0; j < nz; ++j) s += wz[j] * x[p.velocity_dof(i, j, 0)];
    worst = std::max(worst, std::abs(s * m.node_r(i)));
  }
  for (int j = 0; j < nz; ++j) {
    double s = 0.0;
    for (int i = 0; i < nr; ++i)
      s += wr[i] * x[p.velocity_dof(i, j, 2)] * detail::Helix(m.node_r(i), h).rho;
    worst = std::max(worst, std::abs(s));
  }
  res.mass_flux_imbalance = std::abs(down) > 0 ? worst / std::abs(down) : worst;
}

// The centrifugal barrel stress of the flow in x (Pa): P_b = nu rho_p int <v_theta^2>_zeta / r dr,
// v_theta the lab-frame azimuthal velocity, by the nodal (Simpson) rule in r and zeta.
double centrifugal_pressure(const Options& o, const detail::Problem& p,
                            const std::vector<double>& x) {
  const auto& m = p.mesh();
  const auto wr = line_weights(m.re), wz = line_weights(m.ze);
  double sum = 0.0;
  for (int i = 0; i < m.vr(); ++i) {
    const detail::Helix hx(m.node_r(i), p.lead());
    double mean = 0.0;
    for (int j = 0; j < m.vz(); ++j) {
      const double q[3] = {x[p.velocity_dof(i, j, 0)], x[p.velocity_dof(i, j, 1)],
                           x[p.velocity_dof(i, j, 2)]};
      const double vt = detail::cylindrical(q, hx)[1] + hx.r;  // screw frame -> lab frame
      mean += wz[j] * vt * vt / p.lz();
    }
    sum += wr[i] * mean / hx.r;
  }
  const double v = o.speed_rad_s * o.geometry.barrel_radius_m;
  return o.solid_fraction * o.particle_density_kg_m3 * v * v * sum;
}

}  // namespace

std::string validate(const Options& o) {
  const auto& g = o.geometry;
  if (!(g.barrel_radius_m > 0)) return rule("geometry.barrel_radius_m", g.barrel_radius_m, "> 0");
  if (!(g.shaft_radius_m > 0 && g.shaft_radius_m < g.barrel_radius_m))
    return rule("geometry.shaft_radius_m", g.shaft_radius_m, "in (0, barrel radius)");
  if (!(g.pitch_m > 0)) return rule("geometry.pitch_m", g.pitch_m, "> 0");
  if (!(o.speed_rad_s > 0)) return rule("speed_rad_s", o.speed_rad_s, "> 0");
  if (!(o.solid_fraction > 0 && o.solid_fraction <= 1))
    return rule("solid_fraction", o.solid_fraction, "in (0, 1]");
  for (const auto* w : {&o.barrel, &o.shaft, &o.flight})
    if (!(w->friction >= 0 && std::isfinite(w->friction)))
      return rule("wall friction", w->friction, ">= 0 and finite");
  {
    const char* names[6] = {"barrel.lateral",     "shaft.lateral",     "flight.lateral",
                            "barrel.strain_rate", "shaft.strain_rate", "flight.strain_rate"};
    const Wall* walls[3] = {&o.barrel, &o.shaft, &o.flight};
    for (int k = 0; k < 3; ++k)
      if (!walls[k]->lateral.empty() && !walls[k]->strain_rate.empty())
        return std::string(names[k]) + " and " + names[k + 3] + ": one wall-layer law per wall";
    for (int k = 0; k < 6; ++k) {
      const SlipLimitCurve& c = k < 3 ? walls[k]->lateral : walls[k - 3]->strain_rate;
      if (k >= 3 && !c.empty() && !(o.particle_diameter_m > 0))
        return rule("particle_diameter_m", o.particle_diameter_m,
                    "> 0 with a strain-rate wall-layer law (E = (s_hat.D.s_hat) d_p / |s|)");
      if (auto bad = curve_rule(names[k], c); !bad.empty()) return bad;
    }
  }
  if (!(o.wall_ratio_width > 0)) return rule("wall_ratio_width", o.wall_ratio_width, "> 0");
  if (!(o.wall_min_width > 0)) return rule("wall_min_width", o.wall_min_width, "> 0");
  if (o.barrel.law == WallLaw::coulomb && o.barrel.friction == 0.0)
    return rule("barrel.friction", 0.0, "> 0 (a frictionless barrel cannot drive the flow)");
  if (o.rheology == Rheology::mu_i) {
    if (!(o.mu_s > 0)) return rule("mu_s", o.mu_s, "> 0");
    if (!(o.mu_2 >= o.mu_s)) return rule("mu_2", o.mu_2, ">= mu_s");
    if (!(o.inertial_i0 > 0)) return rule("I_0", o.inertial_i0, "> 0");
    if (!(o.start_mu > 0)) return rule("start_mu", o.start_mu, "> 0");
  } else if (!(o.viscosity > 0)) {
    return rule("viscosity", o.viscosity, "> 0");
  }
  if (o.cells_r < 1) return rule("cells_r", o.cells_r, ">= 1");
  if (o.cells_zeta < 1) return rule("cells_zeta", o.cells_zeta, ">= 1");
  if (!(o.grading >= 1 && o.grading < 50)) return rule("grading", o.grading, "in [1, 50)");
  if (!(o.rate_regularisation > 0))
    return rule("rate_regularisation", o.rate_regularisation, "> 0");
  if (!(o.slip_regularisation > 0))
    return rule("slip_regularisation", o.slip_regularisation, "> 0");
  if (!(o.tolerance > 0)) return rule("tolerance", o.tolerance, "> 0");
  if (!(o.barrel_layer_fraction > 0 && o.barrel_layer_fraction <= 1))
    return rule("barrel_layer_fraction", o.barrel_layer_fraction, "in (0, 1]");
  if (o.particle_diameter_m < 0 || o.particle_density_kg_m3 < 0 || o.pressure_scale_pa < 0)
    return "particle_diameter_m, particle_density_kg_m3, pressure_scale_pa: >= 0";
  if (!(o.nonlocal_amplitude >= 0 && std::isfinite(o.nonlocal_amplitude)))
    return rule("nonlocal_amplitude", o.nonlocal_amplitude, ">= 0 and finite");
  if (o.nonlocal_amplitude > 0) {
    if (o.rheology != Rheology::mu_i)
      return "nonlocal_amplitude > 0: needs the mu(I) rheology, not the Newtonian test law";
    if (!(o.particle_diameter_m > 0))
      return rule("particle_diameter_m", o.particle_diameter_m,
                  "> 0 when nonlocal_amplitude > 0 (the cooperativity length is A d_p)");
    if (!(o.fluidity_penalty > 0)) return rule("fluidity_penalty", o.fluidity_penalty, "> 0");
  }
  return {};
}

namespace {

// The wall points of one wall (0 shaft, 1 barrel, 2 leading, 3 trailing) in order along it.
std::vector<const Result::WallPoint*> points_of(const Result& r, int wall) {
  std::vector<const Result::WallPoint*> v;
  for (const auto& w : r.wall_points)
    if (w.wall == wall) v.push_back(&w);
  std::stable_sort(v.begin(), v.end(), [wall](const auto* a, const auto* b) {
    return wall < 2 ? a->zeta_m < b->zeta_m : a->r_m < b->r_m;
  });
  return v;
}

}  // namespace

PressureMoments wall_moments(const Options& o, const Result& r) {
  const double h = lead_of(o);
  PressureMoments m;
  const auto along_zeta = [&](int wall, double radius, double& k0, double& k1) {
    for (const auto* w : points_of(r, wall)) {
      const double dz = w->area_m2 / radius;  // dA = r dzeta
      k0 += dz * w->normal_stress;
      k1 += dz * w->zeta_m * w->normal_stress;
    }
  };
  along_zeta(1, o.geometry.barrel_radius_m, m.pb0, m.pb1);
  along_zeta(0, o.geometry.shaft_radius_m, m.ps0, m.ps1);
  const auto along_r = [&](int wall, double& k0, double& k1, double& k2) {
    for (const auto* w : points_of(r, wall)) {
      const double dr = w->area_m2 / std::sqrt(w->r_m * w->r_m + h * h);  // dA = sqrt(r^2+h^2) dr
      k0 += dr * w->normal_stress;
      k1 += dr * w->r_m * w->normal_stress;
      k2 += dr * w->r_m * w->r_m * w->normal_stress;
    }
  };
  along_r(2, m.plw0, m.plw1, m.plw2);
  along_r(3, m.ptw0, m.ptw1, m.ptw2);
  m.pbar = r.side_resultants.pbar;
  return m;
}

PressureProfiles wall_profiles(const Result& r) {
  PressureProfiles p;
  for (const auto* w : points_of(r, 1)) {
    p.zeta_m.push_back(w->zeta_m);
    p.barrel.push_back(w->normal_stress);
  }
  for (const auto* w : points_of(r, 0)) p.shaft.push_back(w->normal_stress);
  for (const auto* w : points_of(r, 2)) {
    p.r_m.push_back(w->r_m);
    p.leading.push_back(w->normal_stress);
  }
  for (const auto* w : points_of(r, 3)) p.trailing.push_back(w->normal_stress);
  return p;
}

Result solve(const Options& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Result res;
  if (auto bad = validate(o); !bad.empty()) {
    res.status = Status::failed;
    res.message = "invalid options: " + bad;
    return res;
  }
  const double rb = o.geometry.barrel_radius_m;
  const double a = o.geometry.shaft_radius_m / rb, h = lead_of(o) / rb;
  const double lz = o.geometry.pitch_m / rb;

  detail::Mesh mesh;
  mesh.nr = o.cells_r;
  mesh.nz = o.cells_zeta;
  mesh.re = detail::graded_edges(a, 1.0, o.cells_r, o.grading);
  mesh.ze = detail::graded_edges(0.0, lz, o.cells_zeta, o.grading);
  auto spec = [](const Wall& w) {
    return detail::WallSpec{w.friction, w.law == WallLaw::no_slip, w.lateral, w.strain_rate};
  };
  const detail::WallSpec walls[4] = {spec(o.shaft), spec(o.barrel), spec(o.flight), spec(o.flight)};
  detail::Problem problem(mesh, h, walls, lz);

  detail::Law target;
  target.newtonian = o.rheology == Rheology::newtonian;
  target.eta = o.viscosity;
  target.mu_s = o.mu_s;
  target.mu_2 = o.mu_2;
  target.i0 = o.inertial_i0;
  if (o.particle_diameter_m > 0 && o.particle_density_kg_m3 > 0 && o.pressure_scale_pa > 0 &&
      !o.pressure_scale_from_flow && !(o.nonlocal_amplitude > 0))
    target.i_scale = o.speed_rad_s * o.particle_diameter_m *
                     std::sqrt(o.particle_density_kg_m3 / o.pressure_scale_pa);
  target.eps = o.rate_regularisation;
  target.delta = o.slip_regularisation;
  target.wall_ratio_width = o.wall_ratio_width;
  target.wall_min_width = o.wall_min_width;
  target.dp = o.particle_diameter_m / rb;

  std::vector<double> x;
  initial_guess(problem, x);
  Newton newton(problem);

  // Continuation: (1) the bulk asked for at eps = delta = 0.1, from the frictionless rigid plug;
  // if Newton fails there, from a strong bulk mu_0 = max(start_mu, mu_s) marched down to mu_s
  // (mu_2 scaled with it); (2) eps and delta together down to their targets. Both marches go in
  // the logarithm of the parameter; a step that fails is undone and halved, one that succeeds lets
  // the next grow by 1.5 (at most a factor 2 in the parameter).
  struct Stage {
    double mu_scale, eps, delta;
    double rate = 1.0;  // multiplies the inertial-number scale
  };
  const double strong_ratio = target.newtonian ? 1.0 : std::max(o.start_mu, o.mu_s) / o.mu_s;
  auto law_at = [&](const Stage& s) {
    detail::Law l = target;
    l.mu_s = target.mu_s * s.mu_scale;
    l.mu_2 = target.mu_2 * s.mu_scale;
    l.eps = s.eps;
    l.delta = s.delta;
    l.i_scale = target.i_scale * s.rate;
    return l;
  };
  const double tol = o.tolerance;
  int steps = 0;
  bool ok = true;
  std::string why;
  double last_residual = 0.0;
  auto run = [&](const Stage& s, int max_it, int stall_window = 0) {
    ++steps;
    auto out = newton.run(x, law_at(s), max_it, tol, stall_window);
    res.iterations += out.iterations;
    last_residual = out.residual;
    if (out.singular) why = kSingularJacobian;
    return out.converged;
  };
  // March s from 1 down to 0 with stage(s); stage(1) must have been solved (or be solvable).
  // Steps of at most a factor 2 in the continued quantity (span = its log range), down to 1e-3 of it.
  auto march = [&](double span, auto stage, const char* what) {
    return march_down(
        x, std::min(1.0, std::log(2.0) / span), std::log(2.0) / span, 1e-3 / span, steps,
        o.max_steps, [&](double t) { return run(stage(t), o.max_newton_iterations); }, why, what);
  };
  const double e0 = std::max(0.1, target.eps), d0 = std::max(0.1, target.delta);
  const double le = std::log(e0 / target.eps), ld = std::log(d0 / target.delta);
  const double span_e = std::max(le, ld);
  // The first solve starts from the frictionless plug, which can be far from the answer (a screw
  // with friction near sticking): it may take four times the iterations of a continuation step.
  // From the plug at the bulk asked for, every zero-gravity campaign case converges, in fewer
  // Newton iterations than from the strong bulk and its march down, to the same solution; the
  // strong bulk is the fallback (a strong bulk can stall on the way down where the barrel's drag
  // switches between slip and shear next to it, and cannot start where the flights self-lock near
  // the shaft, mu_w tan(alpha) >= 1: both seen at p/d 5). Where the fallback exists, a first
  // solve that stalls (less than 10 % off ||F|| in 20 iterations) gives way to it early: at p/d
  // 0.5 with screw friction 0.7 it crept for 160 iterations before the fallback converged.
  const bool fallback = strong_ratio > 1.0;
  ok = run({1.0, e0, d0}, 4 * o.max_newton_iterations, fallback ? 20 : 0);
  if (!ok && fallback && why != kSingularJacobian) {
    initial_guess(problem, x);
    why.clear();
    const double lm = std::log(strong_ratio);
    ok = run({strong_ratio, e0, d0}, 4 * o.max_newton_iterations) &&
         march(
             lm,
             [&](double t) {
               return Stage{std::exp(t * lm), e0, d0};
             },
             "continuation in the bulk friction stalled");
    // Last resort: the plain first solve again, without the stall window, which a slow but
    // converging first solve needs when the strong bulk cannot start or stalls on its way down.
    if (!ok && why != kSingularJacobian) {
      initial_guess(problem, x);
      why.clear();
      ok = run({1.0, e0, d0}, 4 * o.max_newton_iterations, 0);
    }
  }
  if (!ok && why.empty()) why = "Newton did not converge at the largest regularisation";
  // The nonlocal law starts from the local solution at the largest regularisation (smoother, and
  // closer to the nonlocal one than the local solution at the target regularisation).
  const bool nonlocal = !target.newtonian && o.nonlocal_amplitude > 0;
  if (ok && span_e > 0.0 && !nonlocal)
    ok = march(
        span_e,
        [&](double t) {
          return Stage{1.0, target.eps * std::exp(t * le), target.delta * std::exp(t * ld)};
        },
        "continuation in the regularisation stalled");
  // The nonlocal law (Options::nonlocal_amplitude): from the converged local solution, the
  // fluidity g = |gdot| / mu_s at every velocity node (the local law's fluidity where it flows),
  // then Newton on the coupled problem; if that fails, continuation in A from A / 8 (where the
  // penalty makes g close to the local fluidity) up to A.
  std::unique_ptr<detail::Problem> fluid;
  std::vector<double> xg;
  detail::Law nonlocal_law = law_at({1.0, target.eps, target.delta});
  if (nonlocal) {
    nonlocal_law.nonlocal = true;
    nonlocal_law.k_loc = o.fluidity_penalty;
    const double ad = o.nonlocal_amplitude * o.particle_diameter_m / rb;
    nonlocal_law.a2 = ad * ad;
  }
  if (ok && nonlocal) {
    fluid = std::make_unique<detail::Problem>(mesh, h, walls, lz, true);
    const auto& m = problem.mesh();
    xg.assign(fluid->size(), 0.0);
    detail::Law local = law_at({1.0, target.eps, target.delta});
    local.eps = e0;
    local.delta = d0;
    for (int j = 0; j < m.vz(); ++j)
      for (int i = 0; i < m.vr(); ++i) {
        for (int c = 0; c < 3; ++c)
          xg[fluid->velocity_dof(i, j, c)] = x[problem.velocity_dof(i, j, c)];
        const int er = std::min(i / 2, m.nr - 1), ez = std::min(j / 2, m.nz - 1);
        double q[detail::kQ], r;
        problem.evaluate(x, er, ez, (i - 2 * er) - 1.0, (j - 2 * ez) - 1.0, q, r);
        double tau[3][3], div, gdot;
        detail::deviatoric_stress(q, detail::Helix(r, h), local, tau, div, &gdot);
        const double rate = std::sqrt(std::max(0.0, gdot * gdot - local.eps * local.eps));
        xg[fluid->velocity_dof(i, j, 3)] = rate / o.mu_s;
      }
    for (int j = 0; j < m.pz(); ++j)
      for (int i = 0; i < m.pr(); ++i)
        xg[fluid->pressure_dof(i, j)] = x[problem.pressure_dof(i, j)];
    fluid->apply_dirichlet(xg);
    Newton fn(*fluid);
    const std::vector<double> start = xg;
    // One nonlocal Newton solve at amplitude a_scale A and regularisation (eps, delta).
    auto run_nl = [&](double a_scale, double eps, double delta, int max_it) {
      ++steps;
      detail::Law l = nonlocal_law;
      l.a2 *= a_scale * a_scale;
      l.eps = eps;
      l.delta = delta;
      auto out = fn.run(xg, l, max_it, tol);
      res.iterations += out.iterations;
      last_residual = out.residual;
      if (out.singular) why = kSingularJacobian;
      return out.converged;
    };
    // March t from 1 down to 0 with solve_at(t) on the nonlocal problem.
    auto march_nl = [&](auto solve_at, const char* what) {
      return march_down(xg, 0.25, 0.5, 1e-3, steps, o.max_steps, solve_at, why, what);
    };
    // At the largest regularisation (e0, d0) first, where the coupled problem is smooth; A from A / 8
    // if the full amplitude does not start; then eps and delta down to their targets.
    ok = run_nl(1.0, e0, d0, 4 * o.max_newton_iterations);
    if (!ok && why != kSingularJacobian) {
      why.clear();
      xg = start;
      const double span_a = std::log(8.0);
      ok = run_nl(1.0 / 8.0, e0, d0, 4 * o.max_newton_iterations) &&
           march_nl(
               [&](double t) {
                 return run_nl(std::exp(-t * span_a), e0, d0, o.max_newton_iterations);
               },
               "continuation in the nonlocal amplitude stalled");
    }
    if (ok && span_e > 0.0)
      ok = march_nl(
          [&](double t) {
            return run_nl(1.0, target.eps * std::exp(t * le), target.delta * std::exp(t * ld),
                          o.max_newton_iterations);
          },
          "continuation of the nonlocal law in the regularisation stalled");
    if (!ok && why.empty()) why = "Newton did not converge with the nonlocal law";
  }
  // The pressure scale from the centrifugal load of the flow (Options::pressure_scale_from_flow):
  // from the quasi-static solution, iterate P_b -> I -> flow -> P_b to a fixed point (0.1 %).
  const bool rate_dependent = !target.newtonian && !nonlocal && o.mu_2 > o.mu_s &&
                              o.particle_diameter_m > 0 && o.particle_density_kg_m3 > 0;
  if (ok && rate_dependent && o.pressure_scale_from_flow) {
    const double base = o.speed_rad_s * o.particle_diameter_m * std::sqrt(o.particle_density_kg_m3);
    double pc = centrifugal_pressure(o, problem, x);
    bool settled = false;
    for (int k = 0; k < 8 && ok && !settled; ++k) {
      if (!(pc > 0)) {
        why = "the centrifugal pressure scale is not positive";
        ok = false;
        break;
      }
      const double previous = target.i_scale;
      target.i_scale = base / std::sqrt(pc);
      std::vector<double> saved = x;
      if (!run({1.0, target.eps, target.delta}, o.max_newton_iterations)) {
        // Switch the rate dependence on gradually: I scaled by 2^-8 ... 1 (from the last scale).
        x = saved;
        why.clear();
        const double from = previous > 0 ? previous / target.i_scale : 1.0 / 256.0;
        const double span_i = std::log(1.0 / from);
        ok = span_i > 0 && march(
                               span_i,
                               [&](double t) {
                                 return Stage{1.0, target.eps, target.delta, std::exp(-t * span_i)};
                               },
                               "continuation in the inertial number stalled");
      }
      if (!ok) break;
      const double pn = centrifugal_pressure(o, problem, x);
      settled = std::abs(pn - pc) <= 1e-3 * pc;
      pc = pn;
    }
    if (ok && !settled) {
      ok = false;
      why = "the centrifugal pressure scale did not settle";
    }
    res.pressure_scale_pa = pc;
  } else if (rate_dependent && o.pressure_scale_pa > 0) {
    res.pressure_scale_pa = o.pressure_scale_pa;
  }
  res.continuation_steps = steps;
  res.residual = last_residual;
  if (fluid && !xg.empty())
    fill_results(o, *fluid, nonlocal_law, xg, res);
  else
    fill_results(o, problem, law_at({1.0, target.eps, target.delta}), x, res);
  std::ostringstream msg;
  if (ok) {
    res.status = Status::converged;
    msg << "converged in " << res.iterations << " Newton iterations over " << steps
        << " continuation steps, residual " << last_residual;
  } else {
    res.status = why == kSingularJacobian ? Status::failed : Status::not_converged;
    msg << why << " (after " << res.iterations << " Newton iterations, " << steps
        << " continuation steps, residual " << last_residual << ")";
  }
  res.message = msg.str();
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace screwflow::sheared
