#pragma once
// Case texts shared by the design tests.

#include <string>

#include <fmt/format.h>

namespace screwflow::testing {

// The paper's conveyor (D_b = 38 mm, D_s = 13 mm) with the given frictions and closure.
inline std::string conveyor_case(double mub, double mus, double muw, const std::string& closure,
                                 const std::string& extra = "", bool pitch_ratio_key = false) {
  return fmt::format(
      "name = \"design-test\"\n[geometry]\nbarrel_diameter = 0.038\nshaft_diameter = 0.013\n{}\n"
      "[material]\nsolid_fraction = 0.6\nparticle_density = 2500\n"
      "[friction]\nbarrel = {}\nshaft = {}\nflight = {}\n"
      "[operation]\nspeed_rpm = 60\nbarrel_pressure = 2000\n"
      "[model]\nclosure = \"{}\"\n{}\n",
      pitch_ratio_key ? "pitch_ratio = 2.0" : "pitch = 0.076", mub, mus, muw, closure, extra);
}

}  // namespace screwflow::testing
