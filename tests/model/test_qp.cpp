// The Goldfarb-Idnani QP (model/qp.hpp) against problems with known solutions.

#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "model/qp.hpp"

using namespace screwflow::model;

TEST_CASE("QpSolvesABoundAndRowConstrainedProblemWithAKnownSolution", "[model][qp]") {
  // minimise 1/2 |x - (1, -2, 3)|^2 with x1 + x2 + x3 = 1, x >= 0: the projection onto the
  // simplex, x = (0, 0, 1) (x3 = 3 - tau, tau = 2; the others clipped).
  QpProblem p;
  p.n = 3;
  p.g_diag = {1, 1, 1};
  p.g_off = {0, 0, 0};
  p.linear = {-1, 2, -3};
  p.equalities = 1;
  p.rows = 1;
  p.a = {1, 1, 1};
  p.b = {1};
  p.lower = {0, 0, 0};
  QpSolver s;
  const QpSolution r = s.solve(p);
  REQUIRE(r.status == QpStatus::optimal);
  CHECK(r.x[0] == Approx(0).margin(1e-14));
  CHECK(r.x[1] == Approx(0).margin(1e-14));
  CHECK(r.x[2] == Approx(1).epsilon(1e-14));
  // G x + g = u a + mu: u = x3 - 3 = -2.
  CHECK(r.row_dual[0] == Approx(-2).epsilon(1e-14));
  // Warm start from the working set gives the same.
  const QpSolution w = s.solve(p, &r.working_set);
  REQUIRE(w.status == QpStatus::optimal);
  CHECK(w.x[2] == Approx(1).epsilon(1e-14));
}

TEST_CASE("QpReportsAnInfeasibleProblem", "[model][qp]") {
  // x1 + x2 = -1 with x >= 0 has no solution.
  QpProblem p;
  p.n = 2;
  p.g_diag = {2, 2};
  p.g_off = {1, 0};
  p.linear = {0, 0};
  p.equalities = 1;
  p.rows = 2;
  p.a = {1, 1, 1, -1};
  p.b = {-1, 0};
  p.lower = {0, 0};
  QpSolver s;
  CHECK(s.solve(p).status == QpStatus::infeasible);
  // x1 - x2 >= 1 with x1 + x2 = 1 and a tridiagonal G = [[2, 1], [1, 2]], g = 0: on the line
  // x2 = 1 - x1 the objective x1^2 + x1 x2 + x2^2 is least at x1 = 1/2, where x1 - x2 = 0 < 1, so
  // the inequality is active: x = (1, 0).
  p.b = {1, 1};
  const QpSolution r = s.solve(p);
  REQUIRE(r.status == QpStatus::optimal);
  CHECK(r.x[0] == Approx(1).epsilon(1e-14));
  CHECK(r.x[1] == Approx(0).margin(1e-14));
}

TEST_CASE("QpDerivativeIsTheChangeOfTheSolutionWithTheRightHandSide", "[model][qp]") {
  // The simplex projection of the first test with x1 + x2 + x3 = b: for b near 1 the working set
  // stays {row, x1 >= 0, x2 >= 0}, so x = (0, 0, b), the row's multiplier u = b - 3 and the bounds'
  // mu_i = (x_i - c_i) - u = 2 - b (i = 1) and 5 - b (i = 2): dx/db = (0, 0, 1), du/db = 1,
  // dmu/db = -1. The same against the difference of two solves.
  QpProblem p;
  p.n = 3;
  p.g_diag = {1, 1, 1};
  p.g_off = {0, 0, 0};
  p.linear = {-1, 2, -3};
  p.equalities = 1;
  p.rows = 1;
  p.a = {1, 1, 1};
  p.b = {1};
  p.lower = {0, 0, 0};
  QpSolver s;
  QpSolution at1, d;
  CHECK_THROWS_AS(s.derivative(p, {1.0}, d), std::logic_error);  // no solve of p yet
  REQUIRE(s.solve(p, nullptr, at1) == QpStatus::optimal);
  s.derivative(p, {1.0}, d);
  CHECK(d.x[0] == Approx(0).margin(1e-14));
  CHECK(d.x[1] == Approx(0).margin(1e-14));
  CHECK(d.x[2] == Approx(1).epsilon(1e-14));
  CHECK(d.row_dual[0] == Approx(1).epsilon(1e-14));
  CHECK(d.bound_dual[0] == Approx(-1).epsilon(1e-14));
  CHECK(d.bound_dual[1] == Approx(-1).epsilon(1e-14));
  CHECK(d.bound_dual[2] == Approx(0).margin(1e-14));
  CHECK(at1.bound_dual[0] == Approx(1).epsilon(1e-14));
  CHECK(at1.bound_dual[1] == Approx(4).epsilon(1e-14));
  // A tridiagonal G, and a difference quotient: x1 + x2 = b with x >= 0, G = [[2, 1], [1, 2]],
  // g = (-1, 0): both free, x affine in b.
  QpProblem q;
  q.n = 2;
  q.g_diag = {2, 2};
  q.g_off = {1, 0};
  q.linear = {-1, 0};
  q.equalities = 1;
  q.rows = 1;
  q.a = {1, 1};
  q.b = {2};
  q.lower = {0, 0};
  QpSolution base, moved, dq;
  REQUIRE(s.solve(q, nullptr, base) == QpStatus::optimal);
  s.derivative(q, {1.0}, dq);
  q.b = {2.5};
  REQUIRE(s.solve(q, nullptr, moved) == QpStatus::optimal);
  for (int i = 0; i < 2; ++i)
    CHECK(dq.x[i] == Approx((moved.x[i] - base.x[i]) / 0.5).epsilon(1e-12));
  CHECK(dq.row_dual[0] == Approx((moved.row_dual[0] - base.row_dual[0]) / 0.5).epsilon(1e-12));
  CHECK_THROWS_AS(s.derivative(q, {1.0, 2.0}, dq), std::logic_error);  // one entry per row
  // Another problem of the same size solved since: p's factorisation is gone.
  QpProblem same_size = p;
  REQUIRE(s.solve(p, nullptr, at1) == QpStatus::optimal);
  REQUIRE(s.solve(same_size, nullptr, at1) == QpStatus::optimal);
  CHECK_THROWS_AS(s.derivative(p, {1.0}, d), std::logic_error);
  // A last solve that did not end optimal has no optimal working set to differentiate.
  QpProblem infeasible = p;
  infeasible.b = {-1.0};  // x >= 0 cannot sum to -1
  REQUIRE(s.solve(infeasible, nullptr, at1) == QpStatus::infeasible);
  CHECK_THROWS_AS(s.derivative(infeasible, {1.0}, d), std::logic_error);
}
