#include "result_json.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "screwflow/case/friction_json.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/model/balances.hpp"

namespace screwflow::cli {

namespace {
constexpr double kDeg = 180.0 / kPi;
}

nlohmann::json case_json(const CaseSpec& c) {
  const auto& g = c.geometry;
  nlohmann::json j;
  j["geometry"] = {{"barrel_diameter_m", 2 * g.barrel_radius_m},
                   {"shaft_diameter_m", 2 * g.shaft_radius_m},
                   {"pitch_m", g.pitch_m},
                   {"pitch_ratio", g.pitch_ratio()}};
  j["material"] = {{"solid_fraction", c.material.solid_fraction},
                   {"particle_density_kg_m3", c.material.particle_density_kg_m3}};
  j["friction"] = c.friction;  // screwflow/case/friction_json.hpp
  j["operation"] = {{"speed_rad_s", c.operation.speed_rad_s},
                    {"speed_rpm", c.operation.speed_rad_s * 60.0 / (2 * kPi)}};
  if (c.operation.barrel_pressure_pa)
    j["operation"]["barrel_pressure_pa"] = *c.operation.barrel_pressure_pa;
  if (c.operation.inlet_head_m) j["operation"]["inlet_head_m"] = *c.operation.inlet_head_m;
  if (c.operation.length_m) j["operation"]["length_m"] = *c.operation.length_m;
  j["operation"]["drive_efficiency"] = c.operation.drive_efficiency;
  return j;
}

void add_version_keys(nlohmann::json& j) {
  j["schema_version"] = kSchemaVersion;
  j["screwflow_version"] = version();
}

nlohmann::json result_header_json(const std::string& name, Closure used, const CaseSpec& c,
                                  const char* status, const std::string& message) {
  nlohmann::json j;
  add_version_keys(j);
  j["name"] = name;
  j["closure"] = to_string(used);
  j["requested_closure"] = to_string(c.model.closure);
  j["status"] = status;
  j["message"] = message;
  return j;
}

nlohmann::json result_json(const CaseSpec& c, const SolveResult& r) {
  nlohmann::json j = result_header_json(r.name, r.closure, c, to_string(r.status), r.message);
  j["phi_b_deg"] = r.phi_b_rad * kDeg;
  j["alpha_b_deg"] = r.kinematics.alpha_b_rad * kDeg;
  j["pitch_ratio"] = c.geometry.pitch_ratio();
  j["axial_velocity_m_s"] = r.kinematics.axial_velocity_m_s;
  j["scaled_axial_velocity"] = r.kinematics.scaled_axial_velocity;
  j["plug_angular_velocity_rad_s"] = r.kinematics.plug_angular_velocity_rad_s;
  j["barrel_azimuthal_velocity_m_s"] = r.kinematics.barrel_azimuthal_velocity_m_s;
  j["barrel_slip_speed_m_s"] = r.kinematics.barrel_slip_speed_m_s;
  j["screw_slip_rate_rad_s"] = r.kinematics.screw_slip_rate_rad_s;
  j["discharge_m3_s"] = r.discharge.bulk_m3_s;
  j["solids_discharge_m3_s"] = r.discharge.solids_m3_s;
  j["discharge_kg_s"] = r.discharge.mass_kg_s;
  j["discharge_t_h"] = r.discharge.mass_kg_s * 3.6;  // 1 kg/s = 3.6 t/h
  j["plunger_discharge_m3_s"] = r.discharge.plunger_bulk_m3_s;
  j["frictionless_discharge_m3_s"] = r.discharge.frictionless_bulk_m3_s;
  j["volumetric_efficiency"] = r.discharge.volumetric_efficiency;
  j["torque_per_pressure_m3"] = r.torque_per_pressure_m3;
  j["power_per_pressure_m3_s"] = r.power_per_pressure_m3_s;
  if (r.torque_n_m) j["torque_n_m"] = *r.torque_n_m;
  if (r.power_w) j["power_w"] = *r.power_w;
  if (r.barrel_pressure_pa) j["barrel_pressure_pa"] = *r.barrel_pressure_pa;
  if (r.pitches) j["pitches"] = *r.pitches;
  if (r.screw_torque_n_m) j["screw_torque_n_m"] = *r.screw_torque_n_m;
  if (r.drive_power_w) j["drive_power_kw"] = *r.drive_power_w / 1000;
  // K, M are +inf at stick when the flights self-lock (or M without barrel friction): null.
  const auto finite_or_null = [](double v) {
    return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  if (r.k) j["K"] = finite_or_null(*r.k);
  if (r.m) j["M"] = finite_or_null(*r.m);
  if (r.bounds) {
    j["phi_b_min_deg"] = r.bounds->phi_b_min_rad * kDeg;
    j["phi_b_max_deg"] = r.bounds->phi_b_max_rad * kDeg;
    j["discharge_min_m3_s"] = r.bounds->discharge_min_m3_s;
    j["discharge_max_m3_s"] = r.bounds->discharge_max_m3_s;
  }
  const auto& res = r.residuals;
  // The sheared field forms only the exact relation: the six balances are null there.
  const auto formed = [&](double v) {
    return res.formed ? nlohmann::json(v) : nlohmann::json(nullptr);
  };
  j["residuals"] = {{"Fr", formed(res.fr)}, {"Ft", formed(res.ft)}, {"Fz", formed(res.fz)},
                    {"Tr", formed(res.tr)}, {"Tt", formed(res.tt)}, {"Tz", formed(res.tz)},
                    {"exact", res.exact}};
  // Which form the residuals are of: the paper closure reports the printed balances; every other
  // closure the corrected ones, whose (Fr), (Ft), (Tr), (Tt) define the side-face resultants below;
  // the sheared field its own equations ("field").
  j["balances"] = !res.formed ? "field"
                              : to_string(r.closure == Closure::paper ? BalanceForm::paper
                                                                      : BalanceForm::corrected);
  j["phi_b_upper_bound_deg"] = phi_upper_bound_rad(c.geometry, c.friction) * kDeg;
  if (r.side_resultants || r.status == Status::converged || r.status == Status::infeasible) {
    const SideResultants sr = r.side_resultants
                                  ? *r.side_resultants
                                  : side_resultants(c.geometry, c.friction, r.phi_b_rad, r.moments);
    j["side_resultants"] = {
        {"Pbar", sr.pbar}, {"Zbar", sr.zbar}, {"Sr00", sr.sr00}, {"Sr01_plus_Sz10", sr.sr01_sz10}};
  }
  const auto& m = r.moments;
  j["moments"] = {{"Pb0", m.pb0},   {"Pb1", m.pb1},   {"Ps0", m.ps0},   {"Ps1", m.ps1},
                  {"Plw0", m.plw0}, {"Plw1", m.plw1}, {"Plw2", m.plw2}, {"Ptw0", m.ptw0},
                  {"Ptw1", m.ptw1}, {"Ptw2", m.ptw2}, {"Pbar", m.pbar}};
  const auto& p = r.profiles;
  j["pressure_profiles"] = {{"zeta_m", p.zeta_m}, {"barrel", p.barrel},   {"shaft", p.shaft},
                            {"r_m", p.r_m},       {"leading", p.leading}, {"trailing", p.trailing}};
  j["solver"] = {{"name", r.solver.name},
                 {"iterations", r.solver.iterations},
                 {"seconds", r.solver.seconds},
                 {"message", r.solver.message}};
  // What moved: the rigid plug or the sheared field (docs/sheared.md), and its radial profiles.
  j["kinematics"] = to_string(r.kinematics_used);
  j["profiles"] = {{"r_m", r.flow_profiles.r_m},
                   {"v_theta_m_s", r.flow_profiles.v_theta_m_s},
                   {"v_z_m_s", r.flow_profiles.v_z_m_s}};
  if (r.wall_loads) {
    const auto load = [](const WallLoad& w) {
      return nlohmann::json{{"mobilised_friction", w.mobilised_friction},
                            {"mean_normal_stress", w.mean_normal_stress},
                            {"axial_friction", w.axial_friction}};
    };
    j["walls"] = {{"barrel", load(r.wall_loads->barrel)},
                  {"shaft", load(r.wall_loads->shaft)},
                  {"leading", load(r.wall_loads->leading)},
                  {"trailing", load(r.wall_loads->trailing)}};
  }
  if (r.kinematics_used == Kinematics::sheared) {
    const auto& b = c.model.rheology;
    j["rheology"] = {{"mu_s", b.mu_s},       {"mu_2", b.mu_2},
                     {"I_0", b.inertial_i0}, {"particle_diameter_m", b.particle_diameter_m},
                     {"source", b.source},   {"pressure_scale_pa", r.inertial_pressure_scale_pa}};
  }
  j["case"] = case_json(c);
  return j;
}

void require_finite(const nlohmann::json& j, const std::string& path) {
  if (j.is_number_float()) {
    if (!std::isfinite(j.get<double>()))
      throw std::runtime_error("the result holds a non-finite number at '" + path +
                               "'; refusing to report it");
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      require_finite(it.value(), path.empty() ? it.key() : path + "." + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      require_finite(j[i], path + "[" + std::to_string(i) + "]");
  }
}

void flatten(const nlohmann::json& j, const std::string& prefix, nlohmann::json& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) {
      flatten(*it, key, out);
    } else if (!it->is_array()) {
      out[key] = *it;
    }
  }
}

std::string result_table(const CaseSpec& c, const SolveResult& r) {
  const auto& g = c.geometry;
  std::string s;
  auto row = [&](const char* label, double v, const char* unit, const char* f = "{:.6g}") {
    // v == 0 ? 0.0 : v: a negative zero prints as 0, not -0.
    s += fmt::format("  {:<34} {:>14} {}\n", label, fmt::format(fmt::runtime(f), v == 0 ? 0.0 : v),
                     unit);
  };
  s += fmt::format("screwflow solve: {}  ({})\n\n", c.name, c.source);
  s += "Inputs\n";
  row("barrel diameter D_b", 2e3 * g.barrel_radius_m, "mm");
  row("shaft diameter D_s", 2e3 * g.shaft_radius_m, "mm");
  row("pitch p", 1e3 * g.pitch_m, "mm");
  row("pitch ratio p/D_b", g.pitch_ratio(), "-");
  row("solid fraction nu", c.material.solid_fraction, "-");
  row("particle density", c.material.particle_density_kg_m3, "kg/m^3");
  s += fmt::format("  {:<34} {:>14} -\n", "friction barrel / shaft / flight",
                   fmt::format("{:.6g} / {:.6g} / {:.6g}", c.friction.barrel, c.friction.shaft,
                               c.friction.flight));
  row("screw speed", c.operation.speed_rad_s * 60 / (2 * kPi), "rpm");
  if (r.kinematics_used == Kinematics::sheared)
    s += fmt::format("\nResults  (kinematics: sheared, status: {})\n", to_string(r.status));
  else
    s += fmt::format("\nResults  (closure: {}, status: {})\n", to_string(r.closure),
                     to_string(r.status));
  if (!r.message.empty()) s += fmt::format("  {}\n", r.message);
  row("plug angle at barrel phi_b", r.phi_b_rad * kDeg, "deg");
  row("helix angle at barrel alpha_b", r.kinematics.alpha_b_rad * kDeg, "deg");
  if (r.bounds) {
    row("feasible phi_b min", r.bounds->phi_b_min_rad * kDeg, "deg");
    row("feasible phi_b max", r.bounds->phi_b_max_rad * kDeg, "deg");
  }
  for (const auto& [label, v] : {std::pair{"K", r.k}, std::pair{"M", r.m}}) {
    if (!v) continue;
    if (std::isfinite(*v))
      row(label, *v, "-");
    else
      s += fmt::format("  {:<34} {:>14} -\n", label, "infinite");
  }
  row("axial velocity V_a", r.kinematics.axial_velocity_m_s, "m/s");
  row("scaled axial velocity V_a/(w r_b)", r.kinematics.scaled_axial_velocity, "-");
  row("plug angular velocity Omega", r.kinematics.plug_angular_velocity_rad_s, "rad/s");
  row("bulk discharge", r.discharge.bulk_m3_s * 3600, "m^3/h");
  row("solids discharge (paper's Q)", r.discharge.solids_m3_s * 3600, "m^3/h");
  row("mass discharge", r.discharge.mass_kg_s * 3600, "kg/h");
  row("mass discharge", r.discharge.mass_kg_s * 3.6, "t/h");
  row("plunger discharge (Roberts)", r.discharge.plunger_bulk_m3_s * 3600, "m^3/h");
  row("frictionless discharge", r.discharge.frictionless_bulk_m3_s * 3600, "m^3/h");
  row("volumetric efficiency", r.discharge.volumetric_efficiency, "-");
  if (r.wall_loads) {
    s += "  walls: mobilised friction / mean normal stress over the barrel's\n";
    for (const auto& [label, w] :
         {std::pair{"barrel", r.wall_loads->barrel}, std::pair{"shaft", r.wall_loads->shaft},
          std::pair{"leading flight", r.wall_loads->leading},
          std::pair{"trailing (pushing) flight", r.wall_loads->trailing}})
      s += fmt::format("  {:<34} {:>14} -\n", label,
                       fmt::format("{:.4f} / {:.4f}", w.mobilised_friction, w.mean_normal_stress));
  }
  row("torque per barrel pressure", r.torque_per_pressure_m3, "N m/Pa (one pitch)");
  row("power per barrel pressure", r.power_per_pressure_m3_s, "W/Pa (one pitch)");
  if (r.torque_n_m) row("drive torque", *r.torque_n_m, "N m (one pitch)");
  if (r.power_w) row("drive power", *r.power_w, "W (one pitch)");
  if (r.barrel_pressure_pa)
    row(c.operation.inlet_head_m ? "barrel pressure (fill head)" : "barrel pressure",
        *r.barrel_pressure_pa, "Pa");
  if (r.pitches) row("pitches over the length", *r.pitches, "-");
  if (r.screw_torque_n_m) row("screw torque (whole length)", *r.screw_torque_n_m, "N m");
  if (r.drive_power_w)
    row("drive power (length, efficiency)", *r.drive_power_w / 1000, "kW");
  else if (c.operation.length_m)
    s += "  (torque and power over the length need operation.barrel_pressure or "
         "operation.inlet_head)\n";
  return s;
}

}  // namespace screwflow::cli
