// The rules of a slip-limit curve (screwflow/core/slip_limit_curve.hpp), each broken alone, and the
// order they are tried in.

#include <catch2/catch.hpp>

#include <limits>
#include <utility>
#include <vector>

#include "screwflow/core/slip_limit_curve.hpp"

using namespace screwflow;

namespace {

SlipLimitCheck check(std::vector<double> ratio, std::vector<double> slip_limit) {
  SlipLimitCurve c;
  c.ratio = std::move(ratio);
  c.slip_limit = std::move(slip_limit);
  return c.check();
}

}  // namespace

TEST_CASE("A slip-limit curve names the first rule it breaks and where", "[core][slip_limit]") {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SECTION("valid curves: empty, one point (a constant), increasing ratios with f >= 0") {
    CHECK(check({}, {}).ok());
    CHECK(check({0.8}, {0.2}).ok());
    CHECK(check({-0.5, 0.0, 1.4}, {0.16, 0.0, 0.33}).ok());
  }
  SECTION("unequal lengths, at index 0, before any point rule") {
    const SlipLimitCheck c = check({0.5, 0.4}, {0.2});
    CHECK(c.broken == SlipLimitRule::equal_lengths);
    CHECK(c.index == 0);
  }
  SECTION("a ratio that is not finite") {
    for (double bad : {inf, -inf, nan}) {
      const SlipLimitCheck c = check({0.1, bad}, {0.2, 0.3});
      CHECK(c.broken == SlipLimitRule::finite_ratio);
      CHECK(c.index == 1);
    }
  }
  SECTION("ratios not strictly increasing: equal or decreasing, at the later point") {
    CHECK(check({0.5, 0.5}, {0.2, 0.3}).broken == SlipLimitRule::increasing_ratio);
    const SlipLimitCheck c = check({0.1, 0.5, 0.4}, {0.2, 0.3, 0.3});
    CHECK(c.broken == SlipLimitRule::increasing_ratio);
    CHECK(c.index == 2);
  }
  SECTION("a negative or non-finite slip limit") {
    for (double bad : {-0.01, inf, nan}) {
      const SlipLimitCheck c = check({0.1, 0.2, 0.3}, {0.2, 0.3, bad});
      CHECK(c.broken == SlipLimitRule::valid_slip_limit);
      CHECK(c.index == 2);
    }
  }
  SECTION("point by point: the earlier point's broken rule is reported first") {
    // Point 1 has a bad slip limit, point 2 a decreasing ratio: point 1 is named.
    const SlipLimitCheck c = check({0.1, 0.2, 0.15}, {0.2, -1.0, 0.3});
    CHECK(c.broken == SlipLimitRule::valid_slip_limit);
    CHECK(c.index == 1);
  }
}
