// summary.json, profiles.csv and walls.csv: writers and readers (see output.hpp).

#include "screwflow/dem/output.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "screwflow/case/case_io.hpp"
#include "screwflow/case/friction_json.hpp"
#include "screwflow/case/walls_csv.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "screwflow/report/gnuplot.hpp"
#include "summary_json.hpp"

namespace screwflow::dem {

namespace {

using nlohmann::json;

std::string num(double v) {
  if (!std::isfinite(v)) return "nan";
  return fmt::format("{}", v);
}

std::string read_text(const std::string& path) {
  // A regular file below the data-file limit (screwflow/case/case_io.hpp); InputError otherwise.
  return read_input_file(path, kMaxDataFileBytes, "DEM result file");
}

std::vector<std::vector<std::string>> read_csv(const std::string& path, const std::string& header) {
  std::istringstream in(read_text(path));
  std::string line;
  if (!std::getline(in, line) || line != header)
    throw std::runtime_error(path + ": header must be '" + header + "'");
  std::vector<std::vector<std::string>> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ls(line);
    std::string cell;
    while (std::getline(ls, cell, ',')) cells.push_back(cell);
    rows.push_back(std::move(cells));
    (void)lineno;
  }
  return rows;
}

double to_double(const std::string& path, int row, const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument(s);
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": row " + std::to_string(row + 2) + ": '" + s +
                             "' is not a number");
  }
}

}  // namespace

Surface surface_from_string(const std::string& name) {
  for (Surface s : kSurfaces)
    if (name == to_string(s)) return s;
  throw std::invalid_argument("unknown surface '" + name + "' (barrel, shaft, leading, trailing)");
}

void fill_summary(DemSummary& s, const MeasuredFields& f) {
  s.scaled_axial_velocity = f.scaled_axial_velocity;
  s.scaled_axial_velocity_stderr = f.scaled_axial_velocity_stderr;
  s.scaled_axial_velocity_blocks = f.scaled_axial_velocity_blocks;
  s.phi_b_deg = f.phi_b_deg;
  s.solid_fraction = f.solid_fraction;
  s.moments = f.moments;
  s.mean_barrel_pressure_pa = f.mean_barrel_pressure_pa;
  s.mean_pressure_pa = f.mean_pressure_pa;
  for (const auto& [field, member] : {std::pair{&MobilisedFriction::barrel, Surface::barrel},
                                      std::pair{&MobilisedFriction::shaft, Surface::shaft},
                                      std::pair{&MobilisedFriction::leading, Surface::leading},
                                      std::pair{&MobilisedFriction::trailing, Surface::trailing}}) {
    s.mobilised_friction.*field = f.wall(member).mobilised_friction;
    s.friction_magnitude.*field = f.wall(member).friction_magnitude;
    s.friction_axial.*field = f.wall(member).friction_axial;
    s.friction_axial_along_motion.*field = f.wall(member).friction_axial_along_motion;
  }
  s.has_friction_components = true;
  s.samples = f.samples;
}

void fill_summary(DemSummary& s, const CaseSpec& c) {
  s.name = c.name;
  s.pitch_ratio = c.geometry.pitch_ratio();
  s.friction = c.friction;
  s.particle_friction = c.dem.particle_friction;
  s.gravity = c.dem.gravity;
  s.speed_rad_s = c.operation.speed_rad_s;
  s.seed = c.dem.seed;
  const double x = s.pitch_ratio;
  s.predicted_frictionless_scaled_axial_velocity = kPi * x / (x * x + kPi * kPi);
}

double finite_or_zero(double v) {
  return std::isfinite(v) ? v : 0.0;
}

json moments_json(const PressureMoments& m) {
  return json{{"pb0", m.pb0},   {"pb1", m.pb1},   {"ps0", m.ps0},   {"ps1", m.ps1},
              {"plw0", m.plw0}, {"plw1", m.plw1}, {"plw2", m.plw2}, {"ptw0", m.ptw0},
              {"ptw1", m.ptw1}, {"ptw2", m.ptw2}, {"pbar", m.pbar}};
}

json mobilised_json(const MobilisedFriction& f) {
  return json{
      {"barrel", f.barrel}, {"shaft", f.shaft}, {"leading", f.leading}, {"trailing", f.trailing}};
}

void put_measured(json& j, const DemSummary& s, const std::string& suffix) {
  j["phi_b_deg" + suffix] = finite_or_zero(s.phi_b_deg);
  j["solid_fraction" + suffix] = finite_or_zero(s.solid_fraction);
  j["moments" + suffix] = moments_json(s.moments);
  j["mean_barrel_pressure_pa" + suffix] = finite_or_zero(s.mean_barrel_pressure_pa);
  j["mean_pressure_pa" + suffix] = finite_or_zero(s.mean_pressure_pa);
  j["mobilised_friction" + suffix] = mobilised_json(s.mobilised_friction);
  if (s.has_friction_components) {
    j["friction_magnitude" + suffix] = mobilised_json(s.friction_magnitude);
    j["friction_axial" + suffix] = mobilised_json(s.friction_axial);
    j["friction_axial_along_motion" + suffix] = mobilised_json(s.friction_axial_along_motion);
  }
}

json summary_common_json(const DemSummary& s) {
  json j;
  j["schema_version"] = kSchemaVersion;  // screwflow/core/version.hpp; docs/schemas/
  j["screwflow_version"] = version();
  j["name"] = s.name;
  j["producer"] = s.producer;
  j["status"] = s.status;
  j["message"] = s.message;
  j["pitch_ratio"] = s.pitch_ratio;
  j["friction"] = s.friction;  // screwflow/case/friction_json.hpp
  j["particle_friction"] = s.particle_friction;
  j["gravity"] = s.gravity;
  j["speed_rad_s"] = s.speed_rad_s;
  j["seed"] = s.seed;
  j["particles"] = s.particles;
  j["steps"] = s.steps;
  j["time_step_s"] = s.time_step_s;
  j["scaled_axial_velocity"] = finite_or_zero(s.scaled_axial_velocity);
  j["scaled_axial_velocity_stderr"] = finite_or_zero(s.scaled_axial_velocity_stderr);
  j["scaled_axial_velocity_blocks"] = s.scaled_axial_velocity_blocks;
  j["predicted_frictionless_scaled_axial_velocity"] =
      s.predicted_frictionless_scaled_axial_velocity;
  put_measured(j, s, "");
  j["samples"] = s.samples;
  j["particle_steps_per_second"] = s.particle_steps_per_second;
  j["threads"] = s.threads;
  j["wall_seconds"] = s.wall_seconds;
  return j;
}

void write_dem_files(const std::string& dir, const DemSummary& s, const MeasuredFields& f) {
  ensure_writable_directory(dir);
  const json j = summary_common_json(s);

  std::string profiles = "r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa\n";
  for (const RadialBin& b : f.profile)
    profiles += fmt::format("{},{},{},{},{}\n", num(b.r_m), num(b.solid_fraction), num(b.v_z_m_s),
                            num(b.v_theta_m_s), num(b.pressure_pa));
  std::string walls = std::string(kWallsCsvHeader) + "\n";
  for (const WallProfile& w : f.walls)
    for (const WallBin& b : w.bins)
      walls +=
          fmt::format("{},{},{},{},{},{}\n", to_string(w.surface), num(b.coordinate_m),
                      num(b.pressure_pa), num(b.pressure_stderr_pa), num(b.shear_pa), b.samples);
  write_file_atomic(dir + "/profiles.csv", profiles);
  write_file_atomic(dir + "/walls.csv", walls);
  if (!f.map.empty()) write_file_atomic(dir + "/fields.csv", fields_csv(f));  // (r, zeta) maps
  write_file_atomic(dir + "/summary.json", j.dump(2) + "\n");
}

DemSummary read_dem_summary(const std::string& dir) {
  const std::string path = dir + "/summary.json";
  // Bad content is bad input naming the file: a NUL byte ends nlohmann's lexer as the end of input
  // would, so "{...}\0junk" (a file padded by a crash or a copy) was read as the object alone.
  const auto bad = [&](const std::string& key, const std::string& value, const std::string& rule) {
    throw InputError(path, key, value, rule);
  };
  const std::string text = read_text(path);
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    bad("", "", "holds a NUL byte at offset " + std::to_string(nul) + ": not a JSON text");
  json j;
  try {
    j = json::parse(text);  // strict: anything but white space after the object is refused
  } catch (const json::exception& e) {
    bad("", "", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) bad("", "", "must hold one JSON object");
  auto get = [&](const json& o, const char* key) -> const json& {
    if (!o.is_object() || !o.contains(key))
      bad("", "", std::string("key '") + key + "' is missing");
    return o.at(key);
  };
  auto number = [&](const json& o, const char* key) {
    const json& v = get(o, key);
    if (!v.is_number()) bad(key, one_line(v.dump()).substr(0, 80), "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) bad(key, v.dump(), "must be a finite number");
    return x;
  };
  // A count: a whole number in [lo, hi] (a cast of 1e300 to long long is undefined).
  auto count = [&](const json& o, const char* key, double lo, double hi) {
    const double x = number(o, key);
    if (!(x >= lo && x <= hi && x == std::floor(x)))
      bad(key, fmt::format("{}", x), fmt::format("must be a whole number in [{}, {}]", lo, hi));
    return static_cast<long long>(x);
  };
  auto optional_count = [&](const char* key, double lo, double hi) -> long long {
    return j.contains(key) ? count(j, key, lo, hi) : 0;
  };
  // A number in [lo, hi]: bounds far outside any run, so that the sums and ratios validate and
  // the replicas make of them stay finite (scaled_axial_velocity = -1e308 was printed as -inf).
  auto within = [&](const json& o, const char* key, double lo, double hi) {
    const double x = number(o, key);
    if (!(x >= lo && x <= hi))
      bad(key, fmt::format("{}", x), fmt::format("must be in [{}, {}]", lo, hi));
    return x;
  };
  constexpr double kBig = 1e100;  // pressures (Pa) and moments: products of two stay finite
  DemSummary s;
  try {
    s.name = j.value("name", "");
    s.producer = j.value("producer", "");
    s.status = j.value("status", "completed");
    s.message = j.value("message", "");
    s.pitch_ratio = within(j, "pitch_ratio", 0, 1e3);
    const json& fr = get(j, "friction");
    s.friction.barrel = within(fr, "barrel", 0, 1e3);
    s.friction.shaft = within(fr, "shaft", 0, 1e3);
    s.friction.flight = within(fr, "flight", 0, 1e3);
    s.particle_friction = j.value("particle_friction", 0.0);
    s.gravity = j.value("gravity", false);
    s.speed_rad_s = within(j, "speed_rad_s", 0, 1e6);
    if (j.contains("seed") && !j["seed"].is_number_unsigned())
      bad("seed", one_line(j["seed"].dump()).substr(0, 80), "must be a whole number >= 0");
    s.seed = j.value("seed", 0ull);
    s.particles = count(j, "particles", 0, 1e15);
    s.steps = count(j, "steps", 0, 1e18);
    s.time_step_s = within(j, "time_step_s", 0, 1e3);
    s.scaled_axial_velocity = within(j, "scaled_axial_velocity", -1e3, 1e3);
    s.scaled_axial_velocity_stderr = within(j, "scaled_axial_velocity_stderr", 0, 1e3);
    if (j.contains("scaled_axial_velocity_blocks") && j["scaled_axial_velocity_blocks"].is_array())
      s.scaled_axial_velocity_blocks = j["scaled_axial_velocity_blocks"].get<std::vector<double>>();
    s.predicted_frictionless_scaled_axial_velocity =
        j.value("predicted_frictionless_scaled_axial_velocity", 0.0);
    s.phi_b_deg = within(j, "phi_b_deg", -360, 360);
    s.solid_fraction = within(j, "solid_fraction", 0, 1);
    const json& m = get(j, "moments");
    PressureMoments& pm = s.moments;
    pm.pb0 = within(m, "pb0", -kBig, kBig), pm.pb1 = within(m, "pb1", -kBig, kBig);
    pm.ps0 = within(m, "ps0", -kBig, kBig), pm.ps1 = within(m, "ps1", -kBig, kBig);
    pm.plw0 = within(m, "plw0", -kBig, kBig), pm.plw1 = within(m, "plw1", -kBig, kBig),
    pm.plw2 = within(m, "plw2", -kBig, kBig);
    pm.ptw0 = within(m, "ptw0", -kBig, kBig), pm.ptw1 = within(m, "ptw1", -kBig, kBig),
    pm.ptw2 = within(m, "ptw2", -kBig, kBig);
    pm.pbar = within(m, "pbar", -kBig, kBig);
    s.mean_barrel_pressure_pa = within(j, "mean_barrel_pressure_pa", -kBig, kBig);
    s.mean_pressure_pa = j.value("mean_pressure_pa", 0.0);
    // A per-wall object {barrel, shaft, leading, trailing}, each in [-1e3, 1e3].
    const auto walls = [&](const char* key) {
      const json& o = get(j, key);
      return MobilisedFriction{within(o, "barrel", -1e3, 1e3), within(o, "shaft", -1e3, 1e3),
                               within(o, "leading", -1e3, 1e3), within(o, "trailing", -1e3, 1e3)};
    };
    s.mobilised_friction = walls("mobilised_friction");
    // Optional: summaries written before they were measured have none (has_friction_components
    // false); all three or none.
    int components = 0;
    for (auto [key, into] :
         {std::pair{"friction_magnitude", &DemSummary::friction_magnitude},
          std::pair{"friction_axial", &DemSummary::friction_axial},
          std::pair{"friction_axial_along_motion", &DemSummary::friction_axial_along_motion}}) {
      if (!j.contains(key)) continue;
      ++components;
      s.*into = walls(key);
    }
    if (components != 0 && components != 3)
      bad("friction_magnitude", "friction_axial, friction_axial_along_motion",
          "must all be present or all absent");
    s.has_friction_components = components == 3;
    s.samples = optional_count("samples", 0, 1e18);
    s.particle_steps_per_second = number(j, "particle_steps_per_second");
    s.threads = static_cast<int>(count(j, "threads", 0, 1e6));
    s.wall_seconds = j.value("wall_seconds", 0.0);
  } catch (const json::exception& e) {
    bad("", "", std::string("a value of the wrong type: ") + e.what());
  }
  return s;
}

std::vector<WallRow> read_dem_walls(const std::string& dir) {
  std::vector<WallRow> out;
  for (const WallsCsvRow& r : read_walls_csv_rows(dir + "/walls.csv", "DEM result file")) {
    WallRow w;
    w.surface = surface_from_string(r.surface);  // one of the four: the reader checked it
    w.bin.coordinate_m = r.coordinate_m;
    w.bin.pressure_pa = r.pressure_pa;
    w.bin.pressure_stderr_pa = r.pressure_stderr_pa;
    w.bin.shear_pa = r.shear_pa;
    w.bin.samples = r.samples;
    out.push_back(w);
  }
  return out;
}

std::vector<RadialBin> read_dem_profiles(const std::string& dir) {
  const std::string path = dir + "/profiles.csv";
  const auto rows = read_csv(path, "r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa");
  std::vector<RadialBin> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& c = rows[i];
    const int row = static_cast<int>(i);
    if (c.size() != 5)
      throw std::runtime_error(path + ": row " + std::to_string(row + 2) + " needs 5 columns");
    RadialBin b;
    b.r_m = to_double(path, row, c[0]);
    b.solid_fraction = to_double(path, row, c[1]);
    b.v_z_m_s = to_double(path, row, c[2]);
    b.v_theta_m_s = to_double(path, row, c[3]);
    b.pressure_pa = to_double(path, row, c[4]);
    out.push_back(b);
  }
  return out;
}

std::string profile_plot_script(const std::string& title, const Geometry& g,
                                const std::vector<RadialBin>& profile,
                                const ProfilePrediction* prediction, const std::string& terminal,
                                const std::string& output_path) {
  auto val = [](double v) {
    return std::isfinite(v) ? fmt::format("{:.9g}", v) : std::string("?");
  };
  std::string s;
  if (terminal != "svg" && terminal != "png" && terminal != "pdf")
    throw std::invalid_argument("plot terminal '" + terminal + "' (svg, png, pdf)");
  s += gnuplot_terminal(terminal, 1100,
                        850);  // the line of every --plot (screwflow/report/gnuplot.hpp)
  s += "set output " + gnuplot_quote(output_path) + "\n";
  s += "set datafile missing '?'\nset grid\nset key top left\n";
  // r in mm on the x axis.
  s += "$dem << EOD\n";
  for (const RadialBin& b : profile)
    s += fmt::format("{} {} {} {} {}\n", val(1e3 * b.r_m), val(b.solid_fraction), val(b.v_z_m_s),
                     val(b.v_theta_m_s), val(b.pressure_pa));
  s += "EOD\n";
  const bool model_p = prediction && !prediction->r_m.empty() &&
                       prediction->r_m.size() == prediction->pressure_pa.size();
  if (model_p) {
    s += "$plug << EOD\n";
    for (std::size_t i = 0; i < prediction->r_m.size(); ++i)
      s += fmt::format("{} {}\n", val(1e3 * prediction->r_m[i]), val(prediction->pressure_pa[i]));
    s += "EOD\n";
  }
  s += fmt::format("set xrange [{}:{}]\nset xlabel 'r (mm)'\n", val(1e3 * g.shaft_radius_m),
                   val(1e3 * g.barrel_radius_m));
  std::string full = title;
  if (prediction) full += "; dashed: " + prediction->label;
  s += "set multiplot layout 2,2 title " + gnuplot_quote(one_line(full)) + "\n";
  const char* dem_style = "with linespoints pt 7 ps 0.8 lw 1.5 lc rgb '#0072b2' title 'DEM'";
  const char* plug_style = "with lines lw 2 dt 2 lc rgb '#d55e00' title 'rigid plug'";
  auto panel = [&](const char* ylabel, int column, const std::string& model) {
    s += fmt::format("set ylabel '{}'\nplot $dem using 1:{} {}", ylabel, column, dem_style);
    if (!model.empty()) s += ", " + model + " " + plug_style;
    s += "\n";
  };
  panel("solid fraction", 2, prediction ? val(prediction->solid_fraction) : "");
  panel("V_z (m/s)", 3, prediction ? val(prediction->axial_velocity_m_s) : "");
  // v_theta = Omega r, r = x / 1000 with x in mm.
  panel("V_theta (m/s)", 4,
        prediction ? val(prediction->plug_angular_velocity_rad_s) + " * x / 1000" : "");
  if (prediction && !model_p)
    s += "set title 'the plug model gives no radial pressure shape here' font ',10'\n";
  panel("pressure (Pa)", 5, model_p ? "$plug using 1:2" : "");
  s += "unset multiplot\nset output\n";
  return s;
}

}  // namespace screwflow::dem
