#pragma once
// A strictly convex quadratic program with a tridiagonal Hessian, dense general rows and simple
// lower bounds, solved by the dual active-set method of Goldfarb and Idnani (Math. Programming 27,
// 1983, 1-33):
//
//   minimise    1/2 x^T G x + g^T x
//   subject to  a_k^T x  = b_k   (k < equalities)
//               a_k^T x >= b_k   (equalities <= k < rows)
//               x_i >= l_i       (l_i > -inf)
//
// G is symmetric positive definite and tridiagonal (a zero off-diagonal splits it into blocks).
// The method starts from the unconstrained minimum (or from a given working set) and adds the most
// violated constraint at each step, keeping the iterate optimal on its working set with
// non-negative multipliers; a violated constraint that no step can satisfy proves the problem
// infeasible. The step of each iteration solves the KKT system of the working set by a Schur
// complement: the free variables through the tridiagonal block of G (O(n)), the active general
// rows (at most `rows`, six in the plug problem) through a small dense Cholesky factor written out
// (at that size a general matrix product costs more in packing than in arithmetic). No global
// state: one QpSolver per thread, or one per call.

#include <limits>
#include <memory>
#include <vector>

namespace screwflow::model {

struct QpProblem {
  int n = 0;
  std::vector<double> g_diag;  // G(i, i), size n
  std::vector<double> g_off;   // G(i, i + 1), size n (the last entry unused)
  std::vector<double> linear;  // g, size n
  int equalities = 0;
  int rows = 0;
  std::vector<double> a;      // rows x n, row-major
  std::vector<double> b;      // size rows
  std::vector<double> lower;  // size n; -infinity: no bound
};

// infeasible: a violated constraint that no step can satisfy, or a final point whose rows miss by
// more than 1e-10 (1e-9 for inequalities) of their scale (an ill-conditioned working set at the edge of feasibility).
enum class QpStatus { optimal, infeasible, iteration_limit };
const char* to_string(QpStatus s);

struct QpSolution {
  QpStatus status = QpStatus::infeasible;
  std::vector<double> x;
  double objective = 0.0;          // 1/2 x^T G x + g^T x
  std::vector<double> row_dual;    // u_k of each row (0 when inactive), G x + g = sum u_k a_k + mu
  std::vector<double> bound_dual;  // mu_i of each bound (0 when inactive)
  std::vector<int> working_set;    // active constraints: k < rows a row, rows + i the bound of x_i
  int iterations = 0;              // active-set changes
};

// Keeps its work space between solves: a solver reused for problems of one size allocates nothing
// after the first solve (solve(p, warm, out) with a reused `out`).
class QpSolver {
 public:
  QpSolver();
  ~QpSolver();
  QpSolver(const QpSolver&) = delete;
  QpSolver& operator=(const QpSolver&) = delete;

  // warm: a working set (QpSolution::working_set of a nearby problem) to start from; constraints
  // that are dependent or have negative multipliers there are dropped first.
  QpSolution solve(const QpProblem& p, const std::vector<int>* warm = nullptr);
  // The same into `out` (its vectors reused). Returns out.status. same_matrix: p differs from the
  // problem of the last solve in b only (the same object, or equal G, g, rows and bounds), so the
  // factorisation of the last working set is reused when `warm` is that working set.
  QpStatus solve(const QpProblem& p, const std::vector<int>* warm, QpSolution& out,
                 bool same_matrix = false);

  // After an optimal solve of p (the same object, unchanged): the derivative of its solution with
  // respect to b along db into d (x, row_dual and bound_dual; working_set is the solve's). On a
  // fixed working set the KKT system is linear in b, so x and the multipliers are affine in b for
  // as long as that working set stays optimal: x(b + t db) = x + t d.x.
  void derivative(const QpProblem& p, const std::vector<double>& db, QpSolution& d);

 private:
  struct Work;
  std::unique_ptr<Work> w_;
};

}  // namespace screwflow::model
