// screwflow validate: every closure against every DEM dataset of a campaign.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>

#include <toml++/toml.h>

#include "screwflow/case/case_io.hpp"
#include "screwflow/core/kinematics.hpp"
#include "screwflow/dem/output.hpp"
#include "screwflow/model/balances.hpp"
#include "screwflow/validate/validate.hpp"

namespace screwflow {

namespace fs = std::filesystem;

const char* to_string(FrictionSource s) {
  return s == FrictionSource::mobilised ? "mobilised" : "contact";
}

bool ValidationReport::all_pass() const {
  return std::all_of(cases.begin(), cases.end(), [](const auto& c) { return !c.judged || c.pass; });
}

namespace {

// The closures judged, in report order: a closure of the case (its name is the report name), and two
// variants with their own report names ("least-squares-dem" also takes the dataset's walls.csv as
// prior, "calibrated" is lateral-stress with the fitted K_w).
struct JudgedClosure {
  Closure closure;
  const char* variant;  // nullptr: the closure itself, reported by to_string(closure)
  std::string name() const { return variant ? variant : to_string(closure); }
};
constexpr JudgedClosure kClosures[] = {{Closure::frictionless, nullptr},
                                       {Closure::isotropic, nullptr},
                                       {Closure::darnell_mol, nullptr},
                                       {Closure::least_squares, nullptr},
                                       {Closure::least_squares, "least-squares-dem"},
                                       {Closure::lateral_stress, "calibrated"},
                                       {Closure::bounds, nullptr}};

ValidationSettings read_settings(const std::string& file) {
  toml::table t;
  try {
    const std::string text = read_input_file(file, kMaxCaseFileBytes, "campaign settings file");
    check_toml_nesting(text, file);
    t = toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(file, "(file)", "",
                     std::string(e.description()) + " at line " + std::to_string(b.line) +
                         ", column " + std::to_string(b.column));
  }
  ValidationSettings s;
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (key == "tolerance") {
      const auto x = v.value<double>();
      if (!x || !(*x > 0) || !std::isfinite(*x))
        throw InputError(file, key, "", "must be a finite number > 0");
      s.tolerance = *x;
    } else if (key == "judged") {
      const auto x = v.value<std::string>();
      std::string names;
      for (const auto& e : kClosures) names += std::string(names.empty() ? "" : ", ") + e.name();
      const bool known = x && std::any_of(std::begin(kClosures), std::end(kClosures),
                                          [&](const JudgedClosure& e) { return *x == e.name(); });
      if (!known) throw InputError(file, key, x.value_or(""), "must be one of " + names);
      s.judged = *x;
    } else if (key == "judged_friction") {
      const auto x = v.value<std::string>();
      if (!x || (*x != "contact" && *x != "mobilised"))
        throw InputError(file, key, x.value_or(""), "must be \"contact\" or \"mobilised\"");
      s.judged_friction = *x == "mobilised" ? FrictionSource::mobilised : FrictionSource::contact;
    } else if (key == "calibration") {
      const auto* a = v.as_array();
      if (!a) throw InputError(file, key, "", "must be an array of dataset names");
      for (const auto& e : *a) {
        const auto x = e.value<std::string>();
        if (!x) throw InputError(file, key, "", "must be an array of dataset names");
        s.calibration.push_back(*x);
      }
    } else {
      throw InputError(file, key, "",
                       "is not a known key (tolerance, judged, judged_friction, "
                       "calibration)");
    }
  }
  return s;
}

// The flight friction the plug feels is one coefficient on both faces; weight the two faces'
// mobilised friction by their normal load.
Friction mobilised_friction(const dem::DemSummary& s) {
  Friction f;
  f.barrel = s.mobilised_friction.barrel;
  f.shaft = s.mobilised_friction.shaft;
  const double wl = std::max(0.0, s.moments.plw0), wt = std::max(0.0, s.moments.ptw0);
  f.flight =
      wl + wt > 0
          ? (wl * s.mobilised_friction.leading + wt * s.mobilised_friction.trailing) / (wl + wt)
          : 0.5 * (s.mobilised_friction.leading + s.mobilised_friction.trailing);
  // Round-off of a frictionless wall's shear sum can be -1e-19: friction is never negative.
  for (double* mu : {&f.barrel, &f.shaft, &f.flight}) *mu = *mu < 1e-9 ? 0.0 : *mu;
  return f;
}

struct Loaded {
  std::string name, dir;
  CaseSpec spec;
  dem::DemSummary dem;
  Friction mobilised;
};

Prediction predict(const Loaded& d, const std::string& closure, FrictionSource src,
                   double calibrated_kw) {
  CaseSpec c = d.spec;
  if (src == FrictionSource::mobilised) c.friction = d.mobilised;
  c.model.prior_path.clear();
  for (const auto& e : kClosures)
    if (closure == e.name()) c.model.closure = e.closure;
  if (closure == "least-squares-dem") c.model.prior_path = (fs::path(d.dir) / "walls.csv").string();
  if (closure == "calibrated") c.model.lateral_stress_ratio = calibrated_kw;
  Prediction p;
  p.closure = closure;
  p.friction = src;
  SolveResult r;
  try {
    // frictionless: the closed form whatever the screw friction (the paper's analysis).
    r = solve(c);
  } catch (const InputError& e) {  // e.g. a walls.csv the prior reader rejects
    p.status = Status::failed;
    p.message = e.what();
    return p;
  }
  p.status = r.status;
  p.message = r.message;
  p.phi_b_deg = r.phi_b_rad * 180 / kPi;  // bounds: the upper end of the range
  p.scaled_axial_velocity = r.kinematics.scaled_axial_velocity;
  if (r.bounds)
    p.scaled_axial_velocity_min = scaled_axial_velocity(c.geometry, r.bounds->phi_b_min_rad);
  const double v = d.dem.scaled_axial_velocity;
  p.relative_error = v != 0 ? (p.scaled_axial_velocity - v) / v : 0.0;
  return p;
}

// Predictions and checks of one dataset.
DatasetValidation validate_dataset(const ValidationSettings& settings, const Loaded& l,
                                   const double kw[2]);

}  // namespace

ValidationReport validate_campaign(const std::string& directory) {
  const std::string settings_file = (fs::path(directory) / "datasets.toml").string();
  if (!fs::is_regular_file(settings_file))
    throw InputError(settings_file, "(file)", "",
                     "is missing: a campaign directory needs datasets.toml");
  ValidationReport rep;
  rep.directory = directory;
  rep.settings = read_settings(settings_file);

  std::vector<Loaded> data;
  std::vector<fs::path> dirs;
  // Without exceptions: a symbolic-link loop among the entries was an uncaught filesystem_error.
  std::error_code list_ec;
  for (fs::directory_iterator it(directory, list_ec), end; !list_ec && it != end;
       it.increment(list_ec)) {
    std::error_code e1, e2;
    if (it->is_directory(e1) && fs::exists(it->path() / "summary.json", e2))
      dirs.push_back(it->path());
  }
  if (list_ec)
    throw InputError(directory, "(directory)", "", "cannot be listed: " + list_ec.message());
  // A dataset's name is printed in the report: control characters (an escape sequence, a
  // newline) would reach the terminal.
  for (const auto& d : dirs) {
    const std::string name = d.filename().string();
    const std::string shown = printable(name);
    if (shown != name)
      throw InputError(d.parent_path().string(), "(dataset name)", shown,
                       "must be printable: no control characters (newline, tab, escape ...)");
  }
  std::sort(dirs.begin(), dirs.end());
  for (const auto& d : dirs) {
    Loaded l;
    l.name = d.filename().string();
    l.dir = d.string();
    l.spec = load_case((d / "case.toml").string());
    try {
      l.dem = dem::read_dem_summary(d.string());
    } catch (const InputError&) {
      throw;  // names the file, the key and the rule already
    } catch (const std::exception& e) {
      throw InputError((d / "summary.json").string(), "(file)", "", e.what());
    }
    l.mobilised = mobilised_friction(l.dem);
    data.push_back(std::move(l));
  }
  if (data.empty())
    throw InputError(directory, "(directory)", "",
                     "holds no dataset (sub-directory with summary.json)");
  for (const auto& n : rep.settings.calibration)
    if (std::none_of(data.begin(), data.end(), [&](const Loaded& l) { return l.name == n; }))
      throw InputError(settings_file, "calibration", n, "names no dataset in the directory");

  // The calibrated closure, once per friction source.
  double kw[2] = {1.0, 1.0};
  if (!rep.settings.calibration.empty()) {
    for (FrictionSource src : {FrictionSource::contact, FrictionSource::mobilised}) {
      std::vector<CaseSpec> cs;
      std::vector<PressureMoments> ms;
      for (const auto& l : data) {
        if (std::find(rep.settings.calibration.begin(), rep.settings.calibration.end(), l.name) ==
            rep.settings.calibration.end())
          continue;
        if (l.dem.status != "completed") continue;  // a failed run's pressures are not data
        CaseSpec c = l.spec;
        if (src == FrictionSource::mobilised) c.friction = l.mobilised;
        cs.push_back(c);
        ms.push_back(l.dem.moments);
      }
      if (cs.empty())
        throw InputError(settings_file, "calibration", "",
                         "no calibration dataset completed its DEM run");
      CalibrationResult cal = calibrate_lateral_stress(cs, ms);
      cal.friction = src;
      kw[static_cast<int>(src)] = cal.lateral_stress_ratio;
      rep.calibrations.push_back(cal);
    }
  }

  // The datasets in parallel (the closures solve() runs here are thread-safe; Ipopt's wait on its
  // lock), each into its own slot: the report does not depend on the thread count.
  rep.cases.resize(data.size());
  std::vector<std::exception_ptr> errors(data.size());
  const long count = static_cast<long>(data.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (long i = 0; i < count; ++i) {
    try {
      rep.cases[static_cast<std::size_t>(i)] =
          validate_dataset(rep.settings, data[static_cast<std::size_t>(i)], kw);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  return rep;
}

namespace {

DatasetValidation validate_dataset(const ValidationSettings& settings, const Loaded& l,
                                   const double kw[2]) {
  {
    DatasetValidation v;
    v.name = l.name;
    v.directory = l.dir;
    v.pitch_ratio = l.spec.geometry.pitch_ratio();
    v.friction = l.spec.friction;
    v.gravity = l.spec.dem.gravity;
    v.dem.scaled_axial_velocity = l.dem.scaled_axial_velocity;
    v.dem.scaled_axial_velocity_stderr = l.dem.scaled_axial_velocity_stderr;
    v.dem.phi_b_deg = l.dem.phi_b_deg;
    v.dem.solid_fraction = l.dem.solid_fraction;
    v.dem.moments = l.dem.moments;
    v.dem.mobilised = l.mobilised;
    v.dem.particles = l.dem.particles;
    v.calibration_case = std::find(settings.calibration.begin(), settings.calibration.end(),
                                   l.name) != settings.calibration.end();
    for (FrictionSource src : {FrictionSource::contact, FrictionSource::mobilised})
      for (const auto& e : kClosures) {
        if (e.name() == "calibrated" && settings.calibration.empty()) continue;
        v.predictions.push_back(predict(l, e.name(), src, kw[static_cast<int>(src)]));
      }
    const Geometry& g = l.spec.geometry;
    const double phi = l.dem.phi_b_deg * kPi / 180;
    const SideResultants side = side_resultants(g, l.mobilised, phi, l.dem.moments);
    const BalanceResiduals res = corrected_residuals(g, l.mobilised, phi, l.dem.moments, side);
    v.fz_residual = res.fz / (g.barrel_radius_m * g.pitch_m);
    v.exact_residual = res.exact / (g.barrel_radius_m * g.barrel_radius_m * g.pitch_m);
    v.rigid_plug_scaled_axial_velocity = scaled_axial_velocity(g, phi);
    v.dem_status = l.dem.status;
    v.dem_message = l.dem.message;
    v.judged = l.dem.status == "completed";
    v.pass = false;
    for (const auto& p : v.predictions)
      if (p.closure == settings.judged && p.friction == settings.judged_friction) {
        const double allowed = std::max(settings.tolerance * std::abs(v.dem.scaled_axial_velocity),
                                        2 * v.dem.scaled_axial_velocity_stderr);
        v.pass = p.status == Status::converged &&
                 std::abs(p.scaled_axial_velocity - v.dem.scaled_axial_velocity) <= allowed;
      }
    return v;
  }
}

}  // namespace

}  // namespace screwflow
