// The measurement's memo of centres (a centre's bins and basis worked out once a sample): the
// results are the same to the bit whether a contact's centres were met before or not, and a sample
// at another screw angle does not reuse the bins of the last.

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dem/dem_cases.hpp"
#include "screwflow/dem/measure.hpp"

using namespace screwflow;
using namespace screwflow::dem;

namespace {

// A small, fully specified generator (SplitMix64) for the positions and forces.
struct Gen {
  std::uint64_t s;
  double uniform() {
    std::uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  }
};

struct Scene {
  std::vector<std::array<double, 3>> x, v;
  struct Pair {
    int i, j;
    double f[3];
  };
  std::vector<Pair> pairs;
  std::vector<std::array<double, 3>> wall_c, wall_f;  // a barrel contact of particle k (k < size)
};

// n centres in the annulus between shaft and barrel (every 97th on the axis, r = 0, to take the
// basis's special case), random velocities, 2n pair contacts and a barrel contact for each tenth.
Scene make_scene(const Geometry& g, int n) {
  Gen r{12345};
  Scene s;
  const double rs = g.shaft_radius_m, rb = g.barrel_radius_m;
  for (int k = 0; k < n; ++k) {
    const double rad = k % 97 == 0 ? 0.0 : rs + (rb - rs) * r.uniform();
    const double th = 2 * kPi * r.uniform();
    s.x.push_back({rad * std::cos(th), rad * std::sin(th), g.pitch_m * r.uniform()});
    s.v.push_back({r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5});
  }
  for (int k = 0; k < 2 * n; ++k) {
    const int i = static_cast<int>(r.uniform() * n), j = static_cast<int>(r.uniform() * n);
    s.pairs.push_back({i, j, {r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5}});
  }
  for (int k = 0; k < n; k += 10) {
    const double rad = std::hypot(s.x[k][0], s.x[k][1]);
    const double c = rad > 0 ? s.x[k][0] / rad : 1.0, sn = rad > 0 ? s.x[k][1] / rad : 0.0;
    s.wall_c.push_back({rb * c, rb * sn, s.x[k][2]});
    s.wall_f.push_back({-c, -sn, 0.1 * (r.uniform() - 0.5)});
  }
  return s;
}

void add_particles(Measurement& m, const Scene& s, bool still) {
  const double zero[3] = {0, 0, 0};
  for (std::size_t k = 0; k < s.x.size(); ++k)
    m.add_particle(s.x[k].data(), still ? zero : s.v[k].data(), 0.0005, 1e-6);
}

void add_contacts(Measurement& m, const Scene& s) {
  for (const Scene::Pair& q : s.pairs) m.add_pair_contact(s.x[q.i].data(), s.x[q.j].data(), q.f);
  const double slip[3] = {0.0, 1.0, 0.0};
  for (std::size_t k = 0; k < s.wall_c.size(); ++k)
    m.add_wall_contact(Surface::barrel, s.x[10 * k].data(), s.wall_c[k].data(), s.wall_f[k].data(),
                       slip);
}

MeasureOptions options() {
  MeasureOptions o;
  o.radial_bins = 6;
  o.azimuthal_bins = 3;
  o.channel_bins = 8;
  o.blocks = 2;
  o.speed_rad_s = 20;
  return o;
}

}  // namespace

TEST_CASE("Contacts give the same bits whether their centres were added as particles first or not",
          "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  // 20 000 centres, more than the memo's slots: centres are also put out of it by others.
  const Scene s = make_scene(g, 20000);
  Measurement first(g, options()), last(g, options());
  for (int sample = 0; sample < 3; ++sample) {
    const double angle = 0.7 * sample;
    // Particles first: the contacts find their centres in the memo.
    first.begin_sample(angle, sample % 2);
    add_particles(first, s, false);
    add_contacts(first, s);
    first.end_sample();
    // Contacts first: each centre worked out at its first contact. A particle adds no virial of
    // its own (0.0), so the sums are the same in either order.
    last.begin_sample(angle, sample % 2);
    add_contacts(last, s);
    add_particles(last, s, false);
    last.end_sample();
  }
  const std::vector<double> a = first.state(), b = last.state();
  REQUIRE(a.size() == b.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) differ += a[k] != b[k] ? 1 : 0;
  CHECK(differ == 0);
  // The contacts did add something to the map's stresses (not all zero).
  const MeasuredFields f = first.result();
  double sigma = 0;
  for (const MapBin& q : f.map) sigma += std::fabs(q.sigma_rr_pa) + std::fabs(q.sigma_tz_pa);
  CHECK(sigma > 0);
}

TEST_CASE("A sample at another screw angle works the map bins out anew", "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  const Scene s = make_scene(g, 300);
  // The same centres nudged by one unit in the last place (the same bins at screw angle 0, but
  // other bits: never found in the memo).
  Scene nudged = s;
  for (auto& x : nudged.x) x[0] = std::nextafter(x[0], 1.0);
  // The first sample adds the particles at rest at screw angle 0, the second only the contacts
  // at angle 1.3 rad (a stale memo would put them in their angle-0 map bins).
  auto run = [&](const Scene& first_sample, double second_angle) {
    Measurement m(g, options());
    m.begin_sample(0.0, 0);
    add_particles(m, first_sample, true);
    m.end_sample();
    m.begin_sample(second_angle, 1);
    add_contacts(m, s);
    m.end_sample();
    return m.state();
  };
  const std::vector<double> met = run(s, 1.3), fresh = run(nudged, 1.3), stale = run(s, 0.0);
  CHECK(met == fresh);
  // The angle does move the contacts' map bins (so a stale memo would have shown).
  CHECK(met != stale);
}
