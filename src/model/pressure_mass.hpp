#pragma once
// Mass matrices of the hat-function basis, M_ij = int w(x) phi_i phi_j dx (tridiagonal), for the
// area-weighted L2 objective of the least-squares closure.

#include <functional>
#include <vector>

namespace screwflow::model {

struct TridiagonalMass {
  std::vector<double> diag;  // M_ii
  std::vector<double> off;   // M_{i+1,i}, size n - 1
};

// 5-point Gauss-Legendre per element: exact for polynomial w of degree <= 7.
TridiagonalMass hat_mass_matrix(const std::vector<double>& nodes,
                                const std::function<double(double)>& w);

}  // namespace screwflow::model
