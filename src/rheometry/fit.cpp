// Weighted least-squares fits of mu(I) and phi(I) (see rheometry.hpp), on Eigen.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "screwflow/rheometry/rheometry.hpp"

namespace screwflow::rheometry {

namespace {

// mu(I; mu_s, dmu, ln I_0) = mu_s + dmu / (1 + I_0 / I) and its gradient.
double mu_model(const Eigen::Vector3d& p, double i, Eigen::Vector3d* grad) {
  const double i0 = std::exp(p[2]);
  const double den = 1.0 + i0 / i;
  if (grad) {
    (*grad)[0] = 1.0;
    (*grad)[1] = 1.0 / den;
    (*grad)[2] = -p[1] / (den * den) * (i0 / i);
  }
  return p[0] + p[1] / den;
}

double chi2_of(const std::vector<Point>& pts, const Eigen::Vector3d& p) {
  double c = 0;
  for (const Point& q : pts) {
    const double r = (q.value - mu_model(p, q.inertial_number, nullptr)) / q.se;
    c += r * r;
  }
  return c;
}

bool usable(const std::vector<Point>& pts, Fit& f, std::size_t need) {
  for (const Point& q : pts)
    if (!(q.se > 0 && std::isfinite(q.value) && q.inertial_number > 0)) {
      f.message = "a point has no positive standard error or no finite value";
      return false;
    }
  if (pts.size() < need) {
    f.message = "not fitted: " + std::to_string(pts.size()) + " point(s) for " +
                std::to_string(need) + " parameters";
    return false;
  }
  return true;
}

}  // namespace

Fit fit_mu_of_i(const std::vector<Point>& pts) {
  Fit f;
  f.value.assign(3, 0.0);
  f.se.assign(3, 0.0);
  if (!usable(pts, f, 3)) return f;
  {
    std::vector<double> is;
    for (const Point& q : pts) is.push_back(q.inertial_number);
    std::sort(is.begin(), is.end());
    const auto distinct = std::unique(is.begin(), is.end()) - is.begin();
    if (distinct < kMinMuFitPoints) {
      f.message = "not fitted: " + std::to_string(distinct) +
                  " distinct inertial number(s); the mu(I) fit of mu_s, mu_2 and I_0 needs at "
                  "least " +
                  std::to_string(kMinMuFitPoints) +
                  " (three parameters and one degree of freedom): give more --points";
      return f;
    }
  }
  // Start: mu_s the smallest value, mu_2 - mu_s 0.3 above the largest, I_0 0.3 (Jop et al. 2006).
  double lo = pts[0].value, hi = pts[0].value;
  for (const Point& q : pts) lo = std::min(lo, q.value), hi = std::max(hi, q.value);
  Eigen::Vector3d p(lo, hi - lo + 0.3, std::log(0.3));
  double lambda = 1e-3;
  double chi2 = chi2_of(pts, p);
  const int n = static_cast<int>(pts.size());
  Eigen::MatrixXd J(n, 3);
  Eigen::VectorXd r(n);
  int it = 0;
  bool converged = false;
  for (; it < 200 && !converged; ++it) {
    for (int k = 0; k < n; ++k) {
      Eigen::Vector3d g;
      const double m = mu_model(p, pts[k].inertial_number, &g);
      J.row(k) = g.transpose() / pts[k].se;
      r[k] = (pts[k].value - m) / pts[k].se;
    }
    const Eigen::Matrix3d A = J.transpose() * J;
    const Eigen::Vector3d b = J.transpose() * r;
    bool stepped = false;
    for (int tries = 0; tries < 30; ++tries) {
      Eigen::Matrix3d M = A;
      M.diagonal() *= 1.0 + lambda;
      const Eigen::Vector3d dp = M.ldlt().solve(b);
      Eigen::Vector3d pn = p + dp;
      pn[2] = std::max(-20.0, std::min(20.0, pn[2]));
      const double c = chi2_of(pts, pn);
      if (std::isfinite(c) && c <= chi2) {
        converged = chi2 - c < 1e-12 * (1.0 + chi2) && dp.norm() < 1e-9 * (1.0 + p.norm());
        p = pn;
        chi2 = c;
        lambda = std::max(1e-12, lambda / 10);
        stepped = true;
        break;
      }
      lambda *= 10;
    }
    if (!stepped) converged = true;  // no descent direction left: at the minimum
  }
  // Covariance of (mu_s, dmu, ln I_0) = (J^T W J)^-1, then to (mu_s, mu_2, I_0).
  for (int k = 0; k < n; ++k) {
    Eigen::Vector3d g;
    mu_model(p, pts[k].inertial_number, &g);
    J.row(k) = g.transpose() / pts[k].se;
  }
  const Eigen::Matrix3d A = J.transpose() * J;
  Eigen::FullPivLU<Eigen::Matrix3d> lu(A);
  const double i0 = std::exp(p[2]);
  f.value = {p[0], p[0] + p[1], i0};
  f.chi2 = chi2;
  f.dof = n - 3;
  double ss = 0;
  for (const Point& q : pts) {
    const double e = q.value - mu_model(p, q.inertial_number, nullptr);
    ss += e * e;
  }
  f.rms_residual = std::sqrt(ss / n);
  if (!lu.isInvertible()) {
    f.message = "the points do not determine the three parameters (singular J^T W J)";
    return f;
  }
  const Eigen::Matrix3d C = lu.inverse();
  // mu_2 = mu_s + dmu; I_0 = exp(ln I_0).
  Eigen::Matrix3d T = Eigen::Matrix3d::Zero();
  T(0, 0) = 1;
  T(1, 0) = 1;
  T(1, 1) = 1;
  T(2, 2) = i0;
  const Eigen::Matrix3d Cv = T * C * T.transpose();
  for (int q = 0; q < 3; ++q) f.se[q] = std::sqrt(std::max(0.0, Cv(q, q)));
  f.ok = converged;
  f.message = converged ? "converged in " + std::to_string(it) + " iterations"
                        : "no convergence in " + std::to_string(it) + " iterations";
  return f;
}

Fit fit_phi_of_i(const std::vector<Point>& pts) {
  Fit f;
  f.value.assign(2, 0.0);
  f.se.assign(2, 0.0);
  if (!usable(pts, f, 2)) return f;
  const int n = static_cast<int>(pts.size());
  // phi = phi_0 - b I: columns (1, -I), weights 1 / se^2.
  Eigen::MatrixXd J(n, 2);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    J(k, 0) = 1.0 / pts[k].se;
    J(k, 1) = -pts[k].inertial_number / pts[k].se;
    y[k] = pts[k].value / pts[k].se;
  }
  const Eigen::Matrix2d A = J.transpose() * J;
  Eigen::FullPivLU<Eigen::Matrix2d> lu(A);
  if (!lu.isInvertible()) {
    f.message = "the points do not determine phi_0 and b (one inertial number)";
    return f;
  }
  const Eigen::Vector2d p = lu.solve(J.transpose() * y);
  const Eigen::Matrix2d C = lu.inverse();
  f.value = {p[0], p[1]};
  f.se = {std::sqrt(C(0, 0)), std::sqrt(C(1, 1))};
  f.chi2 = (J * p - y).squaredNorm();
  f.dof = n - 2;
  double ss = 0;
  for (const Point& q : pts) {
    const double e = q.value - (p[0] - p[1] * q.inertial_number);
    ss += e * e;
  }
  f.rms_residual = std::sqrt(ss / n);
  f.ok = true;
  f.message = "linear least squares";
  return f;
}

}  // namespace screwflow::rheometry
