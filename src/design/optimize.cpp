// Design optimisation: a derivative-free global stage (a bracketing grid, or DIRECT-L), then a local
// polish (BOBYQA, or COBYLA when there are constraints) inside the bracket it found. The problem (a
// design point -> a solve -> objective and constraints) is here; NLopt is reached only through the
// adapter of screwflow/design/minimize.hpp.
//
// Why two stages: the objective is smooth where the plug slides but has a kink at stick onset
// (Q -> 0 with a jump in dQ/dx) and is flat zero beyond it, where a local method alone can stall or
// be drawn to a bound. The global stage locates the basin of the best point; the polish then
// converges to the optimum of a locally smooth function.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"
#include "screwflow/design/minimize.hpp"
#include "solve_all.hpp"

namespace screwflow::design {

const char* to_string(Objective o) {
  switch (o) {
    case Objective::discharge:
      return "discharge";
    case Objective::efficiency:
      return "efficiency";
    case Objective::specific_energy:
      return "specific-energy";
    case Objective::power:
      return "power";
  }
  return "?";
}

Objective parse_objective(const std::string& s) {
  if (s == "discharge") return Objective::discharge;
  if (s == "efficiency") return Objective::efficiency;
  if (s == "specific-energy" || s == "specific_energy") return Objective::specific_energy;
  if (s == "power") return Objective::power;
  throw InputError("(command line)", "--objective", s,
                   "must be one of discharge, efficiency, specific-energy, power");
}

namespace {

using Clock = std::chrono::steady_clock;

// One model solve at a design point, reduced to what the optimiser needs.
struct Evaluation {
  bool usable = false;
  double value = 0.0;  // the quantity maximised: Q, Q / P (efficiency, specific energy), or 1 / P
                       // at the target capacity (power)
  double discharge = 0.0;  // bulk, m^3/s
  double power = 0.0;      // W, or W/Pa without a barrel pressure
  double violation = 0.0;  // sum of relative constraint violations, >= 0
};

class Problem {
 public:
  Problem(const CaseSpec& base, const OptimizeOptions& o) : base_(base), o_(o) {
    for (const auto& v : o.variables) keys_.push_back(canonical_key(v.key));
  }
  std::size_t size() const { return keys_.size(); }

  CaseSpec case_at(const double* x) const {
    CaseSpec c = base_;
    std::vector<Assignment> a;
    for (std::size_t i = 0; i < keys_.size(); ++i) a.emplace_back(keys_[i], x[i]);
    set_parameters(c, a);
    return c;
  }

  double power_of(const SolveResult& r) const {
    return r.power_w ? *r.power_w : r.power_per_pressure_m3_s;
  }

  // Objective::power: the drive power omega n T P / eta of n = L / p pitches; per metre of screw
  // (n = 1 / p) without operation.length, per unit barrel pressure without a pressure.
  double drive_power_of(const CaseSpec& c, const SolveResult& r) const {
    if (r.drive_power_w) return *r.drive_power_w;
    const double n = (c.operation.length_m ? *c.operation.length_m : 1.0) / c.geometry.pitch_m;
    return power_of(r) * n / c.operation.drive_efficiency;
  }

  // The solve at a design point: at the case's speed or, with a target capacity, at the speed that
  // delivers it (solve_for_capacity), to which c is set. A capacity that cannot be met makes the
  // point unusable (status failed, the reason in the message).
  SolveResult run(CaseSpec& c) const {
    if (!o_.target_capacity) return solve(c);
    CapacitySolve cs = solve_for_capacity(c, *o_.target_capacity, o_.target_volumetric);
    if (!cs.met) {
      cs.result.status = Status::failed;
      cs.result.message = cs.message;
    }
    c = std::move(cs.spec);
    return std::move(cs.result);
  }

  // Thread-safe: touches only copies and an atomic counter. A failed or throwing solve is an
  // unusable point: value 0 (the worst, every value is >= 0) and every constraint violated.
  Evaluation evaluate(const double* x) const {
    ++evaluations_;
    try {
      CaseSpec c = case_at(x);
      const SolveResult r = run(c);
      return score(c, r);
    } catch (const std::exception&) {
      return unusable();
    }
  }

  Evaluation unusable() const {
    Evaluation e;
    e.violation = constraint_count();
    return e;
  }

  Evaluation score(const CaseSpec& c, const SolveResult& r) const {
    if (!r.usable()) return unusable();
    Evaluation e;
    e.usable = true;
    e.discharge = r.discharge.bulk_m3_s;
    e.power = power_of(r);
    if (o_.objective == Objective::power) {
      const double pw = drive_power_of(c, r);
      e.value = pw > 0 ? 1.0 / pw : 0.0;
    } else {
      e.value = o_.objective == Objective::discharge ? e.discharge
                                                     : (e.power > 0 ? e.discharge / e.power : 0.0);
    }
    e.violation = std::max(0.0, power_constraint(e)) + std::max(0.0, discharge_constraint(e));
    return e;
  }

  void count_evaluations(int n) const { evaluations_ += n; }

  // c(x) <= 0 forms, relative to the bound.
  double power_constraint(const Evaluation& e) const {
    if (!o_.max_power_w) return 0.0;
    return e.usable ? (e.power - *o_.max_power_w) / *o_.max_power_w : 1.0;
  }
  double discharge_constraint(const Evaluation& e) const {
    if (!o_.min_discharge_m3_s) return 0.0;
    return e.usable ? (*o_.min_discharge_m3_s - e.discharge) / *o_.min_discharge_m3_s : 1.0;
  }
  double constraint_count() const {
    return (o_.max_power_w ? 1.0 : 0.0) + (o_.min_discharge_m3_s ? 1.0 : 0.0);
  }
  bool feasible(const Evaluation& e) const { return e.violation <= o_.constraint_tol_rel; }
  bool constrained() const { return constraint_count() > 0; }
  int evaluations() const { return evaluations_.load(); }

 private:
  const CaseSpec& base_;
  const OptimizeOptions& o_;
  std::vector<std::string> keys_;
  mutable std::atomic<int> evaluations_{0};
};

// The best point seen so far: feasible beats infeasible; among feasible the larger value, among
// infeasible the smaller violation. Ties keep the earlier point (deterministic).
struct Incumbent {
  std::vector<double> x;
  Evaluation e;
  bool has = false;
  void offer(const Problem& p, const double* xs, const Evaluation& ev) {
    bool better = !has;
    if (has) {
      const bool f_new = p.feasible(ev), f_old = p.feasible(e);
      if (f_new != f_old)
        better = f_new;
      else if (f_new)
        better = ev.value > e.value;
      else
        better = ev.violation < e.violation;
    }
    if (better) {
      x.assign(xs, xs + p.size());
      e = ev;
      has = true;
    }
  }
};

// The functions the minimiser sees. COBYLA asks for the objective and the constraints at the same
// x: the last evaluation is cached so each x costs one model solve.
struct Local {
  const Problem* p = nullptr;
  Incumbent* best = nullptr;
  double scale = 1.0;      // objective scale (|best value| of the global stage)
  bool penalised = false;  // DIRECT: constraints as a penalty instead of constraints
  std::vector<double> last_x;
  Evaluation last;
  const Evaluation& at(const double* x) {
    const std::size_t n = p->size();
    if (last_x.size() != n || !std::equal(last_x.begin(), last_x.end(), x)) {
      last = p->evaluate(x);
      last_x.assign(x, x + n);
      best->offer(*p, x, last);
    }
    return last;
  }
  // Minimised: -value / scale (+ 1 + violation, penalised, where a constraint is violated).
  double objective(const double* x) {
    const Evaluation& e = at(x);
    const double f = -e.value / scale;
    return penalised && e.violation > 0 ? f + 1.0 + e.violation : f;
  }
  double power(const double* x) { return p->power_constraint(at(x)); }
  double discharge(const double* x) { return p->discharge_constraint(at(x)); }
};

void check_options(const CaseSpec& base, const OptimizeOptions& o) {
  const std::string cl = "(command line)";
  if (o.variables.empty()) throw InputError(cl, "--vary", "(none)", "needs at least one variable");
  std::vector<std::string> seen;
  for (const auto& v : o.variables) {
    const std::string k = canonical_key(v.key);
    if (std::find(seen.begin(), seen.end(), k) != seen.end())
      throw InputError(cl, "--vary", v.key, "is given twice");
    seen.push_back(k);
    if (!(std::isfinite(v.lower) && std::isfinite(v.upper) && v.lower < v.upper))
      throw InputError(cl, "--bounds", fmt::format("{}={},{}", v.key, v.lower, v.upper),
                       "needs finite bounds with lower < upper");
  }
  if (o.grid_points != 0 && o.grid_points < 3)
    throw InputError(cl, "--grid-points", std::to_string(o.grid_points), "must be >= 3 (0: auto)");
  // The grid has at least 3 values a variable, all built and solved at once: 13 variables were
  // 1.6 million points and std::bad_alloc (or the machine's memory). 3^n points may be at most a
  // sweep's kMaxSweepPoints (n <= 10 for 1e5).
  std::size_t max_grid_variables = 0;
  for (double points = 3; points <= kMaxSweepPoints; points *= 3) ++max_grid_variables;
  if (o.global == GlobalStage::grid && o.variables.size() > max_grid_variables)
    throw InputError(cl, "--vary", fmt::format("{} variables", o.variables.size()),
                     fmt::format("the grid stage takes at most {} (at least 3^n points, at most "
                                 "{:.0f} as in a sweep); use --global direct",
                                 max_grid_variables, kMaxSweepPoints));
  if (o.max_evaluations < 1)
    throw InputError(cl, "--max-evaluations", std::to_string(o.max_evaluations), "must be >= 1");
  if (o.direct_evaluations < 10)
    throw InputError(cl, "--direct-evaluations", std::to_string(o.direct_evaluations),
                     "must be >= 10");
  if (!(o.xtol_rel >= 0) || !std::isfinite(o.xtol_rel))
    throw InputError(cl, "--xtol", fmt::format("{}", o.xtol_rel),
                     "must be a finite number > 0 (0: auto)");
  if (o.max_power_w) {
    if (!(*o.max_power_w > 0) || !std::isfinite(*o.max_power_w))
      throw InputError(cl, "--max-power", fmt::format("{}", *o.max_power_w),
                       "must be a finite number > 0 (W)");
    if (!base.operation.barrel_pressure_pa)
      throw InputError(base.source, "operation.barrel_pressure", "(missing)",
                       "is needed by --max-power: power in W scales with the barrel pressure");
  }
  if (o.min_discharge_m3_s &&
      (!(*o.min_discharge_m3_s > 0) || !std::isfinite(*o.min_discharge_m3_s)))
    throw InputError(cl, "--min-discharge", fmt::format("{}", *o.min_discharge_m3_s),
                     "must be a finite number > 0 (m^3/s)");
  if (o.objective == Objective::power && !o.target_capacity)
    throw InputError(cl, "--objective", "power",
                     "needs --target-capacity: the drive power is minimised at a given capacity");
  if (o.target_capacity) {
    if (o.objective != Objective::power)
      throw InputError(cl, "--objective", to_string(o.objective),
                       "must be power with --target-capacity (the discharge is fixed there, and "
                       "efficiency and specific energy are then the drive power over a constant)");
    if (!(*o.target_capacity > 0) || !std::isfinite(*o.target_capacity))
      throw InputError(cl, "--target-capacity", fmt::format("{}", *o.target_capacity),
                       "must be a finite number > 0");
  }
}

std::string objective_unit(Objective o, bool have_pressure, bool have_length) {
  switch (o) {
    case Objective::power:
      return have_pressure ? (have_length ? "W" : "W/m") : (have_length ? "W/Pa" : "W/(m Pa)");
    case Objective::discharge:
      return "m^3/s";
    case Objective::efficiency:
      return have_pressure ? "m^3/J" : "m^3 Pa/J";
    case Objective::specific_energy:
      return have_pressure ? "J/kg" : "J/(kg Pa)";
  }
  return "";
}

}  // namespace

OptimizeResult optimize(const CaseSpec& base, const OptimizeOptions& o) {
  const auto t0 = Clock::now();
  check_options(base, o);
  const Problem p(base, o);
  const std::size_t n = p.size();
  std::vector<double> lb(n), ub(n);
  for (std::size_t i = 0; i < n; ++i) {
    lb[i] = o.variables[i].lower;
    ub[i] = o.variables[i].upper;
  }
  // Bad input surfaces here, before any search: both corners must make a valid case, and the
  // base case must be solvable in principle (solve() rejects e.g. all-zero friction).
  (void)p.case_at(ub.data());
  (void)solve(p.case_at(lb.data()));

  // Numerical closures cost 1e2 (QP) to 1e4 (Ipopt) times a closed form: a coarser grid and a
  // looser polish.
  const bool expensive = detail::solve_is_numerical(base);
  OptimizeResult out;
  Incumbent best;
  std::vector<double> lo(n), hi(n), x0(n);

  if (o.global == GlobalStage::grid) {
    // Bracketing sweep: a regular grid, solved in parallel; the best point and its neighbour
    // cells bracket the optimum.
    int g = o.grid_points > 0 ? o.grid_points : (expensive ? 21 : 41);
    while (g > 3 && std::pow(static_cast<double>(g), static_cast<double>(n)) > 441.0) --g;
    long total = 1;
    for (std::size_t i = 0; i < n; ++i) total *= g;
    std::vector<std::vector<double>> xs(static_cast<std::size_t>(total), std::vector<double>(n));
    for (long k = 0; k < total; ++k) {
      long rem = k;
      for (std::size_t i = 0; i < n; ++i) {
        const long j = rem % g;
        rem /= g;
        xs[static_cast<std::size_t>(k)][i] =
            j == g - 1 ? ub[i] : lb[i] + (ub[i] - lb[i]) * static_cast<double>(j) / (g - 1);
      }
    }
    // Solved together, in parallel (solve_all).
    std::vector<CaseSpec> cases(xs.size());
    std::vector<bool> valid(xs.size(), true);
    for (std::size_t k = 0; k < xs.size(); ++k) {
      try {
        cases[k] = p.case_at(xs[k].data());
      } catch (const std::exception&) {
        valid[k] = false;
      }
    }
    std::vector<CaseSpec*> todo;
    for (std::size_t k = 0; k < xs.size(); ++k)
      if (valid[k]) todo.push_back(&cases[k]);
    std::vector<std::exception_ptr> errors;
    // At a target capacity each case is set to the speed that delivers it.
    const std::vector<SolveResult> results =
        detail::solve_all(todo, errors, [&p](CaseSpec& c) { return p.run(c); });
    p.count_evaluations(static_cast<int>(todo.size()));
    std::vector<Evaluation> es(xs.size());
    for (std::size_t k = 0, j = 0; k < xs.size(); ++k) {
      if (!valid[k]) {
        es[k] = p.unusable();
        continue;
      }
      es[k] = errors[j] ? p.unusable() : p.score(cases[k], results[j]);
      ++j;
    }
    for (std::size_t k = 0; k < xs.size(); ++k) best.offer(p, xs[k].data(), es[k]);
    for (std::size_t i = 0; i < n; ++i) {
      const double step = (ub[i] - lb[i]) / (g - 1);
      lo[i] = std::max(lb[i], best.x[i] - step);
      hi[i] = std::min(ub[i], best.x[i] + step);
    }
    std::string grid = std::to_string(g);
    for (std::size_t i = 1; i < n; ++i) grid += "x" + std::to_string(g);
    out.algorithm = "grid(" + grid + ")";
  } else {
    Local ctx;
    ctx.p = &p;
    ctx.best = &best;
    ctx.penalised = p.constrained();
    std::vector<double> mid(n);
    for (std::size_t i = 0; i < n; ++i) mid[i] = 0.5 * (lb[i] + ub[i]);
    const Evaluation e_mid = ctx.at(mid.data());
    ctx.scale = e_mid.value > 0 ? e_mid.value : 1.0;
    MinimizeSettings ds;
    ds.algorithm = MinimizeAlgorithm::direct_l;
    ds.lower = lb;
    ds.upper = ub;
    ds.max_evaluations = o.direct_evaluations;
    // The incumbent keeps the best point whatever the search says.
    (void)minimize([&ctx](const double* x) { return ctx.objective(x); }, mid, ds);
    for (std::size_t i = 0; i < n; ++i) {
      const double half = (ub[i] - lb[i]) / 27.0;  // DIRECT-L has refined well below this
      lo[i] = std::max(lb[i], best.x[i] - half);
      hi[i] = std::min(ub[i], best.x[i] + half);
    }
    out.algorithm = "NLopt GN_DIRECT_L(" + std::to_string(o.direct_evaluations) + ")";
  }
  out.global_evaluations = p.evaluations();

  // Local polish inside the bracket.
  Local ctx;
  ctx.p = &p;
  ctx.best = &best;
  ctx.scale = best.e.value > 0 ? best.e.value : 1.0;
  x0 = best.x;
  std::vector<double> step(n);
  for (std::size_t i = 0; i < n; ++i) step[i] = std::max(0.25 * (hi[i] - lo[i]), 1e-12);
  MinimizeSettings ls;
  ls.algorithm = p.constrained() ? MinimizeAlgorithm::cobyla : MinimizeAlgorithm::bobyqa;
  ls.lower = lo;
  ls.upper = hi;
  if (o.max_power_w) ls.constraints.push_back([&ctx](const double* x) { return ctx.power(x); });
  if (o.min_discharge_m3_s)
    ls.constraints.push_back([&ctx](const double* x) { return ctx.discharge(x); });
  ls.constraint_tol = o.constraint_tol_rel;
  ls.xtol_rel = o.xtol_rel > 0 ? o.xtol_rel : (expensive ? 1e-7 : 1e-11);
  ls.max_evaluations = o.max_evaluations;
  ls.initial_step = step;
  const MinimizeResult lr = minimize([&ctx](const double* x) { return ctx.objective(x); }, x0, ls);
  out.algorithm += std::string(" + NLopt ") + to_string(ls.algorithm);
  out.stopping_reason = lr.stopping_reason;

  // Report the best point seen (for BOBYQA this is NLopt's own answer; for COBYLA the best
  // feasible one), re-solved for its full result.
  for (std::size_t i = 0; i < n; ++i) out.optimum.emplace_back(o.variables[i].key, best.x[i]);
  out.best_case = p.case_at(best.x.data());
  out.best = p.run(out.best_case);
  out.evaluations = p.evaluations() + 1;
  const bool have_p = base.operation.barrel_pressure_pa || base.operation.inlet_head_m;
  out.objective_unit = objective_unit(o.objective, have_p, base.operation.length_m.has_value());
  const double q = out.best.discharge.bulk_m3_s, pw = p.power_of(out.best);
  switch (o.objective) {
    case Objective::discharge:
      out.objective = q;
      break;
    case Objective::efficiency:
      out.objective = pw > 0 ? q / pw : 0.0;
      break;
    case Objective::specific_energy: {
      const double mass = out.best.discharge.mass_kg_s;
      out.objective = mass > 0 ? pw / mass : std::numeric_limits<double>::infinity();
      break;
    }
    case Objective::power:
      out.objective = p.drive_power_of(out.best_case, out.best);
      break;
  }
  if (!best.e.usable) {
    out.status = Status::failed;
    out.message = "no design point could be solved: " + out.best.message;
  } else if (!p.feasible(best.e)) {
    out.status = Status::infeasible;
    out.message = fmt::format(
        "no evaluated design satisfies the constraints (least violation {:.3g}, relative)",
        best.e.violation);
  } else if (!(best.e.value > 0)) {
    out.status = Status::stick;
    out.message = "every evaluated design sticks (zero discharge)";
  } else {
    out.status = Status::converged;
    out.message = !lr.ok() ? "the local stage stopped with an error (" + lr.message +
                                 "); the best point found is reported"
                           : "optimum found";
  }
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace screwflow::design
