// The bulk rheology of the sheared-flow kinematics: [material] mu_s, mu_2, I_0, or the entry of the
// bundled rheology table (cases/rheology.toml, installed to <datadir>/screwflow/cases) whose
// [particles.key] matches the case's [dem] particles. Keys documented in cases/README.md.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "screwflow/case/case_io.hpp"
#include "sections.hpp"

namespace screwflow::detail {

namespace {

// The DEM's default damping when neither dem.restitution nor dem.normal_damping is given: the
// paper's gamma_n = 317 m sqrt(g / d_p) at k_n = 1e6 m g / d_p, i.e. damping ratio
// zeta = 317 / sqrt(2e6) and restitution exp(-pi zeta / sqrt(1 - zeta^2)) = 0.4854962 (the same
// definition as src/dem/parameters.cpp).
double paper_restitution() {
  const double zeta = 317.0 / std::sqrt(2e6);
  return std::exp(-kPi * zeta / std::sqrt(1.0 - zeta * zeta));
}

bool close(double a, double b) {
  return std::abs(a - b) <= 1e-4 * std::max(std::abs(a), std::abs(b)) + 1e-12;
}

// Candidate locations of the table, first existing one wins: $SCREWFLOW_DATA_DIR, the install
// relative to the running executable (<prefix>/bin -> <prefix>/share/screwflow/cases), the source
// tree of a build-tree binary, the configured install prefix.
std::vector<std::string> table_candidates() {
  std::vector<std::string> out;
  if (const char* env = std::getenv("SCREWFLOW_DATA_DIR"); env && *env)
    out.push_back((std::filesystem::path(env) / "rheology.toml").string());
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec)
    out.push_back(
        (exe.parent_path().parent_path() / "share" / "screwflow" / "cases" / "rheology.toml")
            .string());
#ifdef SCREWFLOW_SOURCE_DATA_DIR
  out.push_back(std::string(SCREWFLOW_SOURCE_DATA_DIR) + "/rheology.toml");
#endif
#ifdef SCREWFLOW_INSTALL_DATA_DIR
  out.push_back(std::string(SCREWFLOW_INSTALL_DATA_DIR) + "/rheology.toml");
#endif
  return out;
}

// The case's value of a table key, or nullopt when the case cannot say (the key is unknown here).
std::optional<double> case_number(const CaseSpec& c, const std::string& key) {
  const DemOptions& d = c.dem;
  if (key == "particle_diameter") return d.particle_diameter_m;
  if (key == "particle_density") return c.material.particle_density_kg_m3;
  if (key == "particle_friction") return d.particle_friction;
  if (key == "tangential_stiffness_ratio") return d.tangential_stiffness_ratio;
  if (key == "tangential_damping_ratio") return d.tangential_damping_ratio;
  if (key == "normal_stiffness_mg_over_d") {
    if (d.normal_stiffness_mg_over_d) return *d.normal_stiffness_mg_over_d;
    if (d.normal_stiffness_n_m && d.gravity_m_s2 > 0) {
      const double dp = d.particle_diameter_m;
      const double m = c.material.particle_density_kg_m3 * kPi * dp * dp * dp / 6.0;
      return *d.normal_stiffness_n_m * dp / (m * d.gravity_m_s2);
    }
    return std::nullopt;
  }
  if (key == "restitution") {
    if (d.restitution) return *d.restitution;
    if (!d.normal_damping_n_s_m) return paper_restitution();
    return std::nullopt;
  }
  return std::nullopt;
}

// Empty when the entry's key matches the case, else the first difference ("dem.x = a (table b)").
std::string mismatch(const CaseSpec& c, const toml::table& key) {
  for (const auto& [k, node] : key) {
    const std::string name(k.str());
    if (name == "size_distribution") {
      const auto* arr = node.as_array();
      const auto& mine = c.dem.size_distribution;
      bool same = arr && arr->size() == mine.size();
      for (std::size_t i = 0; same && i < mine.size(); ++i) {
        const auto* pair = (*arr)[i].as_array();
        same = pair && pair->size() == 2 && (*pair)[0].value<double>() &&
               (*pair)[1].value<double>() && close(*(*pair)[0].value<double>(), mine[i].first) &&
               close(*(*pair)[1].value<double>(), mine[i].second);
      }
      if (!same) return "dem.size_distribution differs";
      continue;
    }
    const auto table_value = node.value<double>();
    const auto mine = case_number(c, name);
    if (!table_value) return "the table's key " + name + " is not a number";
    if (!mine) return "dem." + name + " is not known for this case";
    if (!close(*table_value, *mine)) {
      const std::string section = name == "particle_density" ? "material." : "dem.";
      return section + name + " = " + format_number(*mine) + " (table " +
             format_number(*table_value) + ")";
    }
  }
  return {};
}

// A wall-layer curve [[x, f], ...] of [material]: at least one pair, and the rules of
// SlipLimitCurve::check() (x strictly increasing, f >= 0; opt_pairs has refused non-finite numbers).
// lateral: the x values are the lateral stress ratio K (else the strain rate E), for the message.
SlipLimitCurve read_curve(Section& s, const char* key, bool lateral = true) {
  SlipLimitCurve out;
  const auto pairs = s.opt_pairs(key);
  if (!pairs) return out;
  if (pairs->empty()) s.fail(key, "[]", "must hold at least one [K, f] pair");
  for (const auto& [x, f] : *pairs) {
    out.ratio.push_back(x);
    out.slip_limit.push_back(f);
  }
  const SlipLimitCheck bad = out.check();
  if (bad.ok()) return out;
  const std::size_t i = bad.index;
  const std::string pair =
      "[" + format_number(out.ratio[i]) + ", " + format_number(out.slip_limit[i]) + "]";
  if (bad.broken == SlipLimitRule::increasing_ratio)
    s.fail(key, pair,
           std::string(lateral ? "the lateral stress ratios K" : "the strain rates E") +
               " must be strictly increasing (after " + (lateral ? "K" : "E") + " = " +
               format_number(out.ratio[i - 1]) + ")");
  if (bad.broken == SlipLimitRule::valid_slip_limit)
    s.fail(key, pair, "the slip limit f must be >= 0");
  s.fail(key, pair, "must hold finite numbers");
}

// The numbers of array key in a rheology-table entry (integers or floats), or an empty vector when
// the key is absent.
std::vector<double> table_numbers(const toml::table& t, const char* key, const std::string& path,
                                  const std::string& where) {
  std::vector<double> out;
  const toml::node* n = t.get(key);
  if (!n) return out;
  const auto* arr = n->as_array();
  if (!arr || arr->empty())
    throw InputError(path, where + "." + key, format_value(*n),
                     "must be a non-empty array of numbers");
  for (const auto& e : *arr) {
    const auto v = e.value<double>();
    if (!v || !std::isfinite(*v))
      throw InputError(path, where + "." + key, format_value(*n), "must hold finite numbers");
    out.push_back(*v);
  }
  return out;
}

// The wall entry's lateral_ratio and lateral_slip_limit as a curve (empty when the entry has
// neither), checked by SlipLimitCurve::check() (equal lengths, ratio strictly increasing, slip
// limits >= 0; table_numbers has refused non-finite numbers).
// (x_key, f_key): lateral_ratio and lateral_slip_limit, or strain_rate and strain_rate_slip_limit.
SlipLimitCurve table_curve(const toml::table& wall, const std::string& path,
                           const std::string& where, const char* x_key, const char* f_key) {
  SlipLimitCurve c;
  c.ratio = table_numbers(wall, x_key, path, where);
  c.slip_limit = table_numbers(wall, f_key, path, where);
  const SlipLimitCheck bad = c.check();
  const std::size_t i = bad.index;
  switch (bad.broken) {
    case SlipLimitRule::none:
      return c;
    case SlipLimitRule::equal_lengths:
      throw InputError(path, where + "." + f_key, std::to_string(c.slip_limit.size()) + " values",
                       "must have as many values as " + std::string(x_key) + " (" +
                           std::to_string(c.ratio.size()) + ")");
    case SlipLimitRule::finite_ratio:
      throw InputError(path, where + "." + x_key, format_number(c.ratio[i]), "must be finite");
    case SlipLimitRule::increasing_ratio:
      throw InputError(path, where + "." + x_key, format_number(c.ratio[i]),
                       "must be strictly increasing");
    case SlipLimitRule::valid_slip_limit:
      break;
  }
  throw InputError(path, where + "." + f_key, format_number(c.slip_limit[i]), "must be >= 0");
}

// The bundled rheology table, parsed, and the entry that matches the case's [dem] particles.
struct TableEntry {
  std::string path, name;
  toml::table root;
  const toml::table* entry = nullptr;
};

void find_entry(const CaseSpec& c, const std::string& file, TableEntry& out) {
  std::vector<std::string> tried = table_candidates();
  for (const auto& p : tried) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(p, ec)) {
      out.path = p;
      break;
    }
  }
  if (out.path.empty()) {
    std::string list;
    for (const auto& p : tried) list += (list.empty() ? "" : ", ") + p;
    throw InputError(file, "model.kinematics", "\"sheared\"",
                     "the bundled rheology table rheology.toml was not found (looked in " + list +
                         "; set SCREWFLOW_DATA_DIR to its directory), or give [material] mu_s, "
                         "mu_2, I_0");
  }
  const std::string text = read_input_file(out.path, kMaxCaseFileBytes, "rheology table");
  check_toml_nesting(text, out.path);
  try {
    out.root = toml::parse(text, out.path);
  } catch (const toml::parse_error& e) {
    throw InputError(out.path, "", "", "malformed TOML: " + printable(e.description()));
  }
  std::string closest;
  if (const auto* sets = out.root["particles"].as_array()) {
    for (const auto& entry : *sets) {
      const auto* t = entry.as_table();
      if (!t) continue;
      const auto* key = (*t)["key"].as_table();
      const auto* bulk = (*t)["bulk"].as_table();
      if (!key || !bulk) continue;
      const std::string why = mismatch(c, *key);
      const std::string name = (*t)["name"].value_or(std::string("(unnamed)"));
      if (!why.empty()) {
        if (closest.empty()) closest = name + ": " + why;
        continue;
      }
      out.entry = t;
      out.name = name;
      return;
    }
  }
  throw InputError(file, "dem", "(particle set)",
                   "model.kinematics = \"sheared\" needs the rheology of these particles, and "
                   "no entry of " +
                       out.path + " matches them" + (closest.empty() ? "" : " (" + closest + ")") +
                       ": calibrate them with `screwflow rheometry CASE --out DIR` and add the "
                       "result to the table, or give [material] mu_s, mu_2, I_0");
}

// The [material] wall-layer curve keys, the member each fills and its variable: every wall's, the
// barrel's, the shaft's and the flight's curve f(K), then the same four f(E).
struct CurveKey {
  const char* key;
  SlipLimitCurve MaterialRheology::*curve;
  bool lateral;  // f(K) ("layer"), else f(E) ("layer-rate")
};
constexpr CurveKey kCurveKeys[8] = {
    {"wall_lateral_slip_limit", &MaterialRheology::wall_lateral, true},
    {"barrel_lateral_slip_limit", &MaterialRheology::barrel_lateral, true},
    {"shaft_lateral_slip_limit", &MaterialRheology::shaft_lateral, true},
    {"flight_lateral_slip_limit", &MaterialRheology::flight_lateral, true},
    {"wall_strain_rate_slip_limit", &MaterialRheology::wall_rate, false},
    {"barrel_strain_rate_slip_limit", &MaterialRheology::barrel_rate, false},
    {"shaft_strain_rate_slip_limit", &MaterialRheology::shaft_rate, false},
    {"flight_strain_rate_slip_limit", &MaterialRheology::flight_rate, false}};

// The four keys of one variable (every wall, barrel, shaft, flight).
const CurveKey* curve_keys(bool lateral) {
  return kCurveKeys + (lateral ? 0 : 4);
}

// A curve key given for the other law (or for "contact") would be ignored: refused.
void reject_curves_of_another_law(const CaseSpec& c, const std::string& file) {
  const MaterialRheology& m = c.material_rheology;
  const bool use_rate = c.model.wall_layer_law && c.model.wall_layer_rate;
  const bool use_lateral = c.model.wall_layer_law && !c.model.wall_layer_rate;
  for (const CurveKey& k : kCurveKeys) {
    if ((k.lateral ? use_lateral : use_rate) || (m.*k.curve).empty()) continue;
    throw InputError(file, std::string("material.") + k.key, "(a curve)",
                     k.lateral ? "is used only with model.wall_law = \"layer\" (\"contact\", the "
                                 "default, keeps Coulomb walls at the [friction] coefficients; "
                                 "\"layer-rate\" reads the *_strain_rate_slip_limit curves)"
                               : "is used only with model.wall_law = \"layer-rate\" (\"contact\", "
                                 "the default, keeps Coulomb walls at the [friction] coefficients; "
                                 "\"layer\" reads the *_lateral_slip_limit curves)");
  }
}

// A wall of the screw: its contact friction, its own [material] curve (else every wall's) and the
// curve resolved for it.
struct LayerWall {
  const char* name;
  double friction;
  const SlipLimitCurve* own;
  SlipLimitCurve* out;
};
std::array<LayerWall, 3> layer_walls(CaseSpec& c, const CurveKey* given) {
  const MaterialRheology& m = c.material_rheology;
  BulkRheology& b = c.model.rheology;
  return {{{"barrel", c.friction.barrel, &(m.*given[1].curve), &b.barrel_layer},
           {"shaft", c.friction.shaft, &(m.*given[2].curve), &b.shaft_layer},
           {"flight", c.friction.flight, &(m.*given[3].curve), &b.flight_layer}}};
}

// Each wall's curve from [material]: its own key, else the every-wall key.
void curves_from_material(const MaterialRheology& m, const CurveKey* given,
                          const std::array<LayerWall, 3>& walls) {
  for (const auto& w : walls) *w.out = w.own->empty() ? m.*given[0].curve : *w.own;
}

// Each wall with friction from the table entry of the [dem] particles: the [[particles.wall]]
// entry of its contact friction, its (x_key, f_key) arrays (none: no curve).
void curves_from_table(const CaseSpec& c, const std::string& file, TableEntry& table, bool use_rate,
                       const std::string& law_name, const std::array<LayerWall, 3>& walls) {
  const std::string variable = use_rate ? "strain_rate" : "lateral";
  if (!c.dem.present)
    throw InputError(file, "model.wall_law", law_name,
                     "needs the wall-layer curves: [material] wall_" + variable +
                         "_slip_limit = [[x, f], ...] (or barrel_, shaft_, flight_" + variable +
                         "_slip_limit), or a [dem] section whose particles are in the rheology "
                         "table");
  if (!table.entry) find_entry(c, file, table);
  const auto* entries = (*table.entry)["wall"].as_array();
  if (!entries) return;
  const char* x_key = use_rate ? "strain_rate" : "lateral_ratio";
  const char* f_key = use_rate ? "strain_rate_slip_limit" : "lateral_slip_limit";
  for (const auto& w : walls) {
    if (!(w.friction > 0)) continue;
    for (const auto& e : *entries) {
      const auto* t = e.as_table();
      const auto f = t ? (*t)["friction"].value<double>() : std::nullopt;
      if (!f || !close(*f, w.friction)) continue;
      *w.out = table_curve(
          *t, table.path, "particles.wall (" + table.name + ", friction " + format_number(*f) + ")",
          x_key, f_key);
      break;
    }
  }
}

// " (barrel, ...)" the walls on the layer law (friction > 0 and a curve), "; contact friction:
// shaft, ..." the others.
std::string wall_lists(const std::array<LayerWall, 3>& walls) {
  std::string layer, contact;
  for (const auto& w : walls) {
    std::string& list = w.friction > 0 && !w.out->empty() ? layer : contact;
    list += (list.empty() ? "" : ", ") + std::string(w.name);
  }
  std::string out = " (" + (layer.empty() ? std::string("no wall") : layer) + ")";
  if (!contact.empty()) out += "; contact friction: " + contact;
  return out;
}

// The wall-layer law's curves (model.wall_law = "layer" f(K), "layer-rate" f(E)): from [material]
// when any curve key of that variable is given (a wall without one keeps Coulomb at its contact
// friction), else from the table entry of the [dem] particles, each wall matched by its contact
// friction to a [[particles.wall]] entry with the variable's two arrays (no such entry: Coulomb at
// its contact friction).
void resolve_wall_law(CaseSpec& c, const std::string& file, TableEntry& table) {
  reject_curves_of_another_law(c, file);
  BulkRheology& b = c.model.rheology;
  if (!c.model.wall_layer_law) {
    b.wall_source = "contact friction";
    return;
  }
  const bool use_rate = c.model.wall_layer_rate;
  const std::string law_name = use_rate ? "\"layer-rate\"" : "\"layer\"";
  if (use_rate && !(b.particle_diameter_m > 0))
    throw InputError(file, "model.wall_law", law_name,
                     "needs the grain size d_p of E = (s_hat.D.s_hat) d_p / |s|: give "
                     "material.particle_diameter (m) or a [dem] section");
  const MaterialRheology& m = c.material_rheology;
  const CurveKey* given = curve_keys(!use_rate);
  const auto walls = layer_walls(c, given);
  const std::string law = use_rate ? "layer law f(E)" : "layer law f(K)";
  if (std::any_of(given, given + 4, [&](const CurveKey& k) { return !(m.*k.curve).empty(); })) {
    curves_from_material(m, given, walls);
    b.wall_source = law + " from [material]";
  } else {
    curves_from_table(c, file, table, use_rate, law_name, walls);
    b.wall_source = law + " from " + table.path + ": " + table.name;
  }
  b.wall_source += wall_lists(walls);
}

}  // namespace

void read_bulk_rheology_keys(Section& s, MaterialRheology& m) {
  m.mu_s = s.opt_number("mu_s");
  m.mu_2 = s.opt_number("mu_2");
  m.inertial_i0 = s.opt_number("I_0");
  const auto dp = s.opt_number("particle_diameter");
  if (m.mu_s) s.require_positive("mu_s", *m.mu_s);
  if (m.mu_2 && m.mu_s && !(*m.mu_2 >= *m.mu_s))
    s.fail("mu_2", format_number(*m.mu_2),
           "must be >= material.mu_s = " + format_number(*m.mu_s) + " (mu(I) rises with I)");
  if (m.inertial_i0) s.require_positive("I_0", *m.inertial_i0);
  if (m.mu_2 && m.mu_s && *m.mu_2 > *m.mu_s && !m.inertial_i0)
    s.fail("mu_2", format_number(*m.mu_2), "needs material.I_0 as well (mu_2 > mu_s)");
  if (dp) {
    s.require_positive("particle_diameter", *dp);
    m.particle_diameter_m = *dp;
  }
  for (const CurveKey& k : kCurveKeys) m.*k.curve = read_curve(s, k.key, k.lateral);
}

namespace {

// The wall-layer keys act only on the sheared model; with the rigid plug they would be ignored.
void reject_wall_law_without_sheared(const CaseSpec& c, const std::string& file) {
  if (c.model.wall_layer_law)
    throw InputError(file, "model.wall_law", c.model.wall_layer_rate ? "layer-rate" : "layer",
                     "applies only to model.kinematics = \"sheared\"");
  const MaterialRheology& m = c.material_rheology;
  for (const CurveKey& k : kCurveKeys)
    if (!(m.*k.curve).empty())
      throw InputError(file, std::string("material.") + k.key, "[[...]]",
                       "a wall-layer curve applies only to model.kinematics = \"sheared\"");
}

}  // namespace

void resolve_bulk_rheology(CaseSpec& c) {
  const std::string file = c.source.empty() ? "(case)" : c.source;
  if (c.model.kinematics != Kinematics::sheared) {
    reject_wall_law_without_sheared(c, file);
    return;
  }
  validate_sheared_channel(c);
  BulkRheology& b = c.model.rheology;
  const MaterialRheology& m = c.material_rheology;
  b.present = true;
  TableEntry table;
  if ((m.mu_2 || m.inertial_i0) && !m.mu_s)
    throw InputError(file, m.mu_2 ? "material.mu_2" : "material.I_0",
                     format_number(m.mu_2 ? *m.mu_2 : *m.inertial_i0),
                     "needs material.mu_s (the quasi-static bulk friction) as well");
  if (m.mu_s) {
    b.mu_s = *m.mu_s;
    b.mu_2 = m.mu_2.value_or(b.mu_s);
    b.inertial_i0 = m.inertial_i0.value_or(1.0);
    b.particle_diameter_m = m.particle_diameter_m ? *m.particle_diameter_m
                            : c.dem.present       ? c.dem.particle_diameter_m
                                                  : 0.0;
    b.source = "[material]";
    if (b.mu_2 > b.mu_s && !(b.particle_diameter_m > 0))
      throw InputError(file, "material.mu_2", format_number(b.mu_2),
                       "a rate-dependent bulk (mu_2 > mu_s) needs the grain size for the inertial "
                       "number: give material.particle_diameter (m) or a [dem] section");
    resolve_wall_law(c, file, table);
    return;
  }
  if (!c.dem.present)
    throw InputError(file, "material.mu_s", "(missing)",
                     "model.kinematics = \"sheared\" needs the bulk rheology: give [material] "
                     "mu_s (and mu_2, I_0), or a [dem] section whose particles are in the "
                     "rheology table (calibrate new particles with `screwflow rheometry CASE "
                     "--out DIR`)");
  find_entry(c, file, table);
  const auto* bulk = (*table.entry)["bulk"].as_table();
  const auto mu_s = (*bulk)["mu_s"].value<double>();
  const auto mu_2 = (*bulk)["mu_2"].value<double>();
  const auto i0 = (*bulk)["I_0"].value<double>();
  // An entry pasted from a rheometry run whose mu(I) was not fitted (too few points, or no
  // convergence) holds no parameters: say why rather than only that they are missing.
  if ((*bulk)["mu_fit_ok"].value<bool>() == std::optional<bool>(false))
    throw InputError(table.path, "particles.bulk.mu_fit_ok", "false",
                     "the entry " + table.name + " has no mu(I) fit (" +
                         (*bulk)["mu_fit_message"].value_or(std::string("no message")) +
                         "): rerun screwflow rheometry with more --points");
  if (!mu_s || !mu_2 || !i0 || !(*mu_s > 0) || !(*mu_2 >= *mu_s) || !(*i0 > 0))
    throw InputError(table.path, "particles.bulk", table.name,
                     "needs numbers mu_s > 0, mu_2 >= mu_s and I_0 > 0");
  b.mu_s = *mu_s;
  b.mu_2 = *mu_2;
  b.inertial_i0 = *i0;
  b.particle_diameter_m = c.dem.particle_diameter_m;
  b.source = table.path + ": " + table.name;
  resolve_wall_law(c, file, table);
}

}  // namespace screwflow::detail
