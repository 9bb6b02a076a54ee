// Case files: TOML -> CaseSpec. The keys and their units are documented in cases/README.md.

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>

#include "reader.hpp"
#include "screwflow/case/case_io.hpp"
#include "sections.hpp"

namespace screwflow {

InputError::InputError(std::string file, std::string key, std::string value, std::string rule)
    : std::runtime_error(file + ": " + (key.empty() ? std::string() : key + " = " + value + ": ") +
                         rule),
      file_(std::move(file)),
      key_(std::move(key)),
      value_(std::move(value)),
      rule_(std::move(rule)) {}

namespace {

using detail::Section;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

// "section.key=value": value in TOML syntax; a bare word that is not TOML is taken as a string.
// Blanks around the key and the value are ignored. Records in origins where the key's value came
// from ("--set key=value"), so that a rule it breaks is blamed on the command line.
void apply_override(toml::table& root, const std::string& text, const std::string& file,
                    std::map<std::string, std::string>& origins) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || trim(text.substr(0, eq)).empty())
    throw InputError("(command line)", "--set", "\"" + text + "\"",
                     "must have the form section.key=value");
  const std::string path = trim(text.substr(0, eq));
  const std::string value = trim(text.substr(eq + 1));
  // The override as a message names it, each side clipped to 40 characters (a key of 50000
  // dotted parts would otherwise be a 100 KB line).
  const auto clip = [](const std::string& t) {
    return t.size() > 40 ? t.substr(0, 40) + "..." : t;
  };
  const std::string origin = "--set " + clip(path) + "=" + clip(value);
  (void)file;
  for (char ch : path)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.'))
      throw InputError(origin, clip(path), clip(value),
                       "is not a key: keys are section.key of letters, digits, '_' and '-'");
  if (static_cast<std::size_t>(std::count(path.begin(), path.end(), '.')) >= kMaxTomlKeyParts)
    throw InputError(origin, path.substr(0, 40) + "...", value,
                     "has more than " + std::to_string(kMaxTomlKeyParts) + " dotted parts");
  check_toml_nesting("v = " + value, origin);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
    if (parsed.size() != 1 || !parsed.get("v")) throw std::invalid_argument("not one value");
  } catch (const std::exception&) {
    // Not TOML: a number TOML cannot hold (1e999, an integer beyond 64 bits), else a string.
    errno = 0;
    char* end = nullptr;
    const double v = value.empty() ? 0.0 : std::strtod(value.c_str(), &end);
    const bool numeric = !value.empty() && end && *end == '\0' &&
                         value.find_first_of("0123456789") != std::string::npos;
    parsed = toml::table{};
    if (numeric && errno == ERANGE && std::abs(v) > 1.0)
      throw InputError(origin, clip(path), clip(value),
                       "is out of range (a number must lie within +-1.8e308)");
    if (numeric && std::isfinite(v))
      parsed.insert_or_assign("v", v);
    else
      parsed.insert_or_assign("v", value);
  }
  std::vector<std::string> parts;
  std::stringstream ss(path);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw InputError(origin, clip(path), clip(value), "has an empty key name");
    parts.push_back(p);
  }
  if (path.back() == '.')
    throw InputError(origin, clip(path), clip(value), "has an empty key name");
  toml::table* t = &root;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    toml::node* n = t->get(parts[i]);
    if (!n) {
      t->insert(parts[i], toml::table{});
      n = t->get(parts[i]);
    }
    if (!n->is_table())
      throw InputError(origin, clip(path), clip(value),
                       "cannot be set: " + parts[i] + " is not a table");
    t = n->as_table();
  }
  t->insert_or_assign(parts.back(), std::move(*parsed.get("v")));
  origins[path] = origin;
}

// name: a label of printable characters (valid UTF-8, no control characters), at most
// kMaxNameBytes bytes. It is written into plots, decks and JSON; the rule keeps every writer safe.
void check_name(Section& top, const std::string& name) {
  const std::string shown = "\"" + detail::printable(name) + "\"";
  if (name.empty()) top.fail("name", shown, "must not be empty");
  if (name.size() > kMaxNameBytes)
    top.fail("name", "(" + std::to_string(name.size()) + " bytes)",
             "must be at most " + std::to_string(kMaxNameBytes) + " bytes long");
  const auto* p = reinterpret_cast<const unsigned char*>(name.data());
  const std::size_t n = name.size();
  for (std::size_t i = 0; i < n;) {
    unsigned cp = p[i];
    int len = cp < 0x80 ? 1 : (cp >> 5) == 6 ? 2 : (cp >> 4) == 14 ? 3 : (cp >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + static_cast<std::size_t>(len) > n)
      top.fail("name", shown, "must be valid UTF-8 text");
    if (len > 1) cp &= 0xffu >> (len + 1);
    for (int k = 1; k < len; ++k) {
      if ((p[i + static_cast<std::size_t>(k)] >> 6) != 2)
        top.fail("name", shown, "must be valid UTF-8 text");
      cp = (cp << 6) | (p[i + static_cast<std::size_t>(k)] & 0x3fu);
    }
    if (cp < 0x20 || (cp >= 0x7f && cp < 0xa0) || cp == 0x2028 || cp == 0x2029)
      top.fail("name", shown,
               "must be printable text: no control characters (newline, tab, escape ...)");
    i += static_cast<std::size_t>(len);
  }
}

void read_geometry(Section s, Geometry& g) {
  g.barrel_radius_m = 0.5 * s.number("barrel_diameter");
  s.require_positive("barrel_diameter", 2 * g.barrel_radius_m);
  g.shaft_radius_m = 0.5 * s.number("shaft_diameter");
  s.require_non_negative("shaft_diameter", 2 * g.shaft_radius_m);
  if (!(g.shaft_radius_m < g.barrel_radius_m))
    s.fail("shaft_diameter", detail::format_number(2 * g.shaft_radius_m),
           "must be smaller than geometry.barrel_diameter = " +
               detail::format_number(2 * g.barrel_radius_m));
  const auto pitch = s.opt_number("pitch");
  const auto ratio = s.opt_number("pitch_ratio");
  if (pitch && ratio)
    s.fail("pitch_ratio", detail::format_number(*ratio),
           "contradicts geometry.pitch: give either pitch (m) or pitch_ratio (pitch / barrel "
           "diameter), not both");
  if (!pitch && !ratio) s.fail("pitch", "(missing)", "is required (or geometry.pitch_ratio)");
  if (pitch) {
    s.require_positive("pitch", *pitch);
    g.pitch_m = *pitch;
  } else {
    s.require_positive("pitch_ratio", *ratio);
    g.pitch_m = *ratio * 2 * g.barrel_radius_m;
  }
  g.flight_thickness_m = s.number_or("flight_thickness", 0.0);
  s.require_non_negative("flight_thickness", g.flight_thickness_m);
  if (!(g.flight_thickness_m < g.pitch_m))
    s.fail("flight_thickness", detail::format_number(g.flight_thickness_m),
           "must be smaller than the pitch");
  g.clearance_m = s.number_or("clearance", 0.0);
  s.require_non_negative("clearance", g.clearance_m);
  if (!(g.clearance_m < g.barrel_radius_m - g.shaft_radius_m))
    s.fail("clearance", detail::format_number(g.clearance_m),
           "must be smaller than the gap (barrel_diameter - shaft_diameter) / 2");
  s.finish();
}

void read_material(Section s, Material& m, MaterialRheology& rheology) {
  m.solid_fraction = s.number("solid_fraction");
  s.require_range("solid_fraction", m.solid_fraction, 0.0, 1.0, true, false);
  m.particle_density_kg_m3 = s.number("particle_density");
  s.require_positive("particle_density", m.particle_density_kg_m3);
  detail::read_bulk_rheology_keys(s, rheology);
  s.finish();
}

void read_friction(Section s, Friction& f) {
  f.barrel = s.number("barrel");
  s.require_non_negative("barrel", f.barrel);
  f.shaft = s.number("shaft");
  s.require_non_negative("shaft", f.shaft);
  f.flight = s.number("flight");
  s.require_non_negative("flight", f.flight);
  s.finish();
}

void read_operation(Section s, Operation& o) {
  const auto rpm = s.opt_number("speed_rpm");
  const auto rad = s.opt_number("speed_rad_s");
  if (rpm && rad)
    s.fail("speed_rad_s", detail::format_number(*rad),
           "contradicts operation.speed_rpm: give one of them, not both");
  if (!rpm && !rad) s.fail("speed_rpm", "(missing)", "is required (or operation.speed_rad_s)");
  if (rpm) {
    s.require_positive("speed_rpm", *rpm);
    o.speed_rad_s = *rpm * 2.0 * kPi / 60.0;
  } else {
    s.require_positive("speed_rad_s", *rad);
    o.speed_rad_s = *rad;
  }
  o.barrel_pressure_pa = s.opt_number("barrel_pressure");
  if (o.barrel_pressure_pa) s.require_positive("barrel_pressure", *o.barrel_pressure_pa);
  o.inlet_head_m = s.opt_number("inlet_head");
  if (o.inlet_head_m) {
    s.require_positive("inlet_head", *o.inlet_head_m);
    if (o.barrel_pressure_pa)
      s.fail("inlet_head", detail::format_number(*o.inlet_head_m),
             "contradicts operation.barrel_pressure: give one pressure model, not both");
  }
  o.length_m = s.opt_number("length");
  if (o.length_m) s.require_positive("length", *o.length_m);
  o.drive_efficiency = s.number_or("drive_efficiency", 1.0);
  s.require_range("drive_efficiency", o.drive_efficiency, 0.0, 1.0, true, false);
  s.finish();
}

Closure parse_closure(Section& s) {
  return *closure_from_name(s.string_or("closure", "frictionless", closure_names()));
}

void read_model(Section s, const std::string& case_dir, ModelOptions& m) {
  m.closure = parse_closure(s);
  m.push = s.string_or("push", "line", {"line", "uniform"}) == "uniform" ? PushShape::uniform
                                                                         : PushShape::line;
  if (auto prior = s.opt_string("prior")) {
    std::filesystem::path p(*prior);
    if (p.is_relative() && !case_dir.empty()) p = std::filesystem::path(case_dir) / p;
    m.prior_path = p.string();
    try {
      check_input_file(m.prior_path, kMaxDataFileBytes, "CSV prior");
    } catch (const InputError& e) {
      s.fail("prior", "\"" + *prior + "\"",
             "must name a readable CSV file (" + m.prior_path + ": " + e.rule() + ")");
    }
  }
  const long long nodes = s.integer_or("nodes", 41);
  if (nodes < 3 || nodes > 2001)
    s.fail("nodes", std::to_string(nodes), "must be a whole number in [3, 2001]");
  m.nodes = static_cast<int>(nodes);
  m.lateral_stress_ratio = s.number_or("lateral_stress_ratio", 1.0);
  s.require_positive("lateral_stress_ratio", m.lateral_stress_ratio);
  if (auto solver = s.opt_string("solver")) {
    if (*solver != "qp" && *solver != "ipopt")
      s.fail("solver", "\"" + *solver + "\"", "must be \"qp\" or \"ipopt\"");
    m.solver = *solver == "qp" ? ModelSolver::qp : ModelSolver::ipopt;
  }
  m.kinematics = s.string_or("kinematics", "rigid-plug", {"rigid-plug", "sheared"}) == "sheared"
                     ? Kinematics::sheared
                     : Kinematics::rigid_plug;
  m.centrifugal_pressure_scale =
      s.string_or("pressure_scale", "given", {"given", "centrifugal"}) == "centrifugal";
  m.nonlocal_amplitude = s.number_or("nonlocal_amplitude", 0.0);
  s.require_non_negative("nonlocal_amplitude", m.nonlocal_amplitude);
  // Measured amplitudes of spheres are 0.4 - 1 (Kamrin and Koval 2012); at 1e5 and above the
  // sheared solver ran for minutes before it failed.
  s.require_range("nonlocal_amplitude", m.nonlocal_amplitude, 0.0, kMaxNonlocalAmplitude, false,
                  false);
  const std::string wall_law =
      s.string_or("wall_law", "contact", {"contact", "layer", "layer-rate"});
  m.wall_layer_law = wall_law != "contact";
  m.wall_layer_rate = wall_law == "layer-rate";
  s.finish();
}

}  // namespace

CaseSpec parse_case(std::string_view toml_text, const std::string& source,
                    const std::vector<std::string>& overrides) {
  toml::table root;
  check_toml_nesting(toml_text, source);
  try {
    root = toml::parse(toml_text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    std::string desc(e.description());
    if (desc.find("floating-point") != std::string::npos &&
        desc.find("could not be interpreted") != std::string::npos)
      desc += " (out of range? a number must lie within +-1.8e308)";
    throw InputError(source, "", "",
                     "malformed TOML at line " + std::to_string(b.line) + ", column " +
                         std::to_string(b.column) + ": " + detail::printable(desc));
  }
  std::map<std::string, std::string> origins;
  for (const auto& o : overrides) apply_override(root, o, source, origins);

  try {
    CaseSpec c;
    c.source = source;
    Section top(&root, "", source);
    const bool from_stdin = source == kStdinSource;
    const std::string stem = from_stdin ? "stdin" : std::filesystem::path(source).stem().string();
    if (auto name = top.opt_string("name")) {
      check_name(top, *name);
      c.name = *name;
    } else {
      // The file name may hold anything a file name can: keep the printable part.
      std::string clean;
      for (char ch : stem) clean += static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f ? '_' : ch;
      if (clean.size() > kMaxNameBytes) clean.resize(kMaxNameBytes);
      c.name = clean.empty() ? "case" : clean;
    }
    const std::string dir =
        from_stdin ? std::string() : std::filesystem::path(source).parent_path().string();
    for (const char* required : {"geometry", "material", "friction", "operation"})
      if (!top.has(required))
        top.fail(required, "(missing)", "section [" + std::string(required) + "] is required");
    read_geometry(top.section("geometry"), c.geometry);
    read_material(top.section("material"), c.material, c.material_rheology);
    read_friction(top.section("friction"), c.friction);
    read_operation(top.section("operation"), c.operation);
    read_model(top.section("model"), dir, c.model);
    {
      Section s = top.section("dem");
      c.dem.present = s.present();
      detail::read_dem_section(s, c.dem);
      s.finish();
    }
    {
      Section s = top.section("conveyor");
      c.conveyor.present = s.present();
      if (s.present()) detail::read_conveyor_section(s, c.geometry, c.conveyor);
      s.finish();
    }
    top.finish();
    validate_case(c);
    detail::resolve_bulk_rheology(c);
    return c;
  } catch (const InputError& e) {
    // A value that came from --set is blamed on the command line, not on the file.
    const auto it = origins.find(e.key());
    if (it != origins.end() && e.file() == source)
      throw InputError(it->second, e.key(), e.value(), e.rule());
    throw;
  }
}

CaseSpec load_case(const std::string& path, const std::vector<std::string>& overrides) {
  const std::string text = read_input_file(path, kMaxCaseFileBytes, "case file");
  return parse_case(text, path == "-" ? std::string(kStdinSource) : path, overrides);
}

}  // namespace screwflow
