#pragma once
// The Ipopt-backed closures (least_squares.cpp, bounds.cpp, paper.cpp). Each fills phi_b, status,
// message, moments, profiles, residuals and solver of r; solve.cpp fills the rest.

#include "screwflow/case.hpp"
#include "screwflow/solve.hpp"

namespace screwflow::model {

void solve_least_squares(const CaseSpec& c, SolveResult& r);
void solve_bounds(const CaseSpec& c, SolveResult& r);
void solve_paper(const CaseSpec& c, SolveResult& r);

}  // namespace screwflow::model
