// Goldfarb-Idnani dual active-set method for a QP with a tridiagonal Hessian (qp.hpp). Notation of
// Goldfarb and Idnani (1983): the working set A, its normals N, the multipliers u >= 0 of its
// inequalities; for a violated constraint with normal n+ the primal step direction z and the
// change r of the multipliers per unit step solve the KKT system of A,
//   G z + N r = n+,   N^T z = 0,
// and the step t is the smaller of the full step t2 = -s / (z^T n+) (satisfying the constraint)
// and the partial step t1 = min u_j / r_j over r_j > 0 (dropping constraint j).

#include "qp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace screwflow::model {

const char* to_string(QpStatus s) {
  switch (s) {
    case QpStatus::optimal:
      return "optimal";
    case QpStatus::infeasible:
      return "infeasible";
    case QpStatus::iteration_limit:
      return "iteration limit";
  }
  return "?";
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// sum a_i b_i over i < n in four interleaved partial sums: independent additions overlap in the
// pipeline instead of each waiting on the last (a dot product of 164 terms is otherwise bound by
// the latency of its additions).
double dot(const double* a, const double* b, int n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += a[i] * b[i];
    s1 += a[i + 1] * b[i + 1];
    s2 += a[i + 2] * b[i + 2];
    s3 += a[i + 3] * b[i + 3];
  }
  for (; i < n; ++i) s0 += a[i] * b[i];
  return (s0 + s1) + (s2 + s3);
}

// The same for sum |a_i b_i|.
double abs_dot(const double* a, const double* b, int n) {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  int i = 0;
  for (; i + 4 <= n; i += 4) {
    s0 += std::abs(a[i] * b[i]);
    s1 += std::abs(a[i + 1] * b[i + 1]);
    s2 += std::abs(a[i + 2] * b[i + 2]);
    s3 += std::abs(a[i + 3] * b[i + 3]);
  }
  for (; i < n; ++i) s0 += std::abs(a[i] * b[i]);
  return (s0 + s1) + (s2 + s3);
}

double dot_row(const double* a, const std::vector<double>& x) {
  return dot(a, x.data(), static_cast<int>(x.size()));
}

}  // namespace

// The KKT system of a working set: active bounds (x_i = l_i) and active rows, solved through the
// free block G_FF (tridiagonal LDL^T) and the Schur complement S = C_F^T G_FF^-1 C_F of the
// active rows (Cholesky, in place; at most `rows` of them, so plain loops beat a general matrix
// product). Every buffer is sized by reset() and kept by the solver between solves: an iteration
// allocates nothing.
//
// G_FF splits into runs: maximal stretches of consecutive free variables coupled by G (an active
// bound, or a zero off-diagonal between surfaces, ends a run). G_FF^-1 is block diagonal over the
// runs, so W = G_FF^-1 C_F and S = sum over runs of C_R^T W_R are assembled run by run: adding or
// dropping a bound changes the run (or the two runs) around it only, which is all that is
// refactorised; the other runs keep their factors and their terms of S, and S is re-summed from
// the terms (so it is the same whatever path led to the working set). Arrays are indexed by
// variable (not by free position) and are zero on the active bounds (l_i = 0, d_i = 1, W_i = 0), so
// the solves run over all n without gathering.
class Kkt {
 public:
  // same_matrix: p has the Hessian and rows of the last problem (only b changed), so the
  // factorisation of the working set it left stays valid, and so do the sizes and cuts. Returns
  // whether they were kept.
  bool reset(const QpProblem& p, bool same_matrix) {
    const bool same = same_matrix && p_ && p_->n == p.n && p_->rows == p.rows;
    if (!same) valid_ = false;
    p_ = &p;
    if (same) return true;
    n_ = p.n;
    ms_ = std::max(p.rows, 1);
    const auto n = static_cast<std::size_t>(p.n);
    const auto m = static_cast<std::size_t>(ms_);
    bound_.resize(n, 0);
    rows_.reserve(m);
    d_.resize(n);
    inv_d_.resize(n);
    l_.resize(n);
    w_.resize(n * m);
    s_.resize(m * m);
    s_run_.resize(n * m * m);
    y_.resize(n);
    rhs_.resize(m);
    // The cuts nearest n/4, n/2 and 3n/4 among the zero off-diagonals (the surfaces of the plug
    // problem).
    cut_[0] = 0;
    segments_ = 1;
    for (int q = 1; q < kSegments; ++q) {
      int best = -1;
      for (int i = cut_[segments_ - 1] + 1; i < p.n; ++i)
        if (p.g_off[i - 1] == 0 &&
            (best < 0 || std::abs(4 * i - q * p.n) < std::abs(4 * best - q * p.n)))
          best = i;
      if (best > 0) cut_[segments_++] = best;
    }
    cut_[segments_] = p.n;
    return false;
  }

  // Factorises for the current working set; false when its normals are (numerically) dependent.
  bool factor() {
    valid_ = factor_all();
    return valid_;
  }
  bool valid() const { return valid_; }

  // Working-set changes, each refactorising what it changes; false as factor().
  bool add_bound(int i) {
    if (!valid_) {
      bound_[i] = 1;
      return factor();
    }
    const int s = run_start(i), e = run_end(i);
    bound_[i] = 1;
    clear_bound(i);
    // The left part keeps its LDL^T (the recurrence runs left to right), not its W.
    valid_ =
        (s == i || factor_run(s, i - 1, false)) && (e == i || factor_run(i + 1, e)) && assemble();
    return valid_;
  }
  bool drop_bound(int i) {
    bound_[i] = 0;
    if (!valid_) return factor();
    valid_ = factor_run(run_start(i), run_end(i)) && assemble();
    return valid_;
  }
  bool add_row(int k) {
    rows_.push_back(k);
    return factor();
  }
  bool drop_row(int k) {
    rows_.erase(std::find(rows_.begin(), rows_.end(), k));
    return factor();
  }

  std::vector<char> bound_;  // bound of x_i active
  std::vector<int> rows_;    // active rows, in order

 private:
  // The first and last free variables of the run holding free variable i.
  int run_start(int i) const {
    while (i > 0 && !bound_[i - 1] && p_->g_off[i - 1] != 0) --i;
    return i;
  }
  int run_end(int i) const {
    while (i + 1 < n_ && !bound_[i + 1] && p_->g_off[i] != 0) ++i;
    return i;
  }
  void clear_bound(int i) {
    l_[i] = 0;
    d_[i] = 1;
    inv_d_[i] = 1;
    for (int c = 0; c < ms_; ++c) w_[static_cast<std::size_t>(c) * n_ + i] = 0;
  }

  bool factor_all() {
    for (int i = 0; i < n_; ++i)
      if (bound_[i]) clear_bound(i);
    for (int i = 0; i < n_; ++i) {
      if (bound_[i]) continue;
      const int e = run_end(i);
      if (!factor_run(i, e)) return false;
      i = e;
    }
    return assemble();
  }

  // LDL^T of the run [s, e] of G_FF (unless ldl is false: it is current), its columns of W and its
  // term of S. The columns' recurrences are interleaved (independent, they overlap in the
  // pipeline).
  bool factor_run(int s, int e, bool ldl = true) {
    const QpProblem& p = *p_;
    if (ldl) {
      l_[s] = 0;
      d_[s] = p.g_diag[s];
      if (!(d_[s] > 0)) return false;
      inv_d_[s] = 1 / d_[s];
      for (int i = s + 1; i <= e; ++i) {
        const double off = p.g_off[i - 1];
        l_[i] = off * inv_d_[i - 1];
        d_[i] = p.g_diag[i] - l_[i] * off;
        if (!(d_[i] > 0)) return false;
        inv_d_[i] = 1 / d_[i];
      }
    }
    const int m = static_cast<int>(rows_.size());
    double* w0 = w_.data();
    const std::size_t n = static_cast<std::size_t>(n_);
    for (int c = 0; c < m; ++c) {
      const double* a = row(rows_[c]);
      std::copy(a + s, a + e + 1, w0 + c * n + s);
    }
    for (int i = s + 1; i <= e; ++i)
      for (int c = 0; c < m; ++c) w0[c * n + i] -= l_[i] * w0[c * n + i - 1];
    for (int i = s; i <= e; ++i)
      for (int c = 0; c < m; ++c) w0[c * n + i] *= inv_d_[i];
    for (int i = e - 1; i >= s; --i)
      for (int c = 0; c < m; ++c) w0[c * n + i] -= l_[i + 1] * w0[c * n + i + 1];
    double* S = s_run_.data() + static_cast<std::size_t>(s) * ms_ * ms_;
    for (int a = 0; a < m; ++a) {
      const double* ca = row(rows_[a]);
      for (int b = 0; b <= a; ++b) {
        const double* wb = w_.data() + static_cast<std::size_t>(b) * n_;
        S[a * ms_ + b] = dot(ca + s, wb + s, e - s + 1);
      }
    }
    return true;
  }

  // S (lower triangle) summed over the runs, then S = L L^T in place (row-major, stride ms_).
  bool assemble() {
    const int m = static_cast<int>(rows_.size());
    if (m == 0) return true;
    double* S = s_.data();
    for (int a = 0; a < m; ++a)
      for (int b = 0; b <= a; ++b) S[a * ms_ + b] = 0;
    const std::vector<double>& off = p_->g_off;
    for (int i = 0; i < n_; ++i) {
      if (bound_[i] || (i > 0 && !bound_[i - 1] && off[i - 1] != 0)) continue;
      const double* R = s_run_.data() + static_cast<std::size_t>(i) * ms_ * ms_;
      for (int a = 0; a < m; ++a)
        for (int b = 0; b <= a; ++b) S[a * ms_ + b] += R[a * ms_ + b];
    }
    double scale = 0;
    for (int a = 0; a < m; ++a) scale = std::max(scale, std::abs(S[a * ms_ + a]));
    double dmin = kInf;
    for (int j = 0; j < m; ++j) {
      double djj = S[j * ms_ + j];
      for (int k = 0; k < j; ++k) djj -= S[j * ms_ + k] * S[j * ms_ + k];
      if (!(djj > 0)) return false;
      const double ljj = std::sqrt(djj);
      S[j * ms_ + j] = ljj;
      dmin = std::min(dmin, ljj);
      for (int i = j + 1; i < m; ++i) {
        double t = S[i * ms_ + j];
        for (int k = 0; k < j; ++k) t -= S[i * ms_ + k] * S[j * ms_ + k];
        S[i * ms_ + j] = t / ljj;
      }
    }
    return dmin * dmin > 1e-17 * scale;
  }

 public:
  // Solves G x + N v = f, N^T x = e: x_i = xb[i] on the active bounds (xb == nullptr: 0), a_k^T x =
  // e_k on the active rows (e in the order of rows_, nullptr: 0). Returns f_F^T G_FF^-1 f_F (the
  // unconstrained curvature along f) for the dependence test. v_rows in the order of rows_.
  double solve(const std::vector<double>& f, const double* e, const double* xb,
               std::vector<double>& x, std::vector<double>& v_rows, std::vector<double>& v_bounds) {
    const QpProblem& p = *p_;
    const int n = n_, m = static_cast<int>(rows_.size());
    double* y = y_.data();
    for (int i = 0; i < n; ++i) {
      if (bound_[i]) {
        y[i] = 0;
        continue;
      }
      double s = f[i];
      if (xb) {
        if (i > 0 && bound_[i - 1]) s -= p.g_off[i - 1] * xb[i - 1];
        if (i + 1 < n && bound_[i + 1]) s -= p.g_off[i] * xb[i + 1];
      }
      y[i] = s;
    }
    const double curvature = tri_solve(y);
    v_rows.assign(static_cast<std::size_t>(m), 0.0);
    if (m > 0) {
      double* r = rhs_.data();
      for (int c = 0; c < m; ++c) {
        const double* a = row(rows_[c]);
        double t = dot(a, y, n);
        if (e) t -= e[c];
        if (xb)
          for (int i = 0; i < n; ++i)
            if (bound_[i]) t += a[i] * xb[i];
        r[c] = t;
      }
      correct_by_rows(r, y, v_rows);
    }
    x.assign(y, y + n);
    if (xb)
      for (int i = 0; i < n; ++i)
        if (bound_[i]) x[i] = xb[i];
    bound_multipliers(f.data(), x, v_rows, v_bounds);
    return curvature;
  }

  // The same for f = e_j (the normal of the bound of a free x_j), e = 0, xb = 0: G_FF^-1 e_j is
  // nonzero on the run of j only, and C_F^T G_FF^-1 e_j is row j of W.
  double solve_unit(int j, std::vector<double>& x, std::vector<double>& v_rows,
                    std::vector<double>& v_bounds) {
    const int n = n_, m = static_cast<int>(rows_.size());
    const int s = run_start(j), e = run_end(j);
    double* y = y_.data();
    std::fill(y, y + n, 0.0);
    double curvature = 0;
    {
      double prev = 1;
      y[j] = 1;
      curvature = inv_d_[j];
      for (int i = j + 1; i <= e; ++i) {
        const double t = -l_[i] * prev;
        curvature += t * t * inv_d_[i];
        y[i] = t;
        prev = t;
      }
      for (int i = j; i <= e; ++i) y[i] *= inv_d_[i];
      for (int i = e - 1; i >= s; --i) y[i] -= l_[i + 1] * y[i + 1];
    }
    v_rows.assign(static_cast<std::size_t>(m), 0.0);
    if (m > 0) {
      double* r = rhs_.data();
      for (int c = 0; c < m; ++c) r[c] = w_[static_cast<std::size_t>(c) * n + j];
      correct_by_rows(r, y, v_rows);
    }
    x.assign(y, y + n);
    bound_multipliers(nullptr, x, v_rows, v_bounds);
    return curvature;
  }

  const double* row(int k) const { return p_->a.data() + static_cast<std::size_t>(k) * p_->n; }

 private:
  // S v = r (r overwritten by v), then y -= W v and v_rows = v: the rows' correction of a solve.
  void correct_by_rows(double* r, double* y, std::vector<double>& v_rows) const {
    const int n = n_, m = static_cast<int>(rows_.size());
    cholesky_solve(r);
    for (int c = 0; c < m; ++c) {
      const double* w = w_.data() + static_cast<std::size_t>(c) * n;
      const double rc = r[c];
      for (int i = 0; i < n; ++i) y[i] -= w[i] * rc;
      v_rows[c] = rc;
    }
  }

  // The multipliers of the active bounds, f - G x - C_rows^T v_rows on them (f = 0 when null), and
  // 0 on the free variables.
  void bound_multipliers(const double* f, const std::vector<double>& x,
                         const std::vector<double>& v_rows, std::vector<double>& v_bounds) const {
    const QpProblem& p = *p_;
    const int n = n_, m = static_cast<int>(rows_.size());
    v_bounds.assign(static_cast<std::size_t>(n), 0.0);
    for (int i = 0; i < n; ++i) {
      if (!bound_[i]) continue;
      double gx = p.g_diag[i] * x[i];
      if (i > 0) gx += p.g_off[i - 1] * x[i - 1];
      if (i + 1 < n) gx += p.g_off[i] * x[i + 1];
      double s = f ? f[i] - gx : -gx;
      for (int c = 0; c < m; ++c) s -= row(rows_[c])[i] * v_rows[c];
      v_bounds[i] = s;
    }
  }

  // y := G_FF^-1 y (y zero on the active bounds); returns y^T G_FF^-1 y = sum (L^-1 y)_i^2 / d_i
  // from the forward substitution. The segments between the cuts are independent (l = 0 at each
  // cut): their recurrences run side by side, each a chain of dependent operations that would
  // otherwise wait on the one before.
  double tri_solve(double* y) const {
    const int K = segments_;
    int shortest = cut_[1] - cut_[0];
    for (int j = 1; j < K; ++j) shortest = std::min(shortest, cut_[j + 1] - cut_[j]);
    std::array<double, kSegments> prev{}, curv{};
    for (int k = 0; k < shortest; ++k)
      for (int j = 0; j < K; ++j) {
        const int i = cut_[j] + k;
        const double t = y[i] - l_[i] * prev[j];
        curv[j] += t * t * inv_d_[i];
        y[i] = t;
        prev[j] = t;
      }
    for (int j = 0; j < K; ++j)
      for (int i = cut_[j] + shortest; i < cut_[j + 1]; ++i) {
        const double t = y[i] - l_[i] * prev[j];
        curv[j] += t * t * inv_d_[i];
        y[i] = t;
        prev[j] = t;
      }
    for (int i = 0; i < n_; ++i) y[i] *= inv_d_[i];
    // Backward: y_i -= l_{i+1} y_{i+1} within each segment (l = 0 at the next segment's start).
    for (int k = 1; k < shortest; ++k)
      for (int j = 0; j < K; ++j) {
        const int i = cut_[j + 1] - 1 - k;
        y[i] -= l_[i + 1] * y[i + 1];
      }
    for (int j = 0; j < K; ++j)
      for (int i = cut_[j + 1] - 1 - shortest; i >= cut_[j]; --i) y[i] -= l_[i + 1] * y[i + 1];
    double curvature = 0;
    for (int j = 0; j < K; ++j) curvature += curv[j];
    return curvature;
  }

  // r := S^-1 r with S = L L^T (lower triangle of s_).
  void cholesky_solve(double* r) const {
    const int m = static_cast<int>(rows_.size());
    const double* S = s_.data();
    for (int i = 0; i < m; ++i) {
      double t = r[i];
      for (int k = 0; k < i; ++k) t -= S[i * ms_ + k] * r[k];
      r[i] = t / S[i * ms_ + i];
    }
    for (int i = m - 1; i >= 0; --i) {
      double t = r[i];
      for (int k = i + 1; k < m; ++k) t -= S[k * ms_ + i] * r[k];
      r[i] = t / S[i * ms_ + i];
    }
  }

  const QpProblem* p_ = nullptr;
  bool valid_ = false;  // the factorisation is that of bound_ and rows_
  int n_ = 0, ms_ = 1;  // variables; the stride of the row arrays (rows, at least 1)
  static constexpr int kSegments = 4;
  int segments_ = 1;
  std::array<int, kSegments + 1> cut_{};  // independent stretches of the tridiagonal solves
  std::vector<double> d_, l_, inv_d_;     // LDL^T of the runs of G_FF (and 1 / d), by variable
  std::vector<double> w_;                 // W = G_FF^-1 C_F, column c at c n
  std::vector<double> s_;                 // S and then its Cholesky factor (lower)
  std::vector<double> s_run_;             // each run's term of S, at its first variable
  std::vector<double> y_, rhs_;
};

struct QpSolver::Work {
  Kkt kkt;
  std::vector<char> warm_bound;
  std::vector<int> warm_rows;
  std::vector<double> x, u_bound, u_row, minus_g, lower_or_zero, v_rows, v_bounds, e_rows;
  std::vector<double> r_stat, dx, dv_rows, dv_bounds, normal, z, zeros;
  bool nonzero_lower = false;  // some l_i is finite and nonzero
  // The problem of the last solve and whether it ended optimal: derivative() needs both.
  const QpProblem* last_problem = nullptr;
  bool last_optimal = false;
};

QpSolver::QpSolver() : w_(std::make_unique<Work>()) {}
QpSolver::~QpSolver() = default;

QpSolution QpSolver::solve(const QpProblem& p, const std::vector<int>* warm) {
  QpSolution out;
  solve(p, warm, out);
  return out;
}

QpStatus QpSolver::solve(const QpProblem& p, const std::vector<int>* warm, QpSolution& out,
                         bool same_matrix) {
  const int n = p.n, rows = p.rows;
  const auto un = static_cast<std::size_t>(n);
  Work& W = *w_;
  Kkt& kkt = W.kkt;
  std::vector<double>&x = W.x, &u_bound = W.u_bound, &u_row = W.u_row, &minus_g = W.minus_g;
  std::vector<double>&lower_or_zero = W.lower_or_zero, &v_rows = W.v_rows, &v_bounds = W.v_bounds;
  std::vector<double>& e_rows = W.e_rows;
  if (!kkt.reset(p, same_matrix)) {
    // Every u is set by the first solve_on_set.
    u_bound.resize(un);
    u_row.resize(static_cast<std::size_t>(rows));
    minus_g.resize(un);
    lower_or_zero.assign(un, 0.0);
    for (int i = 0; i < n; ++i) {
      minus_g[i] = -p.linear[i];
      if (std::isfinite(p.lower[i])) lower_or_zero[i] = p.lower[i];
    }
    e_rows.resize(static_cast<std::size_t>(std::max(rows, 1)));
    W.nonzero_lower = false;
    for (int i = 0; i < n; ++i) W.nonzero_lower = W.nonzero_lower || lower_or_zero[i] != 0;
  }
  // Bounds at 0 (P >= 0) contribute nothing to the right-hand sides: skipped.
  const double* xb = W.nonzero_lower ? lower_or_zero.data() : nullptr;
  out.x.clear();
  out.row_dual.clear();
  out.bound_dual.clear();
  out.working_set.clear();
  out.objective = 0.0;
  int iterations = 0;

  // x and the multipliers on the current working set, from its KKT system.
  auto solve_on_set = [&]() {
    for (std::size_t c = 0; c < kkt.rows_.size(); ++c) e_rows[c] = p.b[kkt.rows_[c]];
    kkt.solve(minus_g, e_rows.data(), xb, x, v_rows, v_bounds);
    std::fill(u_row.begin(), u_row.end(), 0.0);
    for (std::size_t c = 0; c < kkt.rows_.size(); ++c) u_row[kkt.rows_[c]] = -v_rows[c];
    for (int i = 0; i < n; ++i) u_bound[i] = kkt.bound_[i] ? -v_bounds[i] : 0.0;
  };

  // Iterative refinement of solve_on_set: the residuals of the KKT system (stationarity on the
  // free variables, the active rows) solved for a correction, which is added. Where the active rows
  // nearly share a span (unit rows dependent to 1e-6 with pressures of 1e7, at a barrel friction
  // of 1e6) one Schur-complement solve leaves the rows missing by 1e-6 of their scale.
  std::vector<double>&r_stat = W.r_stat, &dx = W.dx, &dv_rows = W.dv_rows, &dv_bounds = W.dv_bounds;
  r_stat.resize(un);
  auto refine_on_set = [&]() {
    const int m = static_cast<int>(kkt.rows_.size());
    for (int i = 0; i < n; ++i) {
      double gx = p.g_diag[i] * x[i];
      if (i > 0) gx += p.g_off[i - 1] * x[i - 1];
      if (i + 1 < n) gx += p.g_off[i] * x[i + 1];
      r_stat[i] = minus_g[i] - gx - (kkt.bound_[i] ? v_bounds[i] : 0.0);
    }
    for (int c = 0; c < m; ++c) {
      const double* a = kkt.row(kkt.rows_[c]);
      const double vc = v_rows[c];
      for (int i = 0; i < n; ++i) r_stat[i] -= a[i] * vc;
    }
    for (int c = 0; c < m; ++c) e_rows[c] = p.b[kkt.rows_[c]] - dot_row(kkt.row(kkt.rows_[c]), x);
    kkt.solve(r_stat, e_rows.data(), nullptr, dx, dv_rows, dv_bounds);
    for (int i = 0; i < n; ++i) x[i] += dx[i];
    for (int c = 0; c < m; ++c) v_rows[c] += dv_rows[c];
    for (int i = 0; i < n; ++i)
      if (kkt.bound_[i]) v_bounds[i] += dv_bounds[i];
    for (std::size_t c = 0; c < kkt.rows_.size(); ++c) u_row[kkt.rows_[c]] = -v_rows[c];
    for (int i = 0; i < n; ++i) u_bound[i] = kkt.bound_[i] ? -v_bounds[i] : 0.0;
  };

  bool started = false;
  if (warm) {
    std::vector<char>& wb = W.warm_bound;
    std::vector<int>& wr = W.warm_rows;
    wb.assign(un, 0);
    wr.clear();
    for (int k = 0; k < p.equalities; ++k) wr.push_back(k);
    for (int w : *warm) {
      if (w >= p.equalities && w < rows) wr.push_back(w);
      if (w >= rows && w < rows + n && std::isfinite(p.lower[w - rows])) wb[w - rows] = 1;
    }
    // The factorisation the last solve left is reused when it is of this working set.
    bool have_factor = kkt.valid() && wr == kkt.rows_ && wb == kkt.bound_;
    if (!have_factor) {
      kkt.rows_.assign(wr.begin(), wr.end());
      kkt.bound_.assign(wb.begin(), wb.end());
    }
    // Drop the inequality of most negative multiplier until the set is dual feasible.
    for (bool ok = have_factor || kkt.factor(); ok;) {
      solve_on_set();
      int worst = -1;
      double most = 0;
      for (std::size_t c = 0; c < kkt.rows_.size(); ++c) {
        const int k = kkt.rows_[c];
        if (k >= p.equalities && u_row[k] < most) most = u_row[k], worst = k;
      }
      for (int i = 0; i < n; ++i)
        if (kkt.bound_[i] && u_bound[i] < most) most = u_bound[i], worst = rows + i;
      if (worst < 0) {
        started = true;
        refine_on_set();
        break;
      }
      ++iterations;
      ok = worst < rows ? kkt.drop_row(worst) : kkt.drop_bound(worst - rows);
    }
  }
  if (!started) {
    kkt.rows_.clear();
    std::fill(kkt.bound_.begin(), kkt.bound_.end(), 0);
  }

  // The step direction for a constraint (row k < rows, or bound rows + i).
  std::vector<double>&normal = W.normal, &z = W.z;
  normal.assign(un, 0.0);
  auto direction = [&](int c) {
    if (c >= rows) return kkt.solve_unit(c - rows, z, v_rows, v_bounds);
    std::copy(kkt.row(c), kkt.row(c) + n, normal.begin());
    return kkt.solve(normal, nullptr, nullptr, z, v_rows, v_bounds);
  };
  auto slack = [&](int c) {
    return c < rows ? dot_row(kkt.row(c), x) - p.b[c] : x[c - rows] - p.lower[c - rows];
  };
  auto scale_of = [&](int c) {
    if (c >= rows) return 1.0 + std::abs(p.lower[c - rows]);
    const double* a = kkt.row(c);
    double s = std::abs(p.b[c]);
    s += abs_dot(a, x.data(), n);
    return 1e-3 + s;
  };
  const int max_iterations = 10 * (n + rows) + 100;

  // One Goldfarb-Idnani addition of constraint c (violated by s < 0); equality: any sign of s.
  // Returns 0 when the problem is infeasible, 2 at the iteration limit, 1 otherwise.
  auto add = [&](int c, bool equality) -> int {
    double u_plus = 0.0;
    for (;;) {
      if (++iterations > max_iterations) return 2;
      const double s = slack(c);
      const double curvature = direction(c);
      const double zn = c < rows ? dot(z.data(), normal.data(), n) : z[c - rows];
      // Partial step: the active inequality whose multiplier reaches zero first.
      double t1 = kInf;
      int drop = -1;
      double rmax = 0;
      for (std::size_t q = 0; q < kkt.rows_.size(); ++q) rmax = std::max(rmax, std::abs(v_rows[q]));
      for (int i = 0; i < n; ++i)
        if (kkt.bound_[i]) rmax = std::max(rmax, std::abs(v_bounds[i]));
      const double rtol = 1e-14 * rmax;
      if (!equality) {
        for (std::size_t q = 0; q < kkt.rows_.size(); ++q) {
          const int k = kkt.rows_[q];
          if (k < p.equalities || !(v_rows[q] > rtol)) continue;
          const double t = u_row[k] / v_rows[q];
          if (t < t1) t1 = t, drop = k;
        }
        for (int i = 0; i < n; ++i) {
          if (!kkt.bound_[i] || !(v_bounds[i] > rtol)) continue;
          const double t = u_bound[i] / v_bounds[i];
          if (t < t1) t1 = t, drop = rows + i;
        }
      }
      const bool dependent = !(zn > 1e-12 * curvature);
      const double t2 = dependent ? kInf : -s / zn;
      if (equality && dependent) {
        // An equality in the span of the working set: consistent or not.
        return std::abs(s) <= 1e-10 * scale_of(c) ? 1 : 0;
      }
      if (!std::isfinite(t1) && !std::isfinite(t2)) return 0;
      const double t = std::min(t1, t2);
      if (!dependent)
        for (int i = 0; i < n; ++i) x[i] += t * z[i];
      for (std::size_t q = 0; q < kkt.rows_.size(); ++q) u_row[kkt.rows_[q]] -= t * v_rows[q];
      for (int i = 0; i < n; ++i)
        if (kkt.bound_[i]) u_bound[i] -= t * v_bounds[i];
      u_plus += t;
      if (t2 <= t1) {
        bool ok;
        if (c < rows) {
          u_row[c] = u_plus;
          ok = kkt.add_row(c);
        } else {
          u_bound[c - rows] = u_plus;
          x[c - rows] = p.lower[c - rows];
          ok = kkt.add_bound(c - rows);
        }
        return ok ? 1 : 0;
      }
      // Drop and try again with the same constraint.
      bool ok;
      if (drop < rows) {
        u_row[drop] = 0;
        ok = kkt.drop_row(drop);
      } else {
        u_bound[drop - rows] = 0;
        ok = kkt.drop_bound(drop - rows);
      }
      if (!ok) return 0;
    }
  };

  auto finish = [&](QpStatus st) {
    out.status = st;
    out.iterations = iterations;
    W.last_problem = &p;
    W.last_optimal = st == QpStatus::optimal;
    if (st != QpStatus::optimal) return st;
    out.x.assign(x.begin(), x.end());
    double f = 0;
    for (int i = 0; i < n; ++i) {
      double gx = p.g_diag[i] * x[i];
      if (i > 0) gx += p.g_off[i - 1] * x[i - 1];
      if (i + 1 < n) gx += p.g_off[i] * x[i + 1];
      f += x[i] * (0.5 * gx + p.linear[i]);
    }
    out.objective = f;
    out.row_dual.assign(u_row.begin(), u_row.end());
    out.bound_dual.assign(u_bound.begin(), u_bound.end());
    for (int k : kkt.rows_) out.working_set.push_back(k);
    for (int i = 0; i < n; ++i)
      if (kkt.bound_[i]) out.working_set.push_back(rows + i);
    return st;
  };

  if (!started) {
    kkt.factor();
    solve_on_set();  // the unconstrained minimum
    for (int k = 0; k < p.equalities; ++k) {
      const int r = add(k, true);
      if (r == 0) return finish(QpStatus::infeasible);
      if (r == 2) return finish(QpStatus::iteration_limit);
    }
  }
  int resolves = 0, refinements = 0;
  // x and u are the working set's KKT solution, solved afresh (and refined once) rather than
  // updated step by step.
  bool fresh = started;
  for (;;) {
    // The most violated constraint, relative to its scale.
    int worst = -1;
    double most = 0;
    // (Scales are positive: a constraint with s >= 0 is not violated, and its scale is not needed.)
    for (int k = p.equalities; k < rows; ++k) {
      if (std::find(kkt.rows_.begin(), kkt.rows_.end(), k) != kkt.rows_.end()) continue;
      const double s = slack(k);
      if (!(s < 0)) continue;
      const double sc = scale_of(k);
      if (s < -1e-12 * sc && s / sc < most) most = s / sc, worst = k;
    }
    for (int i = 0; i < n; ++i) {
      if (kkt.bound_[i] || !std::isfinite(p.lower[i])) continue;
      const double s = x[i] - p.lower[i];
      if (!(s < 0)) continue;
      const double sc = scale_of(rows + i);
      if (s < -1e-13 * sc && s / sc < most) most = s / sc, worst = rows + i;
    }
    if (worst < 0 && !fresh && resolves < 3) {
      // x and u were updated step by step (x += t z over as many steps as there are active
      // constraints, 100 and more at the edge of the feasible set): solve the final working set's
      // KKT system afresh (its factorisation is current), which removes the drift, and check
      // again.
      ++resolves;
      if (kkt.valid()) {
        solve_on_set();
        refine_on_set();
        refine_on_set();
        fresh = true;
        continue;
      }
    }
    if (worst < 0) {
      // A point whose rows do not hold to 1e-10 (equalities) or 1e-9
      // (inequalities) of their scale is not accepted as feasible.
      // (The scale of a row is at least 1e-3 + |b_k|: most rows hold without the full scale.)
      bool holds = true;
      for (int k = 0; k < rows && holds; ++k) {
        const double sl = slack(k);
        const double tol = k < p.equalities ? 1e-10 : 1e-9;
        const double miss = k < p.equalities ? std::abs(sl) : -sl;
        if (miss <= tol * (1e-3 + std::abs(p.b[k]))) continue;
        holds = miss <= tol * scale_of(k);
      }
      if (!holds && refinements < 2 && kkt.valid()) {
        // Near a pinch of the feasible set the working set is ill-conditioned and one or two
        // refinements leave the equalities missing by 4e-10 of their scale: refine again (up to
        // twice) and check every constraint again before judging the point infeasible.
        ++refinements;
        refine_on_set();
        continue;
      }
      return finish(holds ? QpStatus::optimal : QpStatus::infeasible);
    }
    const int r = add(worst, false);
    fresh = false;
    if (r == 0) return finish(QpStatus::infeasible);
    if (r == 2) return finish(QpStatus::iteration_limit);
  }
}

void QpSolver::derivative(const QpProblem& p, const std::vector<double>& db, QpSolution& d) {
  Work& W = *w_;
  Kkt& kkt = W.kkt;
  if (&p != W.last_problem || !kkt.reset(p, true))
    throw std::logic_error("QpSolver::derivative: p is not the problem of the last solve");
  if (!W.last_optimal)
    throw std::logic_error("QpSolver::derivative: the last solve did not end optimal");
  if (db.size() != static_cast<std::size_t>(p.rows))
    throw std::logic_error("QpSolver::derivative: db needs one entry per row");
  if (!kkt.valid() && !kkt.factor())
    throw std::logic_error("QpSolver::derivative: the working set's KKT matrix is singular");
  // G dx + N dv = 0, N^T dx = db on the working set (zero on its bounds): du = -dv.
  const auto un = static_cast<std::size_t>(p.n);
  W.zeros.assign(un, 0.0);
  for (std::size_t c = 0; c < kkt.rows_.size(); ++c) W.e_rows[c] = db[kkt.rows_[c]];
  kkt.solve(W.zeros, W.e_rows.data(), nullptr, d.x, W.v_rows, W.v_bounds);
  d.row_dual.assign(static_cast<std::size_t>(p.rows), 0.0);
  for (std::size_t c = 0; c < kkt.rows_.size(); ++c) d.row_dual[kkt.rows_[c]] = -W.v_rows[c];
  d.bound_dual.assign(un, 0.0);
  d.working_set.clear();
  for (int k : kkt.rows_) d.working_set.push_back(k);
  for (int i = 0; i < p.n; ++i)
    if (kkt.bound_[i]) {
      d.bound_dual[i] = -W.v_bounds[i];
      d.working_set.push_back(p.rows + i);
    }
  d.status = QpStatus::optimal;
  d.objective = 0.0;
  d.iterations = 0;
}

}  // namespace screwflow::model
