// Initial particles for the exported deck: a simple cubic lattice in the free space of one pitch
// (see InitialPacking in include/screwflow/liggghts/export.hpp).

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <string>

#include "screwflow/case_io.hpp"
#include "screwflow/liggghts/export.hpp"

namespace screwflow::liggghts {

double free_volume_m3(const Geometry& g) {
  const double rb = g.barrel_radius_m, rs = g.shaft_radius_m, rt = rb - g.clearance_m;
  return kPi * (rb * rb - rs * rs) * g.pitch_m - kPi * (rt * rt - rs * rs) * g.flight_thickness_m;
}

namespace {

// True when a sphere of radius R at (x, y, z) is clear of barrel, shaft and flight. The distance to
// a flight face is taken as the axial gap times cos(alpha(r)), the normal distance to first order,
// with a 5 % margin for the curvature of the helicoid.
bool clear_of_walls(const Geometry& g, double x, double y, double z, double R) {
  const double r = std::hypot(x, y);
  if (r + R > g.barrel_radius_m || r - R < g.shaft_radius_m) return false;
  const double rtip = g.barrel_radius_m - g.clearance_m;
  if (r - R > rtip) return true;  // above the flight tip
  const double h = g.lead_m(), t = g.flight_thickness_m, p = g.pitch_m;
  const double s = helical_phase_m(g, x, y, z);
  const double rr = std::max(r - R, g.shaft_radius_m);
  const double cos_alpha = rr / std::sqrt(rr * rr + h * h);
  const double gap = std::min(s - 0.5 * t, p - 0.5 * t - s);
  return gap > 0 && gap * cos_alpha >= 1.05 * R;
}

}  // namespace

InitialPacking initial_packing(const CaseSpec& c) {
  const Geometry& g = c.geometry;
  const DemOptions& d = c.dem;
  InitialPacking out;
  out.free_volume_m3 = free_volume_m3(g);
  double mean_cube = 0, max_ratio = 0;
  for (const auto& [ratio, frac] : d.size_distribution) {
    mean_cube += frac * ratio * ratio * ratio;
    max_ratio = std::max(max_ratio, ratio);
  }
  const double dp = d.particle_diameter_m;
  const double v_mean = kPi / 6.0 * dp * dp * dp * mean_cube;
  const long long n = std::llround(d.solid_fraction_target * out.free_volume_m3 / v_mean);
  if (n < 1)
    throw InputError(c.source, "dem.solid_fraction_target", std::to_string(d.solid_fraction_target),
                     "gives no particle in one pitch");
  const double d_max = max_ratio * dp;

  // Largest lattice spacing with at least n free sites; z spacing p / nz so that it is periodic.
  std::vector<std::array<double, 3>> sites;
  double a = std::cbrt(out.free_volume_m3 / static_cast<double>(n));
  for (int iter = 0; iter < 400; ++iter, a *= 0.99) {
    sites.clear();
    const int nz = std::max(1, static_cast<int>(std::floor(g.pitch_m / a)));
    const double az = g.pitch_m / nz;
    const double R = 0.49 * a;
    const int nxy = static_cast<int>(std::ceil(g.barrel_radius_m / a));
    for (int k = 0; k < nz; ++k)
      for (int i = -nxy; i <= nxy; ++i)
        for (int j = -nxy; j <= nxy; ++j) {
          const double x = (i + 0.5) * a, y = (j + 0.5) * a, z = (k + 0.5) * az;
          if (clear_of_walls(g, x, y, z, R)) sites.push_back({x, y, z});
        }
    if (static_cast<long long>(sites.size()) >= n) break;
  }
  out.lattice_spacing_m = a;
  out.growth_start = 0.98 * a / d_max;
  if (static_cast<long long>(sites.size()) < n || out.growth_start < 0.3)
    throw InputError(c.source, "dem.solid_fraction_target", std::to_string(d.solid_fraction_target),
                     "cannot be reached by growing particles from a lattice in this geometry (" +
                         std::to_string(sites.size()) + " sites for " + std::to_string(n) +
                         " particles)");

  // Sizes by number fraction, largest remainder to the most frequent class; then shuffled with the
  // seed.
  std::vector<int> cls;
  std::vector<long long> count(d.size_distribution.size());
  long long assigned = 0;
  for (std::size_t k = 0; k < count.size(); ++k) {
    count[k] = static_cast<long long>(std::floor(d.size_distribution[k].second * n));
    assigned += count[k];
  }
  std::size_t kmax = 0;
  for (std::size_t k = 0; k < count.size(); ++k)
    if (d.size_distribution[k].second > d.size_distribution[kmax].second) kmax = k;
  count[kmax] += n - assigned;
  for (std::size_t k = 0; k < count.size(); ++k)
    cls.insert(cls.end(), count[k], static_cast<int>(k));
  std::mt19937_64 rng(d.seed);
  std::shuffle(sites.begin(), sites.end(), rng);
  std::shuffle(cls.begin(), cls.end(), rng);
  sites.resize(static_cast<std::size_t>(n));
  out.particles.reserve(sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i) {
    InitialParticle q;
    q.size_class = cls[i];
    q.diameter_m = d.size_distribution[static_cast<std::size_t>(cls[i])].first * dp;
    q.x = sites[i][0];
    q.y = sites[i][1];
    q.z = sites[i][2];
    out.particle_volume_m3 += kPi / 6.0 * q.diameter_m * q.diameter_m * q.diameter_m;
    out.particles.push_back(q);
  }
  // Ids run through the size classes in order (the deck groups them by id range), by position
  // within.
  std::sort(out.particles.begin(), out.particles.end(),
            [](const InitialParticle& u, const InitialParticle& v) {
              if (u.size_class != v.size_class) return u.size_class < v.size_class;
              if (u.z != v.z) return u.z < v.z;
              return u.y != v.y ? u.y < v.y : u.x < v.x;
            });
  for (std::size_t i = 0; i < out.particles.size(); ++i)
    out.particles[i].id = static_cast<long long>(i) + 1;
  out.solid_fraction = out.particle_volume_m3 / out.free_volume_m3;
  return out;
}

}  // namespace screwflow::liggghts
