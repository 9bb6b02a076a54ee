// The wall-margin skip of the force pass (a slot whose margin excludes every wall contact skips the
// wall tests) gives the same bits as running every wall test: the same system run both ways, with
// the screw turning, the particles growing, a reorder of the storage, a change of the thread count
// and a checkpoint save/restore along the way, ends in bit-identical positions, velocities and
// angular velocities. And the margin test itself on margins set by hand: its count of rotation
// steps across the wrap of the 32-bit stamp, and the margin's bounded life that keeps it exact.

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/dem_cases.hpp"
#include "dem/fill.hpp"
#include "dem/run_steps.hpp"
#include "dem/system.hpp"
#include "dem/test_system.hpp"
#include "dem/wall_margin.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

using Setup = testing::TestSetup;

// The conveyor of barrel diameter D_b, shaft diameter D_s and pitch ratio p/D_b (d_p = 1 mm),
// friction 0.5 at the barrel, the flight and between particles, at most about max_particles of
// its fill plan (a subset of a non-overlapping fill is non-overlapping).
Setup make_setup(double barrel_d_m, double shaft_d_m, double pitch_ratio, bool margins,
                 std::size_t max_particles) {
  testing::SmallConveyor sc;
  sc.barrel_diameter_m = barrel_d_m;
  sc.shaft_diameter_m = shaft_d_m;
  sc.pitch_ratio = pitch_ratio;
  sc.flight_friction = 0.5;
  sc.speed_rad_s = 60.0;
  Setup s = testing::make_test_setup(sc, "wall_skip.toml", 1);
  s.cfg.wall_margins = margins;
  s.stride = std::max<std::size_t>(1, s.plan.x.size() / max_particles);
  return s;
}

System make_system(const Setup& s) {
  return testing::make_test_system(s, 0.02);
}

// Steps q0 .. q1 - 1 of a run whose radii grow to full size over the first `grow` steps.
void advance(System& sys, const Setup& s, int q0, int q1, int grow) {
  sys.set_rotating(true);
  for (int q = q0; q < q1; ++q) {
    const double f = std::min(1.0, static_cast<double>(q + 1) / grow);
    sys.set_radius_scale(s.plan.start_scale + (1 - s.plan.start_scale) * f);
    sys.step(q % 50 == 49);
  }
}

// The first particle index where a and b differ in any bit (-1: none).
int first_difference(const System& a, const System& b) {
  for (int i = 0; i < a.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (a.pos(i)[c] != b.pos(i)[c] || a.vel(i)[c] != b.vel(i)[c] ||
          a.omega(i)[c] != b.omega(i)[c])
        return i;
  return -1;
}

// Wall contacts of the last recorded step.
std::size_t wall_contacts(const System& s) {
  return s.wall_records().size();
}

// a's state restored into b (a System of the same setup).
void restore_into(System& b, const System& a) {
  ByteWriter w;
  a.save(w);
  ByteReader r(w.bytes().data(), w.bytes().size(), "wall_skip checkpoint");
  b.restore(r);
  r.expect_end();
}

// A checkpoint round trip: a fresh System of the same setup restored from a's bytes.
System saved_and_restored(const System& a, const Setup& s) {
  System b = make_system(s);
  restore_into(b, a);
  return b;
}

void run_both_ways(double barrel_d_m, double shaft_d_m, double pitch_ratio) {
  INFO("D_b " << barrel_d_m << " m, D_s " << shaft_d_m << " m, p/D " << pitch_ratio);
  const Setup on = make_setup(barrel_d_m, shaft_d_m, pitch_ratio, true, 500);
  const Setup off = make_setup(barrel_d_m, shaft_d_m, pitch_ratio, false, 500);
  System a = make_system(on), b = make_system(off);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.size() > 100);
  const int grow = 300;
  CHECK(first_difference(a, b) == -1);
  // One thread, the radii growing (steps 0 .. 249).
  advance(a, on, 0, 250, grow);
  advance(b, off, 0, 250, grow);
  CHECK(a.radius_scale() < 1.0);
  CHECK(wall_contacts(a) > 0);  // the walls are touched (recorded at step 249)
  CHECK(wall_contacts(a) == wall_contacts(b));
  CHECK(first_difference(a, b) == -1);
  // Two threads (steps 250 .. 349; growth ends at 299).
  a.set_threads(2);
  b.set_threads(2);
  advance(a, on, 250, 350, grow);
  advance(b, off, 250, 350, grow);
  CHECK(a.radius_scale() == 1.0);
  CHECK(first_difference(a, b) == -1);
  // Saved and restored into fresh systems, then on past the reorder
  // due kSortEvery steps after prepare() (steps 350 .. 699).
  System a2 = saved_and_restored(a, on), b2 = saved_and_restored(b, off);
  REQUIRE(first_difference(a2, a) == -1);
  a2.set_threads(2);
  b2.set_threads(2);
  advance(a2, on, 350, 700, grow);
  advance(b2, off, 350, 700, grow);
  CHECK(a2.last_sort_step() >= System::kSortEvery);
  CHECK(a2.last_sort_step() == b2.last_sort_step());
  CHECK(a2.rebuilds() == b2.rebuilds());
  CHECK(wall_contacts(a2) > 0);
  CHECK(wall_contacts(a2) == wall_contacts(b2));
  CHECK(first_difference(a2, b2) == -1);
  CHECK(a2.state_hash() == b2.state_hash());
  // The particles moved (the comparison is of a live state, not of the start).
  const System start = make_system(on);
  CHECK(first_difference(a2, start) != -1);
  // Step 350's state restored into the systems at step 700 (the rotation step set back, their
  // margins stamped later) goes on as it did from the fresh systems (steps 350 .. 450). A guard
  // against regressions only: a margin stamped 350 steps ahead reads as older than 2^31 steps and
  // excludes nothing, so this passes with or without restore() discarding the margins (which
  // matters only for a set-back of more than 2^31 steps; wall_margin's own test covers the stamps).
  System a3 = saved_and_restored(a, on);
  a3.set_threads(2);
  advance(a3, on, 350, 450, grow);
  restore_into(a2, a);
  restore_into(b2, b);
  advance(a2, on, 350, 450, grow);
  advance(b2, off, 350, 450, grow);
  CHECK(first_difference(a2, b2) == -1);
  CHECK(first_difference(a2, a3) == -1);
}

}  // namespace

TEST_CASE("The wall-margin skip gives the same bits as testing every wall, p/D 1",
          "[dem][walls][wall_margins]") {
  run_both_ways(0.016, 0.0055, 1.0);  // r_b 8 mm, r_s 2.75 mm, p 16 mm
}

TEST_CASE("The wall-margin skip gives the same bits as testing every wall, p/D 5",
          "[dem][walls][wall_margins]") {
  run_both_ways(0.016, 0.0055, 5.0);  // p 80 mm: the flight's height exceeds r_b
}

TEST_CASE("The wall-margin skip gives the same bits as testing every wall, no shaft",
          "[dem][walls][wall_margins]") {
  run_both_ways(0.016, 0.0, 1.0);
}

namespace {

// The margin test at rotation step `step` (its low 32 bits, as finish_forces stamps them): box
// 16 mm, no rounding allowance, the flight moving flight_speed_m a rotation step.
MarginTest margin_test_at(unsigned long long step, double flight_speed_m) {
  return MarginTest{0.016, 0.0, flight_speed_m, static_cast<std::uint32_t>(step)};
}

// A centre whose coordinates are floats (no offset to the single-precision reference point).
constexpr double kCentre[3] = {0.00390625, 0.0009765625, 0.0078125};

}  // namespace

TEST_CASE("A wall margin counts its rotation steps right across the 32-bit wrap of its stamp",
          "[dem][walls][wall_margins]") {
  // Flight lower bound R + 9.5 h|omega dt| at the centre, cylinders 1 m away: a sphere of radius R
  // at the centre is excluded from every wall while n h|omega dt| < 9.5 h|omega dt|, so after 8
  // rotation steps and not after 10 (room 1.5 and -0.5 h|omega dt|, far above the float rounding
  // of the bound, 1e-3 * 2^-24 m).
  const double fs = 1e-6, R = 1e-3;
  const unsigned long long two32 = 1ull << 32;
  for (const unsigned long long set_at : {0ull, 1000ull, two32 - 3, two32 - 1, 5 * two32 - 8}) {
    INFO("set at rotation step " << set_at);
    WallMargin g;
    margin_test_at(set_at, fs).set(g, kCentre, 1.0, R + 9.5 * fs);
    for (const unsigned long long n : {0ull, 8ull, 10ull}) {
      INFO(n << " rotation steps later");
      const MarginTest t = margin_test_at(set_at + n, fs);
      CHECK(t.steps_since(g) == n);
      CHECK(t.excludes_walls(g, kCentre, R) == (n < 9));
    }
  }
}

TEST_CASE("A wall margin excludes nothing after 2^31 rotation steps, so its stamp never aliases",
          "[dem][walls][wall_margins]") {
  // h|omega dt| = 1e-9 m and a flight bound of 10 m would last 1e10 steps, beyond the 2^32 of
  // the stamp; it is set at most h|omega dt| 2^31 = 2.147 m, so it still excludes 2^20 steps
  // before 2^31 (room 1.049e-3 - R > 0) and no longer at 2^31, where finish_forces tests the slot
  // and stamps it anew. Set just before the stamp wraps.
  const double fs = 1e-9, R = 1e-3;
  const unsigned long long two31 = 1ull << 31, set_at = (1ull << 32) - 100;
  WallMargin g;
  margin_test_at(set_at, fs).set(g, kCentre, 1.0, 10.0);
  CHECK(static_cast<double>(g.flight) <= fs * MarginTest::kLifeSteps);
  CHECK(margin_test_at(set_at + two31 - (1u << 20), fs).excludes_walls(g, kCentre, R));
  CHECK_FALSE(margin_test_at(set_at + two31, fs).excludes_walls(g, kCentre, R));
  CHECK_FALSE(margin_test_at(set_at + two31 + 12345, fs).excludes_walls(g, kCentre, R));
  // Without rotation the flight does not move: the margin holds at any step, the wrap included.
  WallMargin still;
  margin_test_at(set_at, 0.0).set(still, kCentre, 1.0, 10.0);
  CHECK(still.flight == float_below(10.0));
  for (const unsigned long long n : {0ull, two31, 3000000000ull, (1ull << 32) + 12345})
    CHECK(margin_test_at(set_at + n, 0.0).excludes_walls(still, kCentre, R));
  // A cylinder closer than R + |x - x_ref| excludes nothing, whatever the flight.
  WallMargin near;
  margin_test_at(0, fs).set(near, kCentre, 0.5 * R, 1.0);
  CHECK_FALSE(margin_test_at(0, fs).excludes_walls(near, kCentre, R));
  // A sphere off the reference point by more than the room is not excluded either.
  WallMargin g2;
  margin_test_at(0, fs).set(g2, kCentre, 2 * R, 1.0);
  const double x_off[3] = {kCentre[0] + 0.9 * R, kCentre[1], kCentre[2]};
  const double x_on[3] = {kCentre[0] + 1.1 * R, kCentre[1], kCentre[2]};
  CHECK(margin_test_at(0, fs).excludes_walls(g2, x_off, R));
  CHECK_FALSE(margin_test_at(0, fs).excludes_walls(g2, x_on, R));
}

TEST_CASE(
    "A wall margin excludes the cylinders and the flight each on its own, both exactly when "
    "it excludes every wall",
    "[dem][walls][wall_margins]") {
  const double fs = 1e-6, R = 1e-3;
  // Cylinders 0.5 R away (not excluded), flight R + 9.5 h|omega dt| (excluded for 9 steps).
  WallMargin near_cyl;
  margin_test_at(0, fs).set(near_cyl, kCentre, 0.5 * R, R + 9.5 * fs);
  for (const unsigned long long n : {0ull, 8ull, 10ull}) {
    INFO(n << " rotation steps later");
    const MarginTest t = margin_test_at(n, fs);
    const MarginTest::Exclusion e = t.exclusion(near_cyl, kCentre, R);
    CHECK_FALSE(e.cyl);
    CHECK(e.flight == (n < 9));
    CHECK_FALSE(t.excludes_walls(near_cyl, kCentre, R));
    // The flight's bound at the centre now: its bound at set time less n h|omega dt|, below it by
    // at most the bound's rounding down to a float (one float step at 1e-3 m, 2^-33 m).
    CHECK(e.e2 == 0);
    const double exact = R + (9.5 - static_cast<double>(n)) * fs;
    CHECK(e.flight_now <= exact);
    CHECK(exact - e.flight_now <= 0x1.0p-33 + 1e-18);
  }
  // Cylinders far, the flight near: the flight alone is not excluded.
  WallMargin near_flight;
  margin_test_at(0, fs).set(near_flight, kCentre, 1.0, 0.5 * R);
  const MarginTest::Exclusion e = margin_test_at(0, fs).exclusion(near_flight, kCentre, R);
  CHECK(e.cyl);
  CHECK_FALSE(e.flight);
  // Off the reference point: both tests see the distance, and both hold exactly when
  // excludes_walls() holds.
  WallMargin g;
  margin_test_at(0, fs).set(g, kCentre, 2 * R, 3 * R);
  for (const double off : {0.5, 0.9, 1.1, 1.9, 2.1}) {
    INFO("centre off the reference point by " << off << " R");
    const double x[3] = {kCentre[0] + off * R, kCentre[1], kCentre[2]};
    const MarginTest t = margin_test_at(3, fs);
    const MarginTest::Exclusion ex = t.exclusion(g, x, R);
    CHECK(ex.cyl == (off < 1.0));
    CHECK(ex.flight == (off < 2.0));
    CHECK((ex.cyl && ex.flight) == t.excludes_walls(g, x, R));
  }
}

TEST_CASE("The largest float not above a double: std::nextafter's answer, on the bits",
          "[dem][walls]") {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> v = {0.0,   -0.0,   1e-50, -1e-50, 1e-45,   -1e-45, 1.0,
                           -1.0,  0.1,    -0.1,  3e38,   -3e38,   4e38,   -4e38,
                           1e-38, -1e-38, inf,   -inf,   1.5e-45, 1e300,  -1e300};
  // And a spread of magnitudes and signs, most of them not floats.
  double x = 1.2345678901234567e-40;
  for (int k = 0; k < 2000; ++k, x *= 1.0731) v.push_back(k % 2 ? x : -x);
  for (double d : v) {
    float want = static_cast<float>(d);
    if (static_cast<double>(want) > d)
      want = std::nextafter(want, -std::numeric_limits<float>::infinity());
    const float got = float_below(d);
    INFO(d);
    CHECK(std::memcmp(&got, &want, sizeof got) == 0);
    CHECK(static_cast<double>(got) <= d);
  }
}
