#pragma once
// A small DEM conveyor case shared by the DEM and LIGGGHTS tests: d_p = 1 mm, flight 1 d_p,
// clearance 0.1 d_p, fill 0.56, k_n = 1e4 m g / d_p; the rest as given. And the screw of the
// measurement and stress-map tests, whose hand-computed values use its numbers.

#include <string>

#include <fmt/format.h>

#include "screwflow/core/geometry.hpp"

namespace screwflow::testing {

// r_b = 8 mm, r_s = 2.75 mm, p = 16 mm, flight thickness 1 mm, clearance 0.1 mm.
inline Geometry small_screw_geometry() {
  Geometry g;
  g.barrel_radius_m = 0.008;
  g.shaft_radius_m = 0.00275;
  g.pitch_m = 0.016;
  g.flight_thickness_m = 0.001;
  g.clearance_m = 0.0001;
  return g;
}

struct SmallConveyor {
  std::string name = "dem-test";
  double barrel_diameter_m = 0.008;
  double shaft_diameter_m = 0.003;
  double pitch_ratio = 1.0;
  double barrel_friction = 0.5, shaft_friction = 0.0, flight_friction = 0.0;
  double particle_friction = 0.5;
  double speed_rad_s = 30.0;
  std::string dem_extra;  // further [dem] lines
};

inline std::string small_conveyor_text(const SmallConveyor& c) {
  return fmt::format(
      "name = \"{}\"\n[geometry]\nbarrel_diameter = {}\nshaft_diameter = {}\n"
      "pitch_ratio = {}\nflight_thickness = 0.001\nclearance = 0.0001\n"
      "[material]\nsolid_fraction = 0.56\nparticle_density = 2500\n"
      "[friction]\nbarrel = {}\nshaft = {}\nflight = {}\n[operation]\nspeed_rad_s = {}\n"
      "[dem]\nparticle_diameter = 0.001\nnormal_stiffness_mg_over_d = 1.0e4\n"
      "particle_friction = {}\nsolid_fraction_target = 0.56\n{}\n",
      c.name, c.barrel_diameter_m, c.shaft_diameter_m, c.pitch_ratio, c.barrel_friction,
      c.shaft_friction, c.flight_friction, c.speed_rad_s, c.particle_friction, c.dem_extra);
}

}  // namespace screwflow::testing
