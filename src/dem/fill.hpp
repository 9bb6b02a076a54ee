#pragma once
// Filling one pitch of the conveyor: the particle sizes, the free volume and a lattice start.
//
// N = round(nu V_free / <V>) particles, V_free = pi (r_b^2 - r_s^2) p - pi (r_tip^2 - r_s^2) t (the
// flight of axial thickness t), <V> the mean sphere volume of dem.size_distribution. Class counts
// are the floors of N times the number fractions, the remainder going to the largest fractional
// parts. They are placed at shrunk size (radius scale s0 < 1) on a simple cubic lattice (spacing a
// in x and y, p / n_z in z so that it is periodic) of sites clear of every wall with the screw at
// Theta = 0, chosen at random (seeded), with sizes shuffled over them; the run then grows them to
// full size.

#include <cstdint>
#include <vector>

#include "dem/walls.hpp"
#include "screwflow/case.hpp"

namespace screwflow::dem {

// A small, fully specified generator (SplitMix64), so that a seed means the same on every platform.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::uint64_t below(std::uint64_t n) { return next() % n; }                 // [0, n), n small

 private:
  std::uint64_t s_;
};

double free_volume_m3(const Geometry& g);

struct FillPlan {
  std::vector<double> x, y, z;     // centres
  std::vector<double> diameter_m;  // full-size diameters
  double start_scale = 1.0;        // s0
  double lattice_spacing_m = 0;
  double free_volume_m3 = 0;
  double max_diameter_m = 0;
};

// Throws InputError when the target gives no particle or the lattice cannot hold them.
FillPlan plan_fill(const CaseSpec& c, const WallGeometry& w);

WallGeometry wall_geometry(const Geometry& g);

}  // namespace screwflow::dem
