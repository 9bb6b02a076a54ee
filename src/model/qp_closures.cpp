// The least-squares and bounds closures solved without Ipopt: at fixed phi_b each is a strictly
// convex QP in the nodal pressures (qp.hpp), posed from the same PlugProblem as the Ipopt path
// (plug_problem.hpp); phi_b is found by a 1-D search outside it.
//
// Least squares: V(phi) = min over P >= 0 satisfying the corrected rows at phi of the
// area-weighted distance (P - P_hat)^T M (P - P_hat) (+inf where no such P exists). Its
// derivative is the envelope theorem's dV/dphi = -2 sum_k u_k (da_k/dphi)^T P, u_k the row
// multipliers of the QP (objective 1/2 P^T M P - P_hat^T M P = (V - P_hat^T M P_hat) / 2). V is
// evaluated on a grid over [0, phi_UB] that includes phi = 0, and every grid point that is a local
// minimum is refined by a bracketed root search on dV/dphi (TOMS 748, bisection where a bracket
// end is infeasible); the lowest refined value is the global minimum over the grid's basins, so a
// local minimum at phi = 0 beside a lower interior one needs no restart. phi enters the QP through
// its right-hand side only, on the arc b(phi) = b0 + sin(phi) bs + cos(phi) bc, and on a fixed
// working set the solution is affine in b: each optimal solve answers every later plug angle at
// which its working set is still optimal (most of the grid and of the root search) without a QP.
//
// Bounds: the feasible set of phi_b, each end by bisection on the feasibility of the fixed-phi
// problem (a QP with the distance to the uniform prior as objective, which detects infeasibility
// exactly as the LP feasibility question would) to 1e-12 rad.

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include <boost/math/tools/toms748_solve.hpp>

#include <fmt/format.h>

#include "closure_common.hpp"
#include "closures.hpp"
#include "plug_problem.hpp"
#include "qp.hpp"
#include "screwflow/model/closed_form.hpp"

namespace screwflow::model {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = 180.0 / kPi;
constexpr int kGrid = 17;          // grid points over [0, phi_UB]
constexpr double kPhiTol = 1e-12;  // rad: bracket width at which a search stops
constexpr int kFineLevels = 10;    // the finest seed scan has phi_UB / 2^10 spacing

struct PhiValue {
  double phi = 0.0;
  bool feasible = false;
  double value = kInf;  // V(phi)
  double slope = 0.0;   // dV/dphi
  std::vector<double> p;
  std::vector<int> working_set;  // of the QP at phi (feasible only)
};

// The fixed-phi problem of one case. In the corrected rows phi enters only through the barrel
// friction on Pb0 ((Fz): -mu_b r_b sin(phi) Pb0; the exact relation: -mu_b r_b (r_b cos(phi) -
// h sin(phi)) Pb0; Zbar through (Ft) and (Tt)), and the normalisation fixes Pb0 = p. So each row
//   a_k^T P + (s_k sin(phi) + c_k cos(phi)) Pb0  {=, >=}  l_k
// is posed as a_k^T P {=, >=} l_k - p (s_k sin(phi) + c_k cos(phi)): the same feasible set and
// minimiser, with a matrix that does not depend on phi. It is scaled, its equalities
// orthonormalised, once per case; a new phi changes the right-hand side only, so the QP keeps the
// factorisation of its working set from one phi to the next (QpSolver, same_matrix). The envelope
// theorem gives dV/dphi = 2 sum_k u_k db_k/dphi (u the row multipliers, V = 2 q + const for the
// QP objective q = 1/2 P^T M P - P_hat^T M P).
class FixedPhiQp {
 public:
  // How at() evaluates a plug angle: from the affine piece of the last optimal solve where its
  // working set is still optimal (least squares), or by a QP at every angle (bounds: its ends are
  // where the QP's own feasibility tests, the final checks of the whole point, change their
  // answer).
  enum class Evaluation { pieces, every_angle };

  // flight_scale: the QP's variables are P / flight_scale on the flights (P elsewhere), its
  // objective the distance of those variables to the prior. Least squares needs 1 (the objective is
  // the closure); the bounds closure asks feasibility only, for which any strictly convex objective
  // will do, and at a dominant barrel friction the flight pressures that balance it are mu_b times
  // the barrel's: unscaled, the rows' flight coefficients are 1e-6 of their barrel ones at
  // mu_b = 1e6 and the QP declared phi_b infeasible up to 7e-3 degree inside the feasible set (the
  // feasibility LP's edge).
  FixedPhiQp(const PlugProblem& pb, const std::vector<FormRow>& rows, Evaluation evaluation,
             double flight_scale = 1.0)
      : pb_(pb), pieces_(evaluation == Evaluation::pieces) {
    std::vector<FormRow> ordered;  // equalities first (lower == upper), then lower <= form
    for (const FormRow& r : rows)
      if (r.lower == r.upper) ordered.push_back(r);
    const int eq = static_cast<int>(ordered.size());
    for (const FormRow& r : rows)
      if (r.lower != r.upper) ordered.push_back(r);
    const int n = pb.pressures(), m = static_cast<int>(ordered.size());
    // The normalisation: the equality on Pb0 alone.
    double pb0_value = kInf;
    for (int k = 0; k < eq; ++k) {
      const MomentForm& f = ordered[k].form;
      bool only = f.a[kMomentPb0] != 0;
      for (int q = 0; q < 10; ++q)
        only = only && f.s[q] == 0 && f.c[q] == 0 && (q == kMomentPb0 || f.a[q] == 0);
      if (only) pb0_value = ordered[k].lower / f.a[kMomentPb0];
    }
    if (!std::isfinite(pb0_value)) throw std::logic_error("FixedPhiQp: no normalisation row");
    column_scale_.assign(n, 1.0);
    for (int j = 2 * pb.nodes(); j < n; ++j) column_scale_[j] = flight_scale;
    qp_.n = n;
    qp_.g_diag = pb.mass_diag();
    qp_.g_off = pb.mass_off();
    qp_.linear.assign(n, 0.0);
    for (int j = 0; j < n; ++j) {
      double mp = qp_.g_diag[j] * pb.prior()[j];
      if (j > 0) mp += qp_.g_off[j - 1] * pb.prior()[j - 1];
      if (j + 1 < n) mp += qp_.g_off[j] * pb.prior()[j + 1];
      qp_.linear[j] = -mp;
    }
    // Without a shaft (r_s = 0) the shaft pressures have no area and appear in no row: they are
    // held at the prior by a unit weight, which changes nothing else.
    for (int j = 0; j < n; ++j)
      if (!(qp_.g_diag[j] > 0)) {
        qp_.g_diag[j] = 1.0;
        qp_.linear[j] = -pb.prior()[j];
      }
    qp_.equalities = eq;
    qp_.rows = m;
    qp_.a.assign(static_cast<std::size_t>(m) * n, 0.0);
    qp_.b.assign(m, 0.0);
    qp_.lower.assign(n, 0.0);  // P >= 0
    b0_.assign(m, 0.0);
    bs_.assign(m, 0.0);
    bc_.assign(m, 0.0);
    for (int k = 0; k < m; ++k) {
      const MomentForm& f = ordered[k].form;
      for (int q = 0; q < 10; ++q)
        if (q != kMomentPb0 && (f.s[q] != 0 || f.c[q] != 0))
          throw std::logic_error("FixedPhiQp: a row depends on phi through another moment");
      // Each row scaled to unit norm: near the frictionless angle the exact relation's
      // coefficients are of order the screw friction (1e-11 in a limit test) beside rows of order
      // one.
      double* a = qp_.a.data() + static_cast<std::size_t>(k) * n;
      double norm = 0;
      for (int j = 0; j < n; ++j) {
        a[j] = pb.coefficient(f, 0.0, 0.0, j) * column_scale_[j];
        norm += a[j] * a[j];
      }
      norm = std::sqrt(norm);
      if (!(norm > 0)) norm = 1.0;
      for (int j = 0; j < n; ++j) a[j] /= norm;
      b0_[k] = ordered[k].lower / norm;
      bs_[k] = -pb0_value * f.s[kMomentPb0] / norm;
      bc_[k] = -pb0_value * f.c[kMomentPb0] / norm;
    }
    // The equalities replaced by an orthonormal basis of their span (modified Gram-Schmidt, twice
    // for accuracy), the right-hand sides by the same combinations. With a dominant barrel
    // friction the rows would otherwise be dependent to 1e-6 of their norm.
    for (int k = 0; k < eq; ++k) {
      double* ak = qp_.a.data() + static_cast<std::size_t>(k) * n;
      for (int pass = 0; pass < 2; ++pass)
        for (int i = 0; i < k; ++i) {
          const double* ai = qp_.a.data() + static_cast<std::size_t>(i) * n;
          double d = 0;
          for (int j = 0; j < n; ++j) d += ak[j] * ai[j];
          for (int j = 0; j < n; ++j) ak[j] -= d * ai[j];
          b0_[k] -= d * b0_[i];
          bs_[k] -= d * bs_[i];
          bc_[k] -= d * bc_[i];
        }
      double norm = 0;
      for (int j = 0; j < n; ++j) norm += ak[j] * ak[j];
      norm = std::sqrt(norm);
      if (!(norm > 1e-14)) continue;  // truly dependent: left for the QP to judge
      for (int j = 0; j < n; ++j) ak[j] /= norm;
      b0_[k] /= norm;
      bs_[k] /= norm;
      bc_[k] /= norm;
    }
  }

  // V and dV/dphi at phi: from the affine piece of the last optimal solve where its working set is
  // still optimal at phi, else from the QP at phi, warm-started from `warm` (a working set at a
  // nearby phi) or else from the last feasible solve.
  PhiValue at(double phi, const std::vector<int>* warm = nullptr) {
    PhiValue v;
    v.phi = phi;
    const double sn = std::sin(phi), cs = std::cos(phi);
    if (pieces_ && last_optimal_ && !piece_.ready) build_piece();
    if (piece_.ready && on_piece(sn, cs)) {
      ++known_;
      describe(piece_x_, piece_u_, piece_.at0.working_set, sn, cs, v);
      return v;
    }
    ++solves_;
    for (int k = 0; k < qp_.rows; ++k) qp_.b[k] = b0_[k] + sn * bs_[k] + cs * bc_[k];
    if (!warm && !warm_.empty()) warm = &warm_;
    solver_.solve(qp_, warm, sol_, true);
    iterations_ += sol_.iterations;
    last_optimal_ = sol_.status == QpStatus::optimal;
    piece_.ready = false;
    piece_.sn0 = sn;
    piece_.cs0 = cs;
    if (!last_optimal_) {
      if (sol_.status == QpStatus::iteration_limit) ++limits_;
      return v;
    }
    warm_ = sol_.working_set;
    describe(sol_.x, sol_.row_dual, sol_.working_set, sn, cs, v);
    return v;
  }

  int solves() const { return solves_; }
  int known() const { return known_; }
  int iterations() const { return iterations_; }
  int limits() const { return limits_; }

 private:
  // The plug angle's value from the QP's variables x and row multipliers u: P = column_scale x,
  // V(phi) = distance(P), dV/dphi = 2 sum_k u_k db_k/dphi.
  void describe(const std::vector<double>& x, const std::vector<double>& u,
                const std::vector<int>& working_set, double sn, double cs, PhiValue& v) const {
    v.feasible = true;
    v.p.resize(x.size());
    for (std::size_t j = 0; j < x.size(); ++j) v.p[j] = x[j] * column_scale_[j];
    v.value = pb_.distance(v.p.data());
    double dq = 0;
    for (int k = 0; k < qp_.rows; ++k) dq += u[k] * (cs * bs_[k] - sn * bc_[k]);
    v.slope = 2 * dq;
    v.working_set = working_set;
  }

  // The last optimal solve (at phi0) as a function of phi on its working set: b(phi) - b(phi0) =
  // ds bs + dc bc (ds = sin(phi) - sin(phi0), dc = cos(phi) - cos(phi0)), so x(phi) = x0 + ds x_s +
  // dc x_c and the multipliers alike (QpSolver::derivative along bs and along bc), for as long as
  // the working set stays optimal.
  void build_piece() {
    Piece& c = piece_;
    c.at0 = sol_;
    solver_.derivative(qp_, bs_, c.ds);
    solver_.derivative(qp_, bc_, c.dc);
    const int n = qp_.n, m = qp_.rows;
    c.active.assign(static_cast<std::size_t>(m + n), 0);
    for (int w : c.at0.working_set) c.active[w] = 1;
    c.row0.assign(m, 0.0);
    c.row_s.assign(m, 0.0);
    c.row_c.assign(m, 0.0);
    for (int k = qp_.equalities; k < m; ++k) {
      if (c.active[k]) continue;
      const double* a = qp_.a.data() + static_cast<std::size_t>(k) * n;
      for (int j = 0; j < n; ++j) {
        c.row0[k] += a[j] * c.at0.x[j];
        c.row_s[k] += a[j] * c.ds.x[j];
        c.row_c[k] += a[j] * c.dc.x[j];
      }
    }
    c.ready = true;
  }

  // Whether the piece's working set is optimal at phi, by the QP's own tests: every free x_i
  // above its bound to 1e-13 of (1 + |l_i|), every other inequality row held to 1e-12 of
  // (1e-3 + |b_k|) (the QP's scale also counts sum |a_kj x_j|), every multiplier of the working
  // set's inequalities >= 0 (the QP drops the most negative one). Leaves x(phi) in piece_x_ and the
  // row multipliers in piece_u_.
  bool on_piece(double sn, double cs) {
    const Piece& c = piece_;
    const double ds = sn - c.sn0, dc = cs - c.cs0;
    const int n = qp_.n, m = qp_.rows;
    piece_x_.resize(n);
    piece_u_.resize(m);
    for (int i = 0; i < n; ++i) {
      piece_x_[i] = c.at0.x[i] + ds * c.ds.x[i] + dc * c.dc.x[i];
      if (c.active[m + i]) {
        if (!(c.at0.bound_dual[i] + ds * c.ds.bound_dual[i] + dc * c.dc.bound_dual[i] >= 0))
          return false;
      } else if (std::isfinite(qp_.lower[i]) &&
                 !(piece_x_[i] - qp_.lower[i] >= -1e-13 * (1 + std::abs(qp_.lower[i])))) {
        return false;
      }
    }
    for (int k = 0; k < m; ++k) {
      piece_u_[k] = c.at0.row_dual[k] + ds * c.ds.row_dual[k] + dc * c.dc.row_dual[k];
      if (k < qp_.equalities) continue;
      if (c.active[k]) {
        if (!(piece_u_[k] >= 0)) return false;
        continue;
      }
      const double b = b0_[k] + sn * bs_[k] + cs * bc_[k];
      const double row = c.row0[k] + ds * c.row_s[k] + dc * c.row_c[k];
      if (!(row - b >= -1e-12 * (1e-3 + std::abs(b)))) return false;
    }
    return true;
  }

  struct Piece {
    bool ready = false;  // of the last solve, which was optimal
    double sn0 = 0, cs0 = 0;
    QpSolution at0, ds, dc;    // the solve at phi0 and its derivatives along bs and bc
    std::vector<char> active;  // k < rows: row k, rows + i: the bound of x_i in the working set
    std::vector<double> row0, row_s, row_c;  // a_k^T of x0, x_s, x_c (rows off the working set)
  };

  const PlugProblem& pb_;
  const bool pieces_;
  QpProblem qp_;
  std::vector<double> b0_, bs_, bc_;  // b(phi) = b0 + sin(phi) bs + cos(phi) bc
  std::vector<double> column_scale_;  // P_j = column_scale_j x_j
  QpSolver solver_;
  QpSolution sol_;
  bool last_optimal_ = false;
  Piece piece_;
  std::vector<double> piece_x_, piece_u_;
  std::vector<int> warm_;
  int solves_ = 0, known_ = 0, iterations_ = 0, limits_ = 0;
};

const std::vector<int>* warm_of(const PhiValue& v) {
  return v.feasible ? &v.working_set : nullptr;
}

struct LeftFeasibleSet {};

// The minimum of V on [a, b] where V'(a) < 0 (or a infeasible on the left of the feasible set)
// and V'(b) > 0 (or b infeasible): the root of V' or the feasible end it runs into. Where an end is
// infeasible, bisection until both ends are feasible; then the root of V' by TOMS 748 (Alefeld,
// Potra and Shi, ACM TOMS 21, 1995; Boost.Math toms748_solve) to kPhiTol. A root of the slope,
// not a minimiser of the value (Brent's brent_find_minima): near the minimum V differs from V* by
// V'' (phi - phi*)^2 / 2, so a value comparison cannot place phi* closer than sqrt(eps) relative
// (1e-8 rad), while the slope, exact by the envelope theorem, crosses zero to 1e-12.
PhiValue refine(FixedPhiQp& q, PhiValue lo, PhiValue hi) {
  for (int it = 0; it < 200 && hi.phi - lo.phi > kPhiTol && !(lo.feasible && hi.feasible); ++it) {
    const double x = 0.5 * (lo.phi + hi.phi);
    PhiValue v = q.at(x, lo.feasible ? warm_of(lo) : warm_of(hi));
    if (v.feasible && v.slope == 0) return v;
    const bool to_lo = v.feasible ? v.slope < 0 : !lo.feasible;
    (to_lo ? lo : hi) = std::move(v);
  }
  if (lo.feasible && hi.feasible && lo.slope < 0 && hi.slope > 0 && hi.phi - lo.phi > kPhiTol) {
    PhiValue last_lo = lo, last_hi = hi;
    auto slope = [&](double x) {
      PhiValue v = q.at(x, warm_of(x - last_lo.phi < last_hi.phi - x ? last_lo : last_hi));
      if (!v.feasible) throw LeftFeasibleSet{};
      const double s = v.slope;
      (s < 0 ? last_lo : last_hi) = std::move(v);
      return s;
    };
    const auto narrow = [](double x, double y) { return std::abs(y - x) <= kPhiTol; };
    boost::uintmax_t budget = 100;
    try {
      boost::math::tools::toms748_solve(slope, lo.phi, hi.phi, lo.slope, hi.slope, narrow, budget);
      if (last_lo.slope == 0) return last_lo;
      if (last_hi.slope == 0) return last_hi;
    } catch (const LeftFeasibleSet&) {
      // A feasible set with a hole: keep the best bracket found.
    }
    lo = std::move(last_lo);
    hi = std::move(last_hi);
  }
  if (lo.feasible && (!hi.feasible || lo.value <= hi.value)) return lo;
  return hi;
}

// Bisection between a feasible and an infeasible plug angle: the feasible end within kPhiTol.
PhiValue feasible_end(FixedPhiQp& q, PhiValue feasible, double infeasible_phi) {
  while (std::abs(infeasible_phi - feasible.phi) > kPhiTol) {
    const double x = 0.5 * (feasible.phi + infeasible_phi);
    PhiValue v = q.at(x, warm_of(feasible));
    if (v.feasible)
      feasible = std::move(v);
    else
      infeasible_phi = x;
  }
  return feasible;
}

std::vector<PhiValue> scan(FixedPhiQp& q, double a, double b, int points) {
  std::vector<PhiValue> g;
  for (int i = 0; i < points; ++i)
    g.push_back(q.at(i == points - 1 ? b : a + (b - a) * i / (points - 1)));
  return g;
}

// The feasible interval around a narrow feasible set that a grid may miss: the candidate angles
// of the closed forms (isotropic with a uniform or a line push), which lie inside it in the limit
// of little screw friction.
std::optional<PhiValue> closed_form_feasible(FixedPhiQp& q, const CaseSpec& c, double phi_ub) {
  for (PushShape push : {PushShape::uniform, PushShape::line}) {
    const ClosedForm cf = isotropic_coefficients(c.geometry, c.friction, push);
    const auto phi = solve_closed_form(cf.k, cf.m);
    if (!phi || !(*phi > 0) || !(*phi < phi_ub)) continue;
    PhiValue v = q.at(*phi);
    if (v.feasible) return v;
  }
  return std::nullopt;
}

// A feasible plug angle in (0, phi_ub) when a coarse grid found none: grids of 2^k + 1 points
// (k = 5 .. kFineLevels), each new level evaluating only the midpoints of the last, so a feasible
// set down to phi_ub / 2^kFineLevels wide is found (bounds and least squares then bisect its ends).
std::optional<PhiValue> scan_feasible(FixedPhiQp& q, double phi_ub) {
  for (int level = 5; level <= kFineLevels; ++level) {
    const int cells = 1 << level;
    for (int i = 1; i < cells; i += 2) {
      PhiValue v = q.at(phi_ub * i / cells);
      if (v.feasible) return v;
    }
  }
  return std::nullopt;
}

// Every grid point that is a local minimum refined (an unevaluated phi_UB counts as infeasible,
// V = +inf); the lowest of them.
std::optional<PhiValue> lowest_local_minimum(FixedPhiQp& q, const std::vector<PhiValue>& grid) {
  std::optional<PhiValue> best;
  const int n = static_cast<int>(grid.size());
  for (int i = 0; i < n; ++i) {
    const PhiValue& v = grid[i];
    if (!v.feasible) continue;
    if ((i > 0 && grid[i - 1].value < v.value) || (i + 1 < n && grid[i + 1].value < v.value))
      continue;
    PhiValue m;
    if (v.slope < 0)
      m = i + 1 < n ? refine(q, v, grid[i + 1]) : v;
    else if (v.slope > 0)
      m = i > 0 ? refine(q, grid[i - 1], v) : v;
    else
      m = v;
    if (!best || m.value < best->value) best = std::move(m);
  }
  return best;
}

std::string qp_summary(const FixedPhiQp& q) {
  return fmt::format(
      "QP (Goldfarb-Idnani): {} fixed-phi_b solves, {} active-set iterations, {} plug angles on "
      "the working set of a neighbour",
      q.solves(), q.iterations(), q.known());
}

}  // namespace

void solve_least_squares_qp(const CaseSpec& c, SolveResult& r) {
  r.solver.name = "qp";
  const double phi_ub = phi_upper_bound_rad(c.geometry, c.friction);
  if (auto why = stick_reason(c, phi_ub)) return set_stick(r, *why);
  const PressureProfiles prior = case_prior(c);
  const PlugProblem pb(c.geometry, c.friction, c.model.nodes, prior);
  FixedPhiQp q(pb, pb.corrected_rows(), FixedPhiQp::Evaluation::pieces);
  const std::string what =
      fmt::format("least squares to a {} prior, N = {}",
                  c.model.prior_path.empty() ? "uniform" : "measured", c.model.nodes);
  // The grid without its last point phi_UB: the closed-form bound is attained by a push
  // concentrated at one radius, which nodal pressures cannot represent, so phi_UB is nearly always
  // infeasible, and proving that costs the QP as many iterations as the rest of the grid.
  std::vector<PhiValue> grid = scan(q, 0.0, phi_ub * (kGrid - 2) / (kGrid - 1), kGrid - 1);
  bool last_known = false;  // grid.back() is phi_UB
  int feasible = 0;
  for (const auto& v : grid) feasible += v.feasible;
  if (feasible < 2) {
    // A feasible set narrower than the grid: find it from a feasible point and grid it instead.
    std::optional<PhiValue> seed;
    for (const auto& v : grid)
      if (v.feasible) seed = v;
    if (!seed) seed = closed_form_feasible(q, c, phi_ub);
    if (!seed) seed = scan_feasible(q, phi_ub);
    if (!seed) {
      r.solver.iterations = q.iterations();
      r.solver.message = qp_summary(q);
      return set_stick(r, what + ": " + kNoFeasibleField);
    }
    const double step = phi_ub / (kGrid - 1);
    const PhiValue lo = feasible_end(q, *seed, std::max(0.0, seed->phi - step));
    const PhiValue hi = feasible_end(q, *seed, std::min(phi_ub, seed->phi + step));
    grid = scan(q, lo.phi, hi.phi, kGrid);
    grid.front() = lo;
    grid.back() = hi;
    last_known = true;
  }
  // Where V still falls at the last interior point, phi_UB closes the grid, presumed infeasible
  // (V = +inf) until the refinement towards it reaches it: then it is solved, and where it is
  // feasible after all the grid is refined again with its value.
  std::optional<PhiValue> best;
  if (!last_known && grid.back().feasible && grid.back().slope < 0) {
    PhiValue presumed;
    presumed.phi = phi_ub;
    grid.push_back(presumed);
    best = lowest_local_minimum(q, grid);
    if (best && best->phi >= phi_ub - kPhiTol) {
      grid.back() = q.at(phi_ub);
      if (grid.back().feasible) best = lowest_local_minimum(q, grid);
    }
  } else {
    best = lowest_local_minimum(q, grid);
  }
  r.solver.iterations = q.iterations();
  r.solver.message = qp_summary(q);
  if (!best || q.limits() > 0) {
    r.status = Status::failed;
    r.message = what + ": the QP reached its iteration limit";
    return;
  }
  fill_from_pressures(c, pb, best->phi, best->p.data(), BalanceForm::corrected, r);
  if (r.phi_b_rad < kStickPhiRad) {
    set_stick(r, fmt::format("{}: the feasible field closest to the prior has phi_b = 0: the "
                             "closure predicts sticking (feasible phi_b reach {:.4g} deg)",
                             what, phi_ub * kDeg));
    return;
  }
  r.status = Status::converged;
  r.message = what;
}

void solve_bounds_qp(const CaseSpec& c, SolveResult& r) {
  r.solver.name = "qp";
  const double phi_ub = phi_upper_bound_rad(c.geometry, c.friction);
  PhiBounds b;
  r.bounds = b;
  if (auto why = stick_reason(c, phi_ub)) return set_stick(r, *why);
  const PressureProfiles prior =
      graded_uniform_prior(c.geometry, c.model.nodes, bound_radius_m(c.geometry, c.friction));
  const PlugProblem pb(c.geometry, c.friction, c.model.nodes, prior);
  FixedPhiQp q(pb, pb.corrected_rows(), FixedPhiQp::Evaluation::every_angle,
               std::max(1.0, c.friction.barrel));
  std::vector<PhiValue> grid = scan(q, 0.0, phi_ub, kGrid);
  int first = -1, last = -1;
  for (int i = 0; i < kGrid; ++i)
    if (grid[i].feasible) {
      if (first < 0) first = i;
      last = i;
    }
  PhiValue lo, hi;
  const double step = phi_ub / (kGrid - 1);
  if (first < 0) {
    std::optional<PhiValue> seed = closed_form_feasible(q, c, phi_ub);
    if (!seed) seed = scan_feasible(q, phi_ub);
    if (!seed) {
      r.solver.iterations = q.iterations();
      r.solver.message = qp_summary(q);
      return set_stick(r, kNoFeasibleField);
    }
    lo = feasible_end(q, *seed, std::max(0.0, seed->phi - step));
    hi = feasible_end(q, *seed, std::min(phi_ub, seed->phi + step));
  } else {
    lo = first == 0 ? grid[0] : feasible_end(q, grid[first], grid[first - 1].phi);
    hi = last == kGrid - 1 ? grid[last] : feasible_end(q, grid[last], grid[last + 1].phi);
  }
  r.solver.iterations = q.iterations();
  r.solver.message = qp_summary(q);
  if (q.limits() > 0) {
    r.status = Status::failed;
    r.message = "bounds: the QP reached its iteration limit";
    return;
  }
  b.phi_b_min_rad = lo.phi < kStickPhiRad ? 0.0 : lo.phi;
  fill_from_pressures(c, pb, std::min(hi.phi, phi_ub), hi.p.data(), BalanceForm::corrected, r);
  b.phi_b_max_rad = r.phi_b_rad;
  set_discharge_envelope(c, b);
  r.bounds = b;
  if (b.phi_b_max_rad < kStickPhiRad)
    return set_stick(r, "the feasible set has phi_b = 0 only (stick)");
  r.status = Status::converged;
  r.message = fmt::format(
      "feasible phi_b in [{:.4f}, {:.4f}] deg (N = {}); closed-form upper bound {:.4f} deg; "
      "phi_b reported is the upper end",
      b.phi_b_min_rad * kDeg, b.phi_b_max_rad * kDeg, c.model.nodes, phi_ub * kDeg);
}

}  // namespace screwflow::model
