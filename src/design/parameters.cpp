// Case keys -> CaseSpec fields, for sweeps and design variables (include/screwflow/design/design.hpp).

#include <algorithm>
#include <cmath>
#include <functional>

#include <fmt/format.h>

#include "screwflow/case/case_io.hpp"
#include "screwflow/design/design.hpp"

namespace screwflow::design {

namespace {

// Keys are applied in ascending stage: absolute geometry first, ratios after it, the rest last.
struct Setter {
  const char* key;
  const char* help;
  int stage;
  std::function<void(CaseSpec&, double)> set;
};

[[noreturn]] void bad(const CaseSpec& c, const std::string& key, double v,
                      const std::string& rule) {
  throw InputError(c.source.empty() ? "(case)" : c.source, key, fmt::format("{}", v), rule);
}

const std::vector<Setter>& setters() {
  static const std::vector<Setter> s = {
      {"geometry.barrel_diameter", "barrel diameter D_b (m); the pitch in m is kept", 0,
       [](CaseSpec& c, double v) { c.geometry.barrel_radius_m = 0.5 * v; }},
      {"geometry.shaft_diameter", "shaft diameter D_s (m)", 0,
       [](CaseSpec& c, double v) { c.geometry.shaft_radius_m = 0.5 * v; }},
      {"geometry.pitch", "pitch p (m)", 0, [](CaseSpec& c, double v) { c.geometry.pitch_m = v; }},
      {"geometry.flight_thickness", "flight thickness (m; DEM only)", 0,
       [](CaseSpec& c, double v) {
         if (!(v >= 0)) bad(c, "geometry.flight_thickness", v, "must be >= 0");
         c.geometry.flight_thickness_m = v;
       }},
      {"geometry.clearance", "flight tip clearance (m; DEM only)", 0,
       [](CaseSpec& c, double v) {
         if (!(v >= 0)) bad(c, "geometry.clearance", v, "must be >= 0");
         c.geometry.clearance_m = v;
       }},
      {"geometry.pitch_ratio", "p / D_b (sets the pitch from the barrel diameter)", 1,
       [](CaseSpec& c, double v) {
         if (!(v > 0) || !std::isfinite(v)) bad(c, "geometry.pitch_ratio", v, "must be > 0");
         c.geometry.pitch_m = v * 2 * c.geometry.barrel_radius_m;
       }},
      {"geometry.shaft_ratio", "D_s / D_b (sets the shaft diameter; not a case-file key)", 1,
       [](CaseSpec& c, double v) {
         if (!(v >= 0 && v < 1)) bad(c, "geometry.shaft_ratio", v, "must be in [0, 1)");
         c.geometry.shaft_radius_m = v * c.geometry.barrel_radius_m;
       }},
      {"material.solid_fraction", "solid fraction nu", 2,
       [](CaseSpec& c, double v) { c.material.solid_fraction = v; }},
      {"material.particle_density", "particle density (kg/m^3)", 2,
       [](CaseSpec& c, double v) { c.material.particle_density_kg_m3 = v; }},
      {"friction.barrel", "mu_b", 2, [](CaseSpec& c, double v) { c.friction.barrel = v; }},
      {"friction.shaft", "mu_s", 2, [](CaseSpec& c, double v) { c.friction.shaft = v; }},
      {"friction.flight", "mu_w", 2, [](CaseSpec& c, double v) { c.friction.flight = v; }},
      {"operation.speed_rpm", "screw speed (rpm)", 2,
       [](CaseSpec& c, double v) { c.operation.speed_rad_s = v * 2 * kPi / 60; }},
      {"operation.speed_rad_s", "screw speed (rad/s)", 2,
       [](CaseSpec& c, double v) { c.operation.speed_rad_s = v; }},
      {"operation.barrel_pressure", "mean barrel pressure (Pa)", 2,
       [](CaseSpec& c, double v) {
         if (!(v > 0) || !std::isfinite(v)) bad(c, "operation.barrel_pressure", v, "must be > 0");
         c.operation.barrel_pressure_pa = v;
       }},
      {"model.lateral_stress_ratio", "K_w of the lateral-stress closure", 2,
       [](CaseSpec& c, double v) {
         if (!(v > 0) || !std::isfinite(v)) bad(c, "model.lateral_stress_ratio", v, "must be > 0");
         c.model.lateral_stress_ratio = v;
       }},
      {"model.nodes", "pressure nodes per surface (whole number in [3, 2001])", 2,
       [](CaseSpec& c, double v) {
         if (!(v >= 3 && v <= 2001 && v == std::floor(v)))
           bad(c, "model.nodes", v, "must be a whole number in [3, 2001]");
         c.model.nodes = static_cast<int>(v);
       }},
  };
  return s;
}

const Setter* find_setter(const std::string& key) {
  for (const auto& s : setters())
    if (key == s.key) return &s;
  return nullptr;
}

std::string known_keys() {
  std::string out;
  for (const auto& s : setters()) out += (out.empty() ? "" : ", ") + std::string(s.key);
  return out;
}

}  // namespace

std::vector<std::pair<std::string, std::string>> parameter_keys() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& s : setters()) out.emplace_back(s.key, s.help);
  return out;
}

std::string canonical_key(const std::string& key) {
  if (find_setter(key)) return key;
  if (key.find('.') == std::string::npos) {
    std::string found;
    for (const auto& s : setters()) {
      const std::string k = s.key;
      if (k.substr(k.find('.') + 1) == key) {
        if (!found.empty())
          throw InputError("(command line)", "parameter", key,
                           "is ambiguous (" + found + " or " + k + "): give the section");
        found = k;
      }
    }
    if (!found.empty()) return found;
  }
  throw InputError("(command line)", "parameter", key,
                   "is not a numeric case key that can be varied; known: " + known_keys());
}

void set_parameters(CaseSpec& c, const std::vector<Assignment>& values) {
  std::vector<std::pair<const Setter*, double>> todo;
  for (const auto& [key, v] : values) {
    const Setter* s = find_setter(canonical_key(key));
    if (!std::isfinite(v)) bad(c, s->key, v, "must be a finite number");
    todo.emplace_back(s, v);
  }
  std::stable_sort(todo.begin(), todo.end(),
                   [](const auto& a, const auto& b) { return a.first->stage < b.first->stage; });
  for (const auto& [s, v] : todo) s->set(c, v);
  validate_case(c);
  if (c.model.kinematics == Kinematics::sheared) validate_sheared_channel(c);
  if (!(c.geometry.flight_thickness_m < c.geometry.pitch_m))
    bad(c, "geometry.pitch", c.geometry.pitch_m, "must be larger than geometry.flight_thickness");
  if (!(c.geometry.clearance_m < c.geometry.gap_m()))
    bad(c, "geometry.shaft_diameter", 2 * c.geometry.shaft_radius_m,
        "leaves a gap smaller than geometry.clearance");
}

}  // namespace screwflow::design
