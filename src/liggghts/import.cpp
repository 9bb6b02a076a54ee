// Import of a LIGGGHTS run of an exported deck into the DEM result files (see import.hpp).

#include "screwflow/liggghts/import.hpp"

#include <dirent.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/measure.hpp"
#include "screwflow/dem/output.hpp"
#include "screwflow/liggghts/mesh.hpp"
#include "screwflow/report/atomic_file.hpp"

namespace screwflow::liggghts {

namespace {

[[noreturn]] void bad_run(const std::string& path, const std::string& what,
                          const std::string& rule) {
  throw InputError(path, "(LIGGGHTS output)", what, rule);
}

constexpr const char* kWhat = "LIGGGHTS output file";

std::string read_text(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) && !std::filesystem::is_symlink(path, ec))
    bad_run(path, "(missing)", "must exist: run the deck (run.sh) before importing");
  return read_input_file(path, kMaxDataFileBytes, kWhat);
}

// The size of a file already checked by check_input_file.
std::uintmax_t checked_size(const std::string& path) {
  check_input_file(path, kMaxDataFileBytes, kWhat);
  std::error_code ec;
  const std::uintmax_t n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}

// A count read from a file, before anything is allocated for it: every item takes at least
// min_bytes of the file.
void require_count_fits(const std::string& path, const char* what, long long n,
                        std::uintmax_t file_bytes, std::uintmax_t min_bytes) {
  if (n < 0 || static_cast<std::uintmax_t>(n) > file_bytes / min_bytes)
    bad_run(path, std::string(what) + " = " + std::to_string(n),
            "is more than the file (" + std::to_string(file_bytes) + " bytes) can hold");
}

// post/<prefix><step><suffix> files, sorted by step.
std::vector<std::pair<long long, std::string>> numbered_files(const std::string& dir,
                                                              const std::string& prefix,
                                                              const std::string& suffix) {
  std::vector<std::pair<long long, std::string>> out;
  DIR* d = ::opendir(dir.c_str());
  if (!d) return out;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string mid = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (mid.size() > 18 || mid.find_first_not_of("0123456789") != std::string::npos) continue;
    out.emplace_back(std::stoll(mid), dir + "/" + name);
  }
  ::closedir(d);
  std::sort(out.begin(), out.end());
  return out;
}

// One particle row of the dump written by the deck (column order fixed by deck.cpp). The spin
// (omegax ... omegaz) is in the dump for the user; the measurement does not need it.
struct Row {
  double radius, x[3], v[3], f_barrel[3], f_screw[3], s[6];
};

// Reads a LIGGGHTS custom dump (one snapshot) with the deck's columns.
std::vector<Row> read_dump(const std::string& path, long long& step) {
  const std::uintmax_t bytes = checked_size(path);
  std::ifstream in(path);
  if (!in) bad_run(path, "(unreadable)", "must be a readable dump");
  std::string line;
  long long n = -1;
  long long lineno = 0;  // lines read so far (the header's numbers are read within their line)
  step = -1;
  std::vector<std::string> cols;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.rfind("ITEM: TIMESTEP", 0) == 0) {
      in >> step;
    } else if (line.rfind("ITEM: NUMBER OF ATOMS", 0) == 0) {
      in >> n;
    } else if (line.rfind("ITEM: ATOMS", 0) == 0) {
      std::istringstream h(line.substr(11));
      std::string c;
      while (h >> c) cols.push_back(c);
      break;
    }
  }
  static const char* kCols[] = {"id",
                                "radius",
                                "x",
                                "y",
                                "z",
                                "vx",
                                "vy",
                                "vz",
                                "omegax",
                                "omegay",
                                "omegaz",
                                "f_force_wbarrel[1]",
                                "f_force_wbarrel[2]",
                                "f_force_wbarrel[3]",
                                "f_force_wscrew[1]",
                                "f_force_wscrew[2]",
                                "f_force_wscrew[3]",
                                "c_str[1]",
                                "c_str[2]",
                                "c_str[3]",
                                "c_str[4]",
                                "c_str[5]",
                                "c_str[6]"};
  constexpr std::size_t kNumbers = std::size(kCols);
  if (n < 0 || step < 0 || cols.size() != kNumbers)
    bad_run(path, "(header)", "must be a particle dump written by an exported in.screwflow");
  for (std::size_t i = 0; i < cols.size(); ++i)
    if (cols[i] != kCols[i]) bad_run(path, cols[i], std::string("column must be ") + kCols[i]);
  require_count_fits(path, "NUMBER OF ATOMS", n, bytes, 2 * kNumbers);
  const auto bad_line = [&](const std::string& rule) {
    bad_run(path, "line " + std::to_string(lineno), rule);
  };
  std::vector<Row> rows(static_cast<std::size_t>(n));
  std::vector<long long> ids;
  ids.reserve(rows.size());
  double v[kNumbers];
  for (Row& r : rows) {
    if (!std::getline(in, line)) {
      ++lineno;
      bad_line("the file ends after " + std::to_string(&r - rows.data()) + " of the " +
               std::to_string(n) + " atom rows of NUMBER OF ATOMS");
    }
    ++lineno;
    // Exactly the 23 columns, each a whole number token (strtod must read all of it: "1x" or a
    // NUL byte is not a number).
    std::size_t k = 0;
    for (std::size_t at = line.find_first_not_of(" \t\r"); at != std::string::npos;
         at = line.find_first_not_of(" \t\r", at)) {
      const std::size_t end = std::min(line.find_first_of(" \t\r", at), line.size());
      const std::string tok = line.substr(at, end - at);
      if (k == kNumbers)
        bad_line("must hold the " + std::to_string(kNumbers) + " numbers of the ATOMS columns");
      char* stop = nullptr;
      v[k] = std::strtod(tok.c_str(), &stop);
      if (stop != tok.c_str() + tok.size())
        bad_line("'" + printable(tok.substr(0, 40)) + "' is not a number (column " + kCols[k] +
                 ")");
      ++k;
      at = end;
    }
    if (k != kNumbers)
      bad_line("must hold the " + std::to_string(kNumbers) + " numbers of the ATOMS columns, not " +
               std::to_string(k));
    if (!(v[0] >= 1 && v[0] <= 9e15 && v[0] == std::floor(v[0])))
      bad_line("atom id " + printable(fmt::format("{}", v[0])) + " must be a whole number >= 1");
    ids.push_back(static_cast<long long>(v[0]));
    r.radius = v[1];
    for (int d = 0; d < 3; ++d) {
      r.x[d] = v[2 + d];
      r.v[d] = v[5 + d];  // v[8 .. 10]: the spin, in the dump for the user
      r.f_barrel[d] = v[11 + d];
      r.f_screw[d] = v[14 + d];
    }
    for (int d = 0; d < 6; ++d) r.s[d] = v[17 + d];
    // A radius <= 0 (or huge) or an infinite number would be averaged into the fields unseen.
    bool finite = true;
    for (double x : v) finite = finite && std::isfinite(x);
    if (!finite || !(r.radius > 0 && r.radius < 1e3))
      bad_run(path,
              "(atom " + std::to_string(&r - rows.data() + 1) + ", line " + std::to_string(lineno) +
                  ")",
              "must have a radius in (0, 1000) m and finite positions, velocities, spins, forces "
              "and stresses");
  }
  // Every particle once: a repeated id (two runs' dumps concatenated) would be averaged twice.
  {
    std::vector<std::pair<long long, long long>> seen;  // (id, line)
    seen.reserve(ids.size());
    const long long first_row = lineno - n + 1;
    for (std::size_t i = 0; i < ids.size(); ++i)
      seen.emplace_back(ids[i], first_row + static_cast<long long>(i));
    std::sort(seen.begin(), seen.end());
    for (std::size_t i = 1; i < seen.size(); ++i)
      if (seen[i].first == seen[i - 1].first)
        bad_run(path, "line " + std::to_string(seen[i].second),
                "atom id " + std::to_string(seen[i].first) + " appears twice (first at line " +
                    std::to_string(seen[i - 1].second) + "): a dump holds each particle once");
  }
  // One snapshot a file: after the atom rows only white space (a second snapshot, or junk, would
  // be silently ignored).
  while (std::getline(in, line)) {
    ++lineno;
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      bad_run(path, "line " + std::to_string(lineno),
              "'" + printable(line.substr(0, 40)) + "' after the " + std::to_string(n) +
                  " atom rows of NUMBER OF ATOMS: a dump file holds one snapshot and nothing "
                  "after it");
  }
  return rows;
}

// Per-triangle data of dump mesh/vtk (legacy POLYDATA: POINTS, POLYGONS with OFFSETS/CONNECTIVITY,
// CELL_DATA FIELD normal_stress_average, shear_stress_average, meshid).
struct MeshCells {
  std::vector<std::array<Vec3, 3>> tri;
  std::vector<double> normal, shear;
  std::vector<int> meshid;
};

MeshCells read_mesh_vtk(const std::string& path) {
  const std::uintmax_t bytes = checked_size(path);
  std::ifstream in(path);
  if (!in) bad_run(path, "(unreadable)", "must be a readable VTK file");
  MeshCells m;
  std::vector<Vec3> pts;
  std::vector<long long> offsets, conn;
  std::string word;
  while (in >> word) {
    if (word == "POINTS") {
      long long n;
      std::string type;
      in >> n >> type;
      require_count_fits(path, "POINTS", n, bytes, 6);
      pts.resize(static_cast<std::size_t>(n));
      for (Vec3& p : pts) in >> p.x >> p.y >> p.z;
    } else if (word == "POLYGONS") {
      long long no, nc;
      in >> no >> nc;
      std::string kw, type;
      in >> kw >> type;  // OFFSETS vtktypeint64
      require_count_fits(path, "POLYGONS offsets", no, bytes, 2);
      require_count_fits(path, "POLYGONS connectivity", nc, bytes, 2);
      offsets.resize(static_cast<std::size_t>(no));
      for (long long& o : offsets) in >> o;
      in >> kw >> type;  // CONNECTIVITY vtktypeint64
      conn.resize(static_cast<std::size_t>(nc));
      for (long long& c : conn) in >> c;
    } else if (word == "normal_stress_average" || word == "shear_stress_average" ||
               word == "meshid") {
      long long comps, n;
      std::string type;
      in >> comps >> n >> type;
      require_count_fits(path, word.c_str(), n, bytes, 2);
      if (word == "meshid") {
        m.meshid.resize(static_cast<std::size_t>(n));
        for (int& v : m.meshid) in >> v;
      } else {
        std::vector<double>& dst = word == "meshid"                  ? m.normal
                                   : word == "normal_stress_average" ? m.normal
                                                                     : m.shear;
        dst.resize(static_cast<std::size_t>(n));
        for (double& v : dst) in >> v;
      }
    }
  }
  const std::size_t cells = offsets.empty() ? 0 : offsets.size() - 1;
  for (std::size_t c = 0; c < cells; ++c) {
    if (offsets[c + 1] - offsets[c] != 3) bad_run(path, "(polygon)", "cells must be triangles");
    std::array<Vec3, 3> t;
    for (int k = 0; k < 3; ++k)
      t[static_cast<std::size_t>(k)] =
          pts.at(static_cast<std::size_t>(conn.at(static_cast<std::size_t>(offsets[c] + k))));
    m.tri.push_back(t);
  }
  if (m.normal.size() != cells || m.shear.size() != cells || m.meshid.size() != cells)
    bad_run(path, "(cell data)", "must give normal and shear stress and mesh id per triangle");
  return m;
}

// "Loop time of T on P procs for N steps with M atoms" lines of the log.
struct LoopTime {
  double seconds;
  int procs;
  long long steps, atoms;
};
std::vector<LoopTime> loop_times(const std::string& log) {
  std::vector<LoopTime> out;
  std::istringstream in(log);
  std::string line;
  while (std::getline(in, line)) {
    LoopTime t{};
    if (std::sscanf(line.c_str(), "Loop time of %lf on %d procs for %lld steps with %lld atoms",
                    &t.seconds, &t.procs, &t.steps, &t.atoms) == 4)
      out.push_back(t);
  }
  return out;
}

struct Vec {
  double x, y, z;
};
Vec cross3(const Vec& a, const Vec& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}

}  // namespace

namespace {

// What the exporter wrote beside the deck (screwflow_export.json), checked against the case.
struct ExportMeta {
  long long particles = 0;
  double solid_fraction = 0.0;
  double time_step_s = 0.0;
  long long rotation_start_step = 0;
  long long average_start_step = 0;
  long long average_steps = 0;
};

ExportMeta read_export_meta(const CaseSpec& c, const std::string& dir) {
  const std::string meta_path = dir + "/screwflow_export.json";
  nlohmann::json meta;
  const std::string text = read_text(meta_path);
  // nlohmann's lexer takes a NUL byte for the end of input: "{...}\0junk" would be read.
  if (const auto nul = text.find('\0'); nul != std::string::npos)
    bad_run(meta_path, "(malformed)",
            "holds a NUL byte at offset " + std::to_string(nul) + ": must be the exporter's JSON");
  try {
    meta = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    bad_run(meta_path, "(malformed)", std::string("must be the exporter's JSON: ") + e.what());
  }
  if (!meta.is_object()) bad_run(meta_path, "(malformed)", "must be the exporter's JSON object");
  if (meta.value("format", "") != "screwflow-liggghts-export 1")
    bad_run(meta_path, meta.value("format", "(none)"),
            "format must be screwflow-liggghts-export 1");
  if (meta.value("case", "") != c.name)
    throw InputError(c.source, "name", c.name,
                     "must be the case the deck was exported from ('" +
                         meta.value("case", std::string()) + "')");
  ExportMeta m;
  // Numbers in the exporter's ranges: a count of 1e300 was cast to long long (undefined), a time
  // step of 1e-320 s or a negative count made the angles and rates of the import meaningless.
  const auto number = [&](const char* key, double lo, double hi) {
    if (!meta.contains(key) || !meta[key].is_number())
      bad_run(meta_path, key, "must be a number (the exporter's JSON)");
    const double v = meta[key].get<double>();
    if (!(v >= lo && v <= hi))
      bad_run(meta_path, std::string(key) + " = " + fmt::format("{}", v),
              fmt::format("must be in [{}, {}]", lo, hi));
    return v;
  };
  const auto count = [&](const char* key) {
    const double v = number(key, 0, 1e15);
    if (v != std::floor(v))
      bad_run(meta_path, std::string(key) + " = " + fmt::format("{}", v), "must be a whole number");
    return static_cast<long long>(v);
  };
  m.particles = count("particles");
  m.solid_fraction = number("solid_fraction", 0, 1);
  m.time_step_s = number("time_step_s", 1e-15, 1);
  m.rotation_start_step = count("rotation_start_step");
  m.average_start_step = count("average_start_step");
  m.average_steps = count("average_steps");
  if (m.average_start_step < m.rotation_start_step)
    bad_run(meta_path, "average_start_step = " + std::to_string(m.average_start_step),
            "must not be before rotation_start_step = " + std::to_string(m.rotation_start_step));
  return m;
}

// The screw's angle at a step of the run (it starts turning at the rotation start step).
double screw_angle(const CaseSpec& c, const ExportMeta& m, long long step) {
  return c.operation.speed_rad_s * static_cast<double>(step - m.rotation_start_step) *
         m.time_step_s;
}

// One particle of a dump into the measurement: its own fields, and its wall forces as contacts
// at the barrel and at the screw surface it overlaps most.
void add_dump_particle(const CaseSpec& c, double theta_s, const Row& q, dem::Measurement& meas,
                       double& flight_fz) {
  const Geometry& g = c.geometry;
  const double omega = c.operation.speed_rad_s;
  const double h = g.lead_m(), p = g.pitch_m, t = g.flight_thickness_m;
  const double rtip = g.barrel_radius_m - g.clearance_m;
  const double mass =
      c.material.particle_density_kg_m3 * 4.0 / 3.0 * kPi * q.radius * q.radius * q.radius;
  const double rr = std::hypot(q.x[0], q.x[1]);
  const double et[3] = {-q.x[1] / rr, q.x[0] / rr, 0.0};
  // stress/atom is minus the per-atom virial (pressure x volume): compression > 0 below.
  const double tr = -(q.s[0] + q.s[1] + q.s[2]);
  const double tt =
      -(q.s[0] * et[0] * et[0] + q.s[1] * et[1] * et[1] + 2.0 * q.s[3] * et[0] * et[1]);
  const double vir[6] = {-q.s[0], -q.s[1], -q.s[2], -q.s[3], -q.s[4], -q.s[5]};  // xx ... yz
  meas.add_particle(q.x, q.v, q.radius, mass, tr, tt, vir);
  // The particle centre's velocity relative to the wall at xc (see add_wall_contact).
  auto rel_v_at = [&](const double xc[3], bool screw) {
    std::array<double, 3> s{q.v[0], q.v[1], q.v[2]};
    if (screw) {  // wall velocity omega e_z x xc
      s[0] -= -omega * xc[1];
      s[1] -= omega * xc[0];
    }
    return s;
  };
  const double fb2 =
      q.f_barrel[0] * q.f_barrel[0] + q.f_barrel[1] * q.f_barrel[1] + q.f_barrel[2] * q.f_barrel[2];
  if (fb2 > 0) {
    const double xc[3] = {q.x[0] * g.barrel_radius_m / rr, q.x[1] * g.barrel_radius_m / rr, q.x[2]};
    const auto s = rel_v_at(xc, false);
    meas.add_wall_contact(dem::Surface::barrel, q.x, xc, q.f_barrel, s.data());
  }
  const double fs2 =
      q.f_screw[0] * q.f_screw[0] + q.f_screw[1] * q.f_screw[1] + q.f_screw[2] * q.f_screw[2];
  if (!(fs2 > 0)) return;
  // The screw force is the sum over shaft and flight (one LIGGGHTS mesh wall fix). It is given
  // to the surface the particle overlaps most: the shaft (overlap R - (r - r_s)) or the nearer
  // flight face (overlap R - gap cos(alpha)).
  const double a = dem::height_above_flight_m(g, theta_s, q.x[0], q.x[1], q.x[2]);
  const double cos_a = rr / std::sqrt(rr * rr + h * h);
  const bool below_is_nearer = a < 0.5 * p;
  const double gap = below_is_nearer ? a - 0.5 * t : p - 0.5 * t - a;
  const double over_flight = rr - q.radius > rtip ? -1.0 : q.radius - gap * cos_a;
  const double over_shaft = q.radius - (rr - g.shaft_radius_m);
  double xc[3];
  dem::Surface surf;
  if (over_shaft >= over_flight) {
    surf = dem::Surface::shaft;
    xc[0] = q.x[0] * g.shaft_radius_m / rr;
    xc[1] = q.x[1] * g.shaft_radius_m / rr;
    xc[2] = q.x[2];
  } else {
    surf = below_is_nearer ? dem::Surface::trailing : dem::Surface::leading;
    // Face normal into the material: +-(e_z + (h / r) e_theta) / |.|.
    const double sg = below_is_nearer ? 1.0 : -1.0;
    const double nrm = std::sqrt(1.0 + h * h / (rr * rr));
    const double nv[3] = {sg * h / rr * et[0] / nrm, sg * h / rr * et[1] / nrm, sg / nrm};
    const double dist = std::max(gap * cos_a, 0.0);
    for (int i = 0; i < 3; ++i) xc[i] = q.x[i] - dist * nv[i];
  }
  const auto s = rel_v_at(xc, true);
  meas.add_wall_contact(surf, q.x, xc, q.f_screw, s.data());
  if (surf != dem::Surface::shaft) flight_fz -= q.f_screw[2];
}

// The averaging phase's particle dumps measured as `screwflow dem` measures its own run.
void measure_dumps(const CaseSpec& c, const ExportMeta& m, const std::string& dir,
                   ImportResult& r) {
  std::vector<std::pair<long long, std::string>> dumps;
  for (const auto& f : numbered_files(dir + "/post", "particles_", ".dump"))
    if (f.first >= m.average_start_step) dumps.push_back(f);
  if (dumps.empty())
    bad_run(dir + "/post/particles_*.dump", "(none)",
            "the averaging phase must have written particle dumps: run the deck to the end");
  r.snapshots = static_cast<long long>(dumps.size());

  dem::MeasureOptions mo;
  mo.radial_bins = c.dem.radial_bins;
  mo.azimuthal_bins = c.dem.azimuthal_bins;
  mo.speed_rad_s = c.operation.speed_rad_s;
  mo.blocks = static_cast<int>(std::min<long long>(8, r.snapshots));
  dem::Measurement meas(c.geometry, mo);
  const int n = static_cast<int>(dumps.size());
  double flight_fz = 0;  // axial force on the flight from the contacts given to it
  for (int k = 0; k < n; ++k) {
    long long step = 0;
    const std::vector<Row> rows = read_dump(dumps[static_cast<std::size_t>(k)].second, step);
    const double theta_s = screw_angle(c, m, step);
    meas.begin_sample(theta_s, k * mo.blocks / n);
    for (const Row& q : rows) add_dump_particle(c, theta_s, q, meas, flight_fz);
    meas.end_sample();
    if (k + 1 == n) r.particles = static_cast<long long>(rows.size());
  }
  r.flight_axial_force_from_particles_n = flight_fz / static_cast<double>(n);
  const dem::MeasuredFields f = meas.result();
  r.solid_fraction = f.solid_fraction;
  r.scaled_axial_velocity = f.scaled_axial_velocity;
  r.scaled_axial_velocity_stderr = f.scaled_axial_velocity_stderr;
  r.phi_b_deg = f.phi_b_deg;
  r.mean_barrel_pressure_pa = f.mean_barrel_pressure_pa;
  r.fields = f;
}

// Checks from the screw's mesh dumps: the phase of the screw (how far the flight faces are from
// where the case puts them), and the flight's axial force from the mesh's normal pressures.
void check_meshes(const CaseSpec& c, const ExportMeta& m, const std::string& dir, ImportResult& r) {
  const Geometry& g = c.geometry;
  const double p = g.pitch_m, t = g.flight_thickness_m;
  double fz_mesh = 0;
  long long mesh_snaps = 0;
  for (const auto& [step, path] : numbered_files(dir + "/post", "screw_", ".vtk")) {
    if (step < m.average_start_step) continue;
    const MeshCells cells = read_mesh_vtk(path);
    const double th = screw_angle(c, m, step);
    for (std::size_t i = 0; i < cells.tri.size(); ++i) {
      const auto& v = cells.tri[i];
      const Vec e1{v[1].x - v[0].x, v[1].y - v[0].y, v[1].z - v[0].z};
      const Vec e2{v[2].x - v[0].x, v[2].y - v[0].y, v[2].z - v[0].z};
      const Vec nn = cross3(e1, e2);
      const double area2 = std::sqrt(nn.x * nn.x + nn.y * nn.y + nn.z * nn.z);
      const double cx = (v[0].x + v[1].x + v[2].x) / 3, cy = (v[0].y + v[1].y + v[2].y) / 3,
                   cz = (v[0].z + v[1].z + v[2].z) / 3;
      const double radial = (nn.x * cx + nn.y * cy) / (area2 * std::hypot(cx, cy));
      // Shaft triangles and flight tip triangles face radially; the rest are flight faces. (The
      // dump's "meshid" column is the element id within its mesh, not the mesh.)
      if (std::abs(radial) > 0.5) continue;
      double a = dem::height_above_flight_m(g, th, cx, cy, cz);
      if (a > 0.5 * p) a -= p;  // (-p/2, p/2]: +t/2 on the upper face, -t/2 on the lower
      r.mesh_phase_error_m = std::max(r.mesh_phase_error_m, std::abs(std::abs(a) - 0.5 * t));
      // Normal force on the flight: pressure x area along the outward normal of its face, whose
      // axial component has the sign of a; the particles push the face inwards.
      const double nz = std::abs(nn.z) / area2;
      fz_mesh += (a > 0 ? -1.0 : 1.0) * cells.normal[i] * 0.5 * area2 * nz;
    }
    ++mesh_snaps;
  }
  if (mesh_snaps > 0) r.flight_axial_force_from_mesh_n = fz_mesh / static_cast<double>(mesh_snaps);
}

// The flight's axial force as LIGGGHTS' fix print wrote it (post/flight_force.txt, optional),
// averaged over as many of its last lines as there are snapshots (it writes from the start of the
// averaging run).
void read_flight_force(const std::string& dir, ImportResult& r) {
  const std::string force_path = dir + "/post/flight_force.txt";
  std::error_code ec;
  if (!std::filesystem::exists(force_path, ec)) return;
  check_input_file(force_path, kMaxDataFileBytes, kWhat);
  std::ifstream in(force_path);
  std::string line;
  std::vector<double> vals;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    double fx, fy, fz;
    if (ls >> fx >> fy >> fz) vals.push_back(fz);
  }
  const std::size_t keep = std::min(vals.size(), static_cast<std::size_t>(r.snapshots));
  double sum = 0;
  for (std::size_t i = vals.size() - keep; i < vals.size(); ++i) sum += vals[i];
  if (keep > 0) r.flight_axial_force_n = sum / static_cast<double>(keep);
}

// The run's cost from the loop times of its log: all runs, and the last two (start-up and
// averaging, the screw turning).
void read_run_cost(const std::string& dir, ImportResult& r) {
  const std::vector<LoopTime> loops = loop_times(read_text(dir + "/log.screwflow"));
  if (loops.empty())
    bad_run(dir + "/log.screwflow", "(no loop times)", "must be the log of a finished run");
  double ps = 0, sec = 0, ps_rot = 0, sec_rot = 0;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    const double work = static_cast<double>(loops[i].steps) * static_cast<double>(loops[i].atoms);
    ps += work;
    sec += loops[i].seconds;
    if (i + 2 >= loops.size()) {
      ps_rot += work;
      sec_rot += loops[i].seconds;
    }
  }
  r.ranks = loops.back().procs;
  r.particle_steps_per_second = sec > 0 ? ps / sec : 0;
  r.rotating_particle_steps_per_second = sec_rot > 0 ? ps_rot / sec_rot : 0;
  r.wall_seconds = sec;
}

}  // namespace

// The steps: the exporter's metadata; the particle dumps measured; the mesh checks; the flight
// force; the run's cost.
ImportResult import_liggghts(const CaseSpec& c, const std::string& dir) {
  const ExportMeta m = read_export_meta(c, dir);
  ImportResult r;
  r.particles_exported = m.particles;
  r.solid_fraction_exported = m.solid_fraction;
  r.time_step_s = m.time_step_s;
  r.steps = m.average_start_step + m.average_steps;
  measure_dumps(c, m, dir, r);
  check_meshes(c, m, dir, r);
  read_flight_force(dir, r);
  read_run_cost(dir, r);
  return r;
}

void write_import_outputs(const CaseSpec& c, const ImportResult& r, const std::string& dir,
                          bool replace) {
  dem::DemSummary s;
  dem::fill_summary(s, c);
  dem::fill_summary(s, r.fields);
  s.producer = "liggghts";
  s.particles = r.particles;
  s.steps = r.steps;
  s.time_step_s = r.time_step_s;
  s.samples = r.snapshots;
  s.particle_steps_per_second = r.rotating_particle_steps_per_second;
  s.threads = r.ranks;
  s.wall_seconds = r.wall_seconds;
  if (r.particles != r.particles_exported) {
    s.status = "failed";
    s.message = "particles lost: " + std::to_string(r.particles_exported - r.particles);
  }
  // The result directory appears whole or not at all (an earlier result only with replace).
  StagedDirectory staged(dir, "summary.json", replace);
  dem::write_dem_files(staged.staging(), s, r.fields);
  staged.commit();
}

}  // namespace screwflow::liggghts
