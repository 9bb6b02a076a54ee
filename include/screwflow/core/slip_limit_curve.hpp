#pragma once
// A wall layer's slip limit f (wall shear / wall normal stress at steady slip, dimensionless)
// against one variable x of the wall layer: the lateral stress ratio K = sigma_ss / sigma_nn
// (dimensionless), or the in-plane strain rate along the slip over the slip speed,
// E = (s_hat.D.s_hat) d_p / |s| (dimensionless, compression negative); docs/sheared.md section 3.
// The table (x_i, f_i) is read from a case's [material] *_slip_limit keys or from a rheology
// table's [[particles.wall]] arrays (the case module) and used by the sheared model, which
// interpolates it linearly with its kinks rounded and holds it at its end values outside (one
// point: a constant). Empty: no wall-layer law.

#include <cstddef>
#include <vector>

namespace screwflow {

// The rules of a valid curve, in the order SlipLimitCurve::check() tries them (the length rule
// first, then point by point).
enum class SlipLimitRule {
  none,              // the curve is valid
  equal_lengths,     // as many slip limits as ratios
  finite_ratio,      // ratio[index] finite
  increasing_ratio,  // ratio[index] > ratio[index - 1]
  valid_slip_limit,  // slip_limit[index] >= 0 and finite
};

// The first rule a curve breaks, and the point that breaks it (0 for equal_lengths).
struct SlipLimitCheck {
  SlipLimitRule broken = SlipLimitRule::none;
  std::size_t index = 0;
  bool ok() const { return broken == SlipLimitRule::none; }
};

struct SlipLimitCurve {
  std::vector<double> ratio;       // x_i: K or E, strictly increasing
  std::vector<double> slip_limit;  // f_i >= 0
  bool empty() const { return ratio.empty(); }
  // The first broken rule; each reader words it for its own source (file, key, value).
  SlipLimitCheck check() const;
};

}  // namespace screwflow
