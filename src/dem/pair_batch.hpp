#pragma once
// The batch of touching pairs that System::pair_forces hands to the contact kernel
// (pair_kernel.hpp), and the wall margins of the part's slots (System::finish_forces), both kept
// per part so that each part writes only its own.

#include <vector>

#include "wall_margin.hpp"

namespace screwflow::dem {

// Touching pairs (i, j) of one thread, at most kSize: list entry k, slots i and j, separation
// x_i - x_j (m, periodic image), radii R_i and R_j (m), v_i - v_j (m/s), R_i w_i
// + R_j w_j (m/s), the tangential history (m, updated in place); out: the force on i (N) and
// n x f (N), n = (x_i - x_j) / |x_i - x_j|.
struct PairBatch {
  static constexpr int kSize = 64;
  int k[kSize], i[kSize], j[kSize];
  double dx[kSize], dy[kSize], dz[kSize], ri[kSize], rj[kSize];
  double dv0[kSize], dv1[kSize], dv2[kSize], ws0[kSize], ws1[kSize], ws2[kSize];
  double h0[kSize], h1[kSize], h2[kSize];
  double f0[kSize], f1[kSize], f2[kSize], t0[kSize], t1[kSize], t2[kSize];
  // Wall margins of slots wall_first .. wall_first + wall.size() - 1 (the part's range when last
  // used; reset when the range changes).
  int wall_first = -1;
  std::vector<WallMargin> wall;
};

}  // namespace screwflow::dem
