// Replica sets of DEM runs and their combination (see screwflow/dem/replicas.hpp).

#include "screwflow/dem/replicas.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "screwflow/case/case_io.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/report/atomic_file.hpp"
#include "summary_json.hpp"

namespace screwflow::dem {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kSetFile = "replicas.json";

std::string num(double v) {
  return std::isfinite(v) ? fmt::format("{}", v) : std::string("nan");
}

std::string hash_text(std::uint64_t h) {
  return fmt::format("{:016x}", h);
}

// Mean and error of one member over the replicas.
template <class Get>
MeanAndError over(const std::vector<ReplicaData>& r, Get get) {
  std::vector<double> v;
  v.reserve(r.size());
  for (const auto& x : r) v.push_back(get(x));
  return replica_mean(v);
}

bool same_coordinate(double a, double b) {
  return std::abs(a - b) <= 1e-9 * std::max({std::abs(a), std::abs(b), 1e-300});
}

// The combined summary.json: the keys of a run's (summary_json.hpp) with the means, and the
// standard errors beside them.
std::string summary_json(const ReplicaCombination& c) {
  const DemSummary& s = c.mean;
  const DemSummary& e = c.se;
  json j = summary_common_json(s);
  j["scaled_axial_velocity_stderr"] = finite_or_zero(e.scaled_axial_velocity);
  j["scaled_axial_velocity_blocks"] = json::array();  // no time series: see "replicas"
  put_measured(j, e, "_stderr");  // phi_b_deg_stderr, ..., mobilised_friction_stderr
  j["replicas"] = {{"count", c.seeds.size()},
                   {"seeds", c.seeds},
                   {"scaled_axial_velocity", c.scaled_axial_velocity}};
  return j.dump(2) + "\n";
}

std::string profiles_csv(const ReplicaCombination& c) {
  std::string out =
      "r_m,solid_fraction,v_z_m_s,v_theta_m_s,pressure_pa,solid_fraction_stderr,v_z_stderr_m_s,"
      "v_theta_stderr_m_s,pressure_stderr_pa\n";
  for (std::size_t i = 0; i < c.profile.size(); ++i) {
    const RadialBin& b = c.profile[i];
    const RadialBin& e = c.profile_se[i];
    out +=
        fmt::format("{},{},{},{},{},{},{},{},{}\n", num(b.r_m), num(b.solid_fraction),
                    num(b.v_z_m_s), num(b.v_theta_m_s), num(b.pressure_pa), num(e.solid_fraction),
                    num(e.v_z_m_s), num(e.v_theta_m_s), num(e.pressure_pa));
  }
  return out;
}

std::string walls_csv(const ReplicaCombination& c) {
  std::string out = "surface,coordinate_m,pressure_pa,pressure_stderr_pa,shear_pa,samples\n";
  for (const WallRow& w : c.walls)
    out += fmt::format("{},{},{},{},{},{}\n", to_string(w.surface), num(w.bin.coordinate_m),
                       num(w.bin.pressure_pa), num(w.bin.pressure_stderr_pa), num(w.bin.shear_pa),
                       w.bin.samples);
  return out;
}

void write_set_file(const std::string& dir, const CaseSpec& c) {
  const json j{{"schema_version", kSchemaVersion},
               {"screwflow_version", version()},
               {"name", c.name},
               {"case_hash", hash_text(case_hash(c))},
               {"seed", c.dem.seed},
               {"seed_rule", "replica k runs with dem.seed = seed + k"}};
  write_file_atomic(dir + "/" + kSetFile, j.dump(2) + "\n");
}

// Checks dir/replicas.json against the case; InputError when it is missing or of another case.
void check_set_file(const std::string& dir, const CaseSpec& c) {
  const std::string path = dir + "/" + kSetFile;
  if (!fs::exists(fs::symlink_status(path)))
    throw InputError(
        path, "", "",
        "missing: the directory holds no replica set to resume (run without --resume)");
  json j;
  try {
    j = json::parse(read_input_file(path, kMaxDataFileBytes, "replica set file"));
  } catch (const json::exception& e) {
    throw InputError(path, "", "", std::string("not valid JSON: ") + e.what());
  }
  const std::string want = hash_text(case_hash(c));
  if (!j.is_object() || !j.contains("case_hash") || !j["case_hash"].is_string())
    throw InputError(path, "case_hash", "", "missing");
  const std::string have = j["case_hash"].get<std::string>();
  if (have != want)
    throw InputError(path, "case_hash", have,
                     "the replica set belongs to another case (this case's hash is " + want + ")");
}

}  // namespace

unsigned long long replica_seed(unsigned long long case_seed, int k) {
  if (k < 0) throw std::invalid_argument("replica_seed: replica index must be >= 0");
  return case_seed + static_cast<unsigned long long>(k);  // unsigned: wraps mod 2^64
}

std::string replica_directory(const std::string& dir, int k) {
  return dir + "/replica_" + std::to_string(k);
}

MeanAndError replica_mean(const std::vector<double>& values) {
  const std::size_t n = values.size();
  if (n < 2) throw std::invalid_argument("replica_mean: needs at least 2 replicas");
  double mean = 0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(n);
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  const double dn = static_cast<double>(n);
  return {mean, std::sqrt(ss / (dn * (dn - 1.0)))};
}

ReplicaData read_replica(const std::string& dir) {
  ReplicaData d;
  d.summary = read_dem_summary(dir);
  d.profile = read_dem_profiles(dir);
  d.walls = read_dem_walls(dir);
  const std::string fields = dir + "/fields.csv";
  if (fs::exists(fs::symlink_status(fields)))
    d.map = parse_fields_csv(read_input_file(fields, kMaxDataFileBytes, "DEM result file"), fields);
  return d;
}

ReplicaCombination combine_replicas(const std::vector<ReplicaData>& r) {
  const std::size_t n = r.size();
  if (n < 2) throw std::invalid_argument("combine_replicas: needs at least 2 replicas");
  for (std::size_t k = 0; k < n; ++k)
    if (r[k].summary.status != "completed")
      throw std::invalid_argument("combine_replicas: replica " + std::to_string(k) + " is " +
                                  r[k].summary.status + ", not completed");
  const ReplicaData& first = r[0];
  ReplicaCombination c;
  for (const auto& x : r) {
    c.seeds.push_back(x.summary.seed);
    c.scaled_axial_velocity.push_back(x.summary.scaled_axial_velocity);
  }

  // The summary: the case's description from replica 0, the measured values averaged.
  c.mean = first.summary;
  c.se = DemSummary{};
  c.mean.scaled_axial_velocity_blocks.clear();
  c.se.name = first.summary.name;
  using S = DemSummary;
  auto scalar = [&](double S::*m) {
    const MeanAndError v = over(r, [m](const ReplicaData& x) { return x.summary.*m; });
    c.mean.*m = v.mean;
    c.se.*m = v.se;
  };
  scalar(&S::scaled_axial_velocity);
  scalar(&S::phi_b_deg);
  scalar(&S::solid_fraction);
  scalar(&S::mean_barrel_pressure_pa);
  scalar(&S::mean_pressure_pa);
  scalar(&S::particle_steps_per_second);
  c.se.particle_steps_per_second = 0;  // a rate, not a measurement: no error
  c.mean.scaled_axial_velocity_stderr = c.se.scaled_axial_velocity;
  for (double PressureMoments::*m :
       {&PressureMoments::pb0, &PressureMoments::pb1, &PressureMoments::ps0, &PressureMoments::ps1,
        &PressureMoments::plw0, &PressureMoments::plw1, &PressureMoments::plw2,
        &PressureMoments::ptw0, &PressureMoments::ptw1, &PressureMoments::ptw2,
        &PressureMoments::pbar}) {
    const MeanAndError v = over(r, [m](const ReplicaData& x) { return x.summary.moments.*m; });
    c.mean.moments.*m = v.mean;
    c.se.moments.*m = v.se;
  }
  // The friction components only when every replica measured them (a summary written before
  // they were has none; zeros would be averaged in as measurements).
  c.mean.has_friction_components = c.se.has_friction_components = std::all_of(
      r.begin(), r.end(), [](const ReplicaData& x) { return x.summary.has_friction_components; });
  for (MobilisedFriction DemSummary::*w :
       {&DemSummary::mobilised_friction, &DemSummary::friction_magnitude,
        &DemSummary::friction_axial, &DemSummary::friction_axial_along_motion})
    for (double MobilisedFriction::*m :
         {&MobilisedFriction::barrel, &MobilisedFriction::shaft, &MobilisedFriction::leading,
          &MobilisedFriction::trailing}) {
      const MeanAndError v = over(r, [w, m](const ReplicaData& x) { return (x.summary.*w).*m; });
      (c.mean.*w).*m = v.mean;
      (c.se.*w).*m = v.se;
    }
  c.mean.samples = 0;
  c.mean.wall_seconds = 0;
  for (const auto& x : r) {
    c.mean.samples += x.summary.samples;
    c.mean.wall_seconds += x.summary.wall_seconds;
  }

  // Radial profiles.
  const std::size_t bins = first.profile.size();
  for (const auto& x : r)
    if (x.profile.size() != bins)
      throw std::invalid_argument("combine_replicas: the replicas have different radial bins");
  c.profile.resize(bins);
  c.profile_se.resize(bins);
  for (std::size_t i = 0; i < bins; ++i) {
    for (const auto& x : r)
      if (!same_coordinate(x.profile[i].r_m, first.profile[i].r_m))
        throw std::invalid_argument("combine_replicas: radial bin " + std::to_string(i) +
                                    " differs between the replicas (another geometry or binning)");
    c.profile[i].r_m = c.profile_se[i].r_m = first.profile[i].r_m;
    for (double RadialBin::*m :
         {&RadialBin::solid_fraction, &RadialBin::v_r_m_s, &RadialBin::v_theta_m_s,
          &RadialBin::v_z_m_s, &RadialBin::pressure_pa, &RadialBin::sigma_theta_theta_pa}) {
      const MeanAndError v = over(r, [&](const ReplicaData& x) { return x.profile[i].*m; });
      c.profile[i].*m = v.mean;
      c.profile_se[i].*m = v.se;
    }
  }

  // Wall tractions.
  const std::size_t wall_bins = first.walls.size();
  for (const auto& x : r)
    if (x.walls.size() != wall_bins)
      throw std::invalid_argument("combine_replicas: the replicas have different wall bins");
  c.walls.resize(wall_bins);
  for (std::size_t i = 0; i < wall_bins; ++i) {
    for (const auto& x : r)
      if (x.walls[i].surface != first.walls[i].surface ||
          !same_coordinate(x.walls[i].bin.coordinate_m, first.walls[i].bin.coordinate_m))
        throw std::invalid_argument("combine_replicas: wall bin " + std::to_string(i) +
                                    " differs between the replicas (another geometry or binning)");
    WallRow& w = c.walls[i];
    w.surface = first.walls[i].surface;
    w.bin.coordinate_m = first.walls[i].bin.coordinate_m;
    const MeanAndError p =
        over(r, [&](const ReplicaData& x) { return x.walls[i].bin.pressure_pa; });
    w.bin.pressure_pa = p.mean;
    w.bin.pressure_stderr_pa = p.se;
    w.bin.shear_pa = over(r, [&](const ReplicaData& x) { return x.walls[i].bin.shear_pa; }).mean;
    w.bin.samples = 0;
    for (const auto& x : r) w.bin.samples += x.walls[i].bin.samples;
  }

  // (r, zeta) maps: the library's combination.
  std::size_t with_maps = 0;
  for (const auto& x : r) with_maps += x.map.empty() ? 0 : 1;
  if (with_maps == n) {
    std::vector<std::vector<MapBin>> maps;
    for (const auto& x : r) maps.push_back(x.map);
    c.map = combine_replica_maps(maps);
  } else if (with_maps != 0) {
    throw std::invalid_argument("combine_replicas: only some replicas have (r, zeta) maps");
  }
  return c;
}

void write_replica_files(const std::string& dir, const ReplicaCombination& c) {
  ensure_writable_directory(dir);
  std::vector<std::string> written;
  auto put = [&](const std::string& name, const std::string& text) {
    const std::string path = dir + "/" + name;
    write_file_atomic(path, text);
    written.push_back(path);
  };
  try {
    put("profiles.csv", profiles_csv(c));
    put("walls.csv", walls_csv(c));
    if (!c.map.empty()) put("fields.csv", fields_csv(c.map));
    put("summary.json", summary_json(c));  // last: the completion marker
  } catch (...) {
    std::error_code ec;
    for (const auto& p : written) fs::remove(p, ec);
    throw;
  }
}

CaseSpec replica_case(const CaseSpec& c, int k) {
  CaseSpec r = c;
  r.dem.seed = replica_seed(c.dem.seed, k);
  return r;
}

std::vector<ReplicaPlanEntry> plan_replicas(const CaseSpec& c, const std::string& dir, int n,
                                            bool resume) {
  if (n < 2 || n > kMaxReplicas)
    throw InputError("--replicas", "replicas", std::to_string(n),
                     "must be in [2, " + std::to_string(kMaxReplicas) + "]");
  if (resume) check_set_file(dir, c);
  std::vector<ReplicaPlanEntry> plan;
  for (int k = 0; k < n; ++k) {
    ReplicaPlanEntry e;
    e.replica = k;
    e.seed = replica_seed(c.dem.seed, k);
    e.dir = replica_directory(dir, k);
    if (resume) {
      const std::string summary = e.dir + "/summary.json";
      bool done = false;
      if (fs::exists(fs::symlink_status(summary))) {
        const DemSummary s = read_dem_summary(e.dir);
        done = s.status == "completed" && s.seed == e.seed;
      }
      if (done)
        e.action = ReplicaAction::reuse;
      else if (fs::exists(fs::symlink_status(e.dir + "/checkpoint.bin")))
        e.action = ReplicaAction::resume;
    }
    plan.push_back(e);
  }
  return plan;
}

ReplicaRunResult run_dem_replicas(const CaseSpec& c, const ReplicaRunOptions& o) {
  if (o.output_dir.empty()) throw std::invalid_argument("run_dem_replicas: output_dir is required");
  const std::vector<ReplicaPlanEntry> plan = plan_replicas(c, o.output_dir, o.replicas, o.resume);
  ensure_writable_directory(o.output_dir);
  {
    std::error_code ec;
    fs::remove(o.output_dir + "/summary.json", ec);
    if (ec)
      throw std::runtime_error("cannot remove '" + o.output_dir +
                               "/summary.json': " + ec.message());
  }
  if (!o.resume) write_set_file(o.output_dir, c);

  ReplicaRunResult out;
  std::vector<ReplicaData> data;
  for (const ReplicaPlanEntry& e : plan) {
    if (o.on_replica) o.on_replica(e);
    if (e.action != ReplicaAction::reuse) {
      RunOptions ro = o.run;
      ro.output_dir = e.dir;
      ro.resume_from = e.action == ReplicaAction::resume ? e.dir : std::string();
      ensure_writable_directory(e.dir);
      const DemResult res = run_dem(replica_case(c, e.replica), ro);
      if (res.status == RunStatus::interrupted) {
        out.status = RunStatus::interrupted;
        out.stopped_replica = e.replica;
        out.message = "replica " + std::to_string(e.replica) + ": " + res.message;
        return out;
      }
      if (ro.vtk_every > 0 && res.fields.samples > 0) {  // as `screwflow dem --vtk-every`
        write_profiles_vtr(e.dir + "/vtk/profiles.vtr", c.geometry, res.fields);
        write_fields_vtr(e.dir + "/vtk/fields.vtr", c.geometry, res.fields);
      }
      write_dem_outputs(res, e.dir);
      if (res.status == RunStatus::failed) {
        out.status = RunStatus::failed;
        out.stopped_replica = e.replica;
        out.message = "replica " + std::to_string(e.replica) + " (" + e.dir + "): " + res.message;
        out.summaries.push_back(res.summary);
        return out;
      }
    }
    // Always from the files, so that a fresh and a resumed set combine the same numbers.
    data.push_back(read_replica(e.dir));
    out.summaries.push_back(data.back().summary);
  }
  out.combined = combine_replicas(data);
  write_replica_files(o.output_dir, out.combined);
  return out;
}

}  // namespace screwflow::dem
