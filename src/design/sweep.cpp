// Parameter sweeps: build and validate every point, then solve them in parallel (OpenMP).

#include <cstdlib>
#include <exception>
#include <string>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"
#include "solve_all.hpp"

namespace screwflow::design {

std::vector<double> SweepAxis::values() const {
  std::vector<double> v;
  if (points < 1) return v;
  if (points == 1) return {from};
  v.reserve(static_cast<std::size_t>(points));
  for (int i = 0; i < points; ++i) {
    // Rounded to 15 significant digits, so a grid with a decimal step gives the decimal values
    // (1.6, not 1.5999999999999999) and `solve --set key=1.6` re-solves exactly the same point.
    // The end points are exact.
    const double t = static_cast<double>(i) / (points - 1);
    const double raw = i == points - 1 ? to : from + t * (to - from);
    // strtod, not stod: a subnormal value (1e-310) is a value, not an error.
    v.push_back(std::strtod(fmt::format("{:.15g}", raw).c_str(), nullptr));
  }
  return v;
}

void check_sweep_size(double points, const std::string& source, const std::string& option) {
  if (!(points <= kMaxSweepPoints))
    throw InputError(source, option, fmt::format("{:.0f} points in all", points),
                     fmt::format("a sweep has at most {:.0f} points (closures x --points x "
                                 "--points2)",
                                 kMaxSweepPoints));
}

namespace {
void check_axis(const SweepAxis& a, const char* option) {
  if (a.points < 1 || a.points > kMaxSweepPoints)
    throw InputError("(command line)", option, std::to_string(a.points),
                     fmt::format("the number of points must be in [1, {:.0f}]", kMaxSweepPoints));
  canonical_key(a.key);
}
}  // namespace

std::vector<SweepPoint> run_sweep(const CaseSpec& base, const SweepSpec& spec) {
  check_axis(spec.param, "--points");
  if (spec.param2) check_axis(*spec.param2, "--points2");
  const std::vector<Closure> closures =
      spec.closures.empty() ? std::vector<Closure>{base.model.closure} : spec.closures;
  // Every point is built and its result kept before the table is written, about 15 kB each
  // (1e5 points: 1.5 GB): 100000 x 100000 points were std::bad_alloc, or the machine's memory.
  const double total = static_cast<double>(closures.size()) * spec.param.points *
                       (spec.param2 ? spec.param2->points : 1);
  check_sweep_size(total, "(command line)", spec.param2 ? "--points2" : "--points");
  const std::vector<double> v1 = spec.param.values();
  const std::vector<double> v2 = spec.param2 ? spec.param2->values() : std::vector<double>{0.0};
  const std::string k1 = canonical_key(spec.param.key);
  const std::string k2 = spec.param2 ? canonical_key(spec.param2->key) : std::string();
  if (spec.param2 && k1 == k2)
    throw InputError("(command line)", "--param2", k2, "must differ from --param");

  // Build and validate every point first: bad input solves nothing.
  std::vector<SweepPoint> points;
  points.reserve(closures.size() * v1.size() * v2.size());
  for (Closure cl : closures)
    for (double b : v2)
      for (double a : v1) {
        SweepPoint p;
        p.closure = cl;
        p.values.emplace_back(k1, a);
        if (spec.param2) p.values.emplace_back(k2, b);
        p.spec = base;
        p.spec.model.closure = cl;
        set_parameters(p.spec, p.values);
        points.push_back(std::move(p));
      }

  std::vector<const CaseSpec*> cases;
  for (const auto& p : points) cases.push_back(&p.spec);
  std::vector<std::exception_ptr> errors;
  std::vector<SolveResult> results = detail::solve_all(cases, errors);
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  for (std::size_t i = 0; i < points.size(); ++i) points[i].result = std::move(results[i]);
  return points;
}

}  // namespace screwflow::design
