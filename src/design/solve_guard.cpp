// solve() behind a mutex for the closures that reach MUMPS through Ipopt (see design.hpp).

#include <mutex>

#include "screwflow/design.hpp"

namespace screwflow::design {

namespace {
bool uses_ipopt(const CaseSpec& c) {
  switch (c.model.closure) {
    case Closure::least_squares:
    case Closure::bounds:
    case Closure::paper:
      return true;
    default:
      return false;
  }
}
}  // namespace

SolveResult solve_thread_safe(const CaseSpec& c) {
  if (!uses_ipopt(c)) return solve(c);
  static std::mutex ipopt_mutex;
  const std::lock_guard<std::mutex> lock(ipopt_mutex);
  return solve(c);
}

}  // namespace screwflow::design
