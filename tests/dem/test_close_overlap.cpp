// Two threads on the team: thread 1 closing the slots that part 0's list does not hold while part
// 0's pairs still run gives the same bits as closing every slot after a barrier, and as one thread
// running both parts.

#include <catch2/catch.hpp>

#include <algorithm>

#include "dem/dem_cases.hpp"
#include "dem/system.hpp"
#include "dem/test_system.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

bool identical(const System& a, const System& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (a.pos(i)[c] != b.pos(i)[c] || a.vel(i)[c] != b.vel(i)[c] ||
          a.omega(i)[c] != b.omega(i)[c] || a.force(i)[c] != b.force(i)[c])
        return false;
  return true;
}

}  // namespace

TEST_CASE("Thread 1 closing its outer slots beside part 0's pairs changes no bit",
          "[dem][threads]") {
  testing::SmallConveyor sc;
  sc.speed_rad_s = 60.0;
  const testing::TestSetup s = testing::make_test_setup(sc, "small.toml", 2);
  System overlap = testing::make_test_system(s, 0.01), barrier = overlap, solo = overlap;
  overlap.set_team_mode(TeamMode::team);
  barrier.set_team_mode(TeamMode::team);
  barrier.set_close_overlap(false);
  solo.set_team_mode(TeamMode::solo);
  overlap.set_rotating(true);
  barrier.set_rotating(true);
  solo.set_rotating(true);
  // Grown to full size over the first 200 steps, then turned; a recording step (which closes
  // after a barrier) every 50 steps.
  const int steps = 500;
  for (int q = 0; q < steps; ++q) {
    const double f = std::min(1.0, (q + 1) / 200.0);
    const double scale = s.plan.start_scale + (1 - s.plan.start_scale) * f;
    for (System* y : {&overlap, &barrier, &solo}) {
      y->set_radius_scale(scale);
      y->step(q % 50 == 49);
    }
  }
  REQUIRE(overlap.threads() == 2);
  // Both parts hold slots, and the list was rebuilt (the outer slots follow the list).
  CHECK(overlap.part_begin(1) > 0);
  CHECK(overlap.part_begin(1) < overlap.size());
  CHECK(overlap.rebuilds() > 3);
  CHECK(overlap.rebuilds() == barrier.rebuilds());
  CHECK(identical(overlap, barrier));
  CHECK(identical(overlap, solo));
  CHECK(overlap.state_hash() == barrier.state_hash());
}
