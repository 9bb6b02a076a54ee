// The particle system on several threads: bit-identical results for a given thread count (also
// when there are more threads than cores), the same trajectory as one thread to round-off, and
// particle indices that survive the reorders along the space-filling curve.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

#include "dem/dem_cases.hpp"
#include "dem/fill.hpp"
#include "dem/run_steps.hpp"
#include "dem/system.hpp"
#include "dem/test_system.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

// The small conveyor (D_b = 8 d_p, some 300 particles), grown to full size from its lattice start
// with the screw turning, barrel and particle friction 0.5: contacts, walls, histories and list
// rebuilds are all exercised within a few hundred steps.
using Setup = testing::TestSetup;

Setup small_setup(int threads) {
  testing::SmallConveyor sc;
  sc.speed_rad_s = 60.0;
  return testing::make_test_setup(sc, "small.toml", threads);
}

// (a deterministic spread of initial velocities, 0.01 d_p per contact time or so)
System make_system(const Setup& s) {
  return testing::make_test_system(s, 0.01);
}

// Steps with the radius growing to full size over the first half, the screw turning.
void advance(System& sys, const Setup& s, int steps) {
  sys.set_rotating(true);
  for (int q = 0; q < steps; ++q) {
    const double f = std::min(1.0, 2.0 * (q + 1) / steps);
    sys.set_radius_scale(s.plan.start_scale + (1 - s.plan.start_scale) * f);
    sys.step(q % 50 == 49);
  }
}

bool identical(const System& a, const System& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (a.pos(i)[c] != b.pos(i)[c] || a.vel(i)[c] != b.vel(i)[c] ||
          a.omega(i)[c] != b.omega(i)[c])
        return false;
  return true;
}

}  // namespace

TEST_CASE("Two threads give bit-identical results run after run, and so do three on two cores",
          "[dem][threads]") {
  for (int threads : {2, 3}) {
    const Setup s = small_setup(threads);
    System a = make_system(s), b = make_system(s);
    advance(a, s, 400);
    advance(b, s, 400);
    INFO(threads << " threads");
    CHECK(a.rebuilds() > 3);
    CHECK(a.rebuilds() == b.rebuilds());
    CHECK(identical(a, b));
    // A copy (which makes its own threads) continues the same trajectory.
    System c = a;
    advance(a, s, 60);
    advance(c, s, 60);
    CHECK(identical(a, c));
  }
}

TEST_CASE("A step's parts give the same bits on the team, on one thread and as chosen by timing",
          "[dem][threads]") {
  const Setup s = small_setup(2);
  System team = make_system(s), solo = make_system(s), adaptive = make_system(s);
  team.set_team_mode(TeamMode::team);
  solo.set_team_mode(TeamMode::solo);
  REQUIRE(adaptive.team_mode() == TeamMode::adaptive);
  advance(team, s, 300);
  advance(solo, s, 300);
  advance(adaptive, s, 300);
  CHECK(team.rebuilds() > 3);
  CHECK(identical(team, solo));
  CHECK(identical(team, adaptive));
  // The adaptive system probed both ways and decided at least once (a probe is at most kBlocks
  // kMaxBlock steps).
  CHECK(adaptive.team_chooser().decisions() >= 1);
  // Switching the mode mid-run continues the same trajectory.
  solo.set_team_mode(TeamMode::team);
  advance(team, s, 40);
  advance(solo, s, 40);
  CHECK(identical(team, solo));
}

TEST_CASE("The team chooser runs the way with the lower time per step, with hysteresis",
          "[dem][threads]") {
  using C = TeamChooser;
  // Runs c through one probe and the run after it: one-thread steps take t_solo, team steps
  // t_team (s); the first step of each block (a waking worker) 100 times slower, and every fifth
  // step a list rebuild 10 times slower, neither counted. Returns the choice.
  auto cycle = [](C& c, double t_solo, double t_team) {
    const long long decided = c.decisions();
    int block = 0, in_block = 0, q = 0;
    bool last = c.solo_next();
    REQUIRE(last);  // a probe starts with one thread
    double probe_time = 0;
    for (; c.decisions() == decided; ++q) {
      REQUIRE(q < C::kBlocks * C::kMaxBlock);
      const bool solo = c.solo_next();
      if (solo != last) {
        ++block;
        in_block = 0;
        last = solo;
      }
      REQUIRE(solo == (block % 2 == 0));  // blocks alternate, one thread first
      const double t = solo ? t_solo : t_team;
      const bool rebuild = q % 5 == 4;
      const double dt = in_block == 0 ? 100 * t : rebuild ? 10 * t : t;
      probe_time += dt;
      c.done(dt, !rebuild);
      ++in_block;
    }
    CHECK(block == C::kBlocks - 1);
    const bool solo = c.solo_next();
    // The choice holds for kRunFactor times the probe's time, at least kMinRun steps.
    const double t = solo ? t_solo : t_team;
    const long long run = std::max<long long>(
        C::kMinRun, static_cast<long long>(std::ceil(C::kRunFactor * probe_time / t - 1e-9)));
    long long k = 0;
    for (; !c.probing(); ++k) {
      REQUIRE(k <= run);  // run, or one more for the rounding of the summed times
      REQUIRE(c.solo_next() == solo);
      c.done(t);
    }
    CHECK(k >= run);
    CHECK(c.solo_next());  // the next probe's first block
    return solo;
  };
  const double t = 1e-3;  // a step of some 3000 particles
  {
    C c;
    CHECK(!cycle(c, t, 0.55 * t));  // an idle machine: the team is faster
    CHECK(cycle(c, t, 3.5 * t));    // a busy neighbour: one thread is faster
    // Hysteresis: one thread stays until the team is faster by the margin kToTeam.
    CHECK(cycle(c, t, (C::kToTeam + 0.03) * t));
    CHECK(cycle(c, t, 1.0 * t));
    CHECK(!cycle(c, t, (C::kToTeam - 0.03) * t));
    // And the team until one thread is faster by kToSolo.
    CHECK(!cycle(c, t, (1.0 / C::kToSolo - 0.02) * t));
    CHECK(!cycle(c, t, 1.0 * t));
    CHECK(cycle(c, t, (1.0 / C::kToSolo + 0.02) * t));
    CHECK(c.decisions() == 8);
    CHECK(c.solo_decisions() == 4);
  }
  {
    // Steps of a small system (far below kBlockSeconds): kMaxBlock steps a block.
    C c;
    CHECK(!cycle(c, 1e-5, 0.6e-5));
    CHECK(c.team_step_seconds() == Approx(0.6e-5));
    CHECK(c.solo_step_seconds() == Approx(1e-5));
  }
  {
    // Long steps (some 30 000 particles): kBlock counted steps a block.
    C c;
    CHECK(!cycle(c, 10e-3, 6e-3));
    CHECK(cycle(c, 10e-3, 20e-3));
  }
}

TEST_CASE("Several threads follow the one-thread trajectory to round-off", "[dem][threads]") {
  const Setup s1 = small_setup(1), s2 = small_setup(2);
  System a = make_system(s1), b = make_system(s2);
  // Short enough that the round-off of the other summation order has not grown (a dense packing
  // amplifies it by some 10 per contact time, about 10 steps).
  advance(a, s1, 60);
  advance(b, s2, 60);
  double worst = 0, moved = 0;
  for (int i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::fabs(a.pos(i)[c] - b.pos(i)[c]));
      moved = std::max(moved, std::fabs(a.pos(i)[c] - s1.plan.x[i] * (c == 0) -
                                        s1.plan.y[i] * (c == 1) - s1.plan.z[i] * (c == 2)));
    }
  CHECK(moved > 1e-4 * s1.dp);  // the particles did move
  CHECK(worst < 1e-9 * s1.dp);
}

TEST_CASE("A particle keeps its index through the reorders of the storage", "[dem][threads]") {
  for (int threads : {1, 2}) {
    const Setup s = small_setup(threads);
    System sys = make_system(s);
    advance(sys, s, 300);
    std::vector<double> last(3 * static_cast<std::size_t>(sys.size()));
    auto keep = [&]() {
      for (int i = 0; i < sys.size(); ++i)
        for (int c = 0; c < 3; ++c) last[3 * i + c] = sys.pos(i)[c];
    };
    keep();
    double jump = 0, vmax = 0;
    const int steps = static_cast<int>(System::kSortEvery + 100);  // one reorder at least
    for (int q = 0; q < steps; ++q) {
      sys.step(false);
      for (int i = 0; i < sys.size(); ++i) {
        double d2 = 0;
        for (int c = 0; c < 2; ++c) d2 += std::pow(sys.pos(i)[c] - last[3 * i + c], 2);
        jump = std::max(jump, std::sqrt(d2));  // x, y: no periodic wrap
        vmax = std::max(vmax, std::hypot(sys.vel(i)[0], sys.vel(i)[1]));
      }
      keep();
    }
    INFO(threads << " threads");
    CHECK(sys.last_sort_step() > 300);  // a reorder happened while tracked
    // Each index moved by at most its own velocity times dt (to within the kick): no index took
    // another particle's place, which would jump by about a diameter.
    CHECK(jump <= 2 * vmax * s.cfg.dt_s + 1e-12);
    CHECK(jump < 0.1 * s.dp);
    // Radii and masses stay with their particles.
    for (int i = 0; i < sys.size(); ++i) {
      REQUIRE(sys.radius(i) == 0.5 * s.plan.diameter_m[i]);
      const double d = s.plan.diameter_m[i];
      REQUIRE(sys.mass(i) == 2500 * kPi * d * d * d / 6);
    }
  }
}

TEST_CASE(
    "Room reserved before the particles are added changes no bit, and the phase timers count "
    "every step",
    "[dem][threads]") {
  for (int threads : {1, 2}) {
    INFO(threads << " threads");
    const Setup s = small_setup(threads);
    System plain = make_system(s);
    // The same particles added the same way after reserve() (as testing::make_test_system adds
    // them: every stride-th of the plan, with its velocity).
    System reserved(s.cfg);
    reserved.reserve(plain.size());
    for (std::size_t i = 0; i < s.plan.x.size(); i += s.stride) {
      const double d = s.plan.diameter_m[i];
      const int id = reserved.add_particle(s.plan.x[i], s.plan.y[i], s.plan.z[i], 0.5 * d,
                                           2500 * kPi * d * d * d / 6);
      reserved.set_velocity(id, plain.vel(id), plain.omega(id));
    }
    reserved.set_radius_scale(plain.radius_scale());
    reserved.set_gravity(0, -9.81, 0);
    reserved.prepare();
    REQUIRE(identical(plain, reserved));
    plain.reset_phase_seconds();
    const int steps = static_cast<int>(System::kSortEvery + 50);  // past a reorder
    advance(plain, s, steps);
    advance(reserved, s, steps);
    CHECK(plain.last_sort_step() > 0);
    CHECK(identical(plain, reserved));
    CHECK(plain.state_hash() == reserved.state_hash());
    const PhaseSeconds& ph = plain.phase_seconds();
    CHECK(ph.steps == steps);
    for (const double t : {ph.kick_drift, ph.list, ph.pairs, ph.finish}) CHECK(t >= 0);
    CHECK(ph.kick_drift + ph.list + ph.pairs + ph.finish > 0);
  }
}

TEST_CASE("A page vector keeps its values across the mapped-allocation size, in growth and swap",
          "[dem]") {
  // From below kPageAllocMin (operator new) to above it (its own memory map) and back.
  const std::size_t big = kPageAllocMin / sizeof(double) + 1000;
  PageVector<double> v(10, 1.5);
  for (std::size_t n : {big, 2 * big}) {
    const std::size_t old = v.size();
    v.resize(n, 2.5);
    REQUIRE(v.size() == n);
    CHECK(v[old - 1] == (old == 10 ? 1.5 : 2.5));
    CHECK(v[n - 1] == 2.5);
  }
  CHECK(v[0] == 1.5);
  PageVector<double> w(5, 7.0);
  v.swap(w);
  CHECK(v.size() == 5);
  CHECK(w.size() == 2 * big);
  CHECK(w[2 * big - 1] == 2.5);
  w.resize(3);
  w.shrink_to_fit();  // back below the size of a map
  CHECK(w.capacity() == 3);
  CHECK(w[0] == 1.5);
  CHECK(w[2] == 1.5);
}
