#include "screwflow/core/slip_limit_curve.hpp"

#include <cmath>

namespace screwflow {

SlipLimitCheck SlipLimitCurve::check() const {
  if (ratio.size() != slip_limit.size()) return {SlipLimitRule::equal_lengths, 0};
  for (std::size_t i = 0; i < ratio.size(); ++i) {
    if (!std::isfinite(ratio[i])) return {SlipLimitRule::finite_ratio, i};
    if (i > 0 && !(ratio[i] > ratio[i - 1])) return {SlipLimitRule::increasing_ratio, i};
    if (!(slip_limit[i] >= 0 && std::isfinite(slip_limit[i])))
      return {SlipLimitRule::valid_slip_limit, i};
  }
  return {};
}

}  // namespace screwflow
