// points.csv, rheology.toml and the gnuplot script of screwflow rheometry.

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <string>

#include "screwflow/case/case_io.hpp"
#include "screwflow/core/version.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/rheometry/rheometry.hpp"

namespace screwflow::rheometry {

namespace {

std::string g(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

// Columns of points.csv, in order.
const char* const kColumns[] = {"kind",
                                "surface",
                                "wall_friction",
                                "I_target",
                                "replica",
                                "seed",
                                "status",
                                "I",
                                "I_se",
                                "mu",
                                "mu_se",
                                "phi",
                                "phi_se",
                                "normal_stress_pa",
                                "shear_stress_pa",
                                "mean_pressure_pa",
                                "kinetic_fraction",
                                "shear_rate_s",
                                "top_velocity_m_s",
                                "slip_velocity_m_s",
                                "sliding_velocity_m_s",
                                "bulk_shear_rate_s",
                                "particles",
                                "cell_x_m",
                                "cell_y_m",
                                "cell_z_m",
                                "steps",
                                "cpu_s",
                                "max_overlap_ratio",
                                "profile_u_m_s",
                                "lateral",
                                "lateral_ratio_target",
                                "slip_ratio",
                                "slip_ratio_se",
                                "transverse_ratio",
                                "transverse_ratio_se",
                                "stress_yy_pa",
                                "lateral_strain"};
constexpr int kNumColumns = sizeof kColumns / sizeof kColumns[0];
// The files written before the lateral columns were added end at profile_u_m_s.
constexpr int kNumOldColumns = 30;
static_assert(kNumColumns == kNumOldColumns + 8, "parse_csv reads the lateral columns 30 - 37");

std::string header_of(int columns) {
  std::string s;
  for (int k = 0; k < columns; ++k) s += std::string(k ? "," : "") + kColumns[k];
  return s + "\n";
}

}  // namespace

const char* to_string(Lateral l) {
  switch (l) {
    case Lateral::slip:
      return "slip";
    case Lateral::transverse:
      return "transverse";
    case Lateral::none:
      break;
  }
  return "none";
}

Lateral lateral_from_string(const std::string& text, const std::string& source,
                            const std::string& key) {
  if (text == "none") return Lateral::none;
  if (text == "slip") return Lateral::slip;
  if (text == "transverse") return Lateral::transverse;
  throw InputError(source, key, text, "must be none, slip or transverse");
}

std::pair<double, double> weighted_mean(const std::vector<std::pair<double, double>>& v) {
  if (v.empty()) return {0.0, 0.0};
  bool all_positive = true;
  for (const auto& [x, se] : v) all_positive = all_positive && se > 0;
  double w = 0, s = 0;
  for (const auto& [x, se] : v) {
    const double wi = all_positive ? 1.0 / (se * se) : 1.0;
    w += wi;
    s += wi * x;
  }
  if (all_positive) return {s / w, 1.0 / std::sqrt(w)};
  return {s / w, 0.0};
}

std::uint64_t replica_seed(std::uint64_t case_seed, const std::string& kind, double i,
                           int replica) {
  std::uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  mix(&case_seed, sizeof case_seed);
  mix(kind.data(), kind.size());
  const double ri = std::round(std::log10(i) * 1e6);  // stable against the printed form of I
  mix(&ri, sizeof ri);
  mix(&replica, sizeof replica);
  return h;
}

std::string csv_header() {
  return header_of(kNumColumns);
}

std::string csv_row(const Row& w) {
  const CellResult& r = w.r;
  std::string prof;
  for (std::size_t k = 0; k < r.profile_u_m_s.size(); ++k)
    prof += (k ? ";" : "") + g(r.profile_u_m_s[k]);
  std::ostringstream o;
  o << w.kind << ',' << w.surface << ',' << g(w.wall_friction) << ',' << g(w.target_inertial_number)
    << ',' << w.replica << ',' << w.seed << ',' << to_string(r.status) << ','
    << g(r.inertial_number) << ',' << g(r.inertial_number_se) << ',' << g(r.mu) << ',' << g(r.mu_se)
    << ',' << g(r.phi) << ',' << g(r.phi_se) << ',' << g(r.normal_stress_pa) << ','
    << g(r.shear_stress_pa) << ',' << g(r.mean_pressure_pa) << ',' << g(r.kinetic_fraction) << ','
    << g(r.shear_rate_s) << ',' << g(r.top_velocity_m_s) << ',' << g(r.slip_velocity_m_s) << ','
    << g(r.sliding_velocity_m_s) << ',' << g(r.bulk_shear_rate_s) << ',' << r.particles << ','
    << g(r.cell_x_m) << ',' << g(r.cell_y_m) << ',' << g(r.cell_z_m) << ',' << r.steps << ','
    << g(r.cpu_seconds) << ',' << g(r.max_overlap_ratio) << ',' << prof << ','
    << to_string(w.lateral) << ',' << g(w.lateral_target) << ',' << g(r.slip_ratio) << ','
    << g(r.slip_ratio_se) << ',' << g(r.transverse_ratio) << ',' << g(r.transverse_ratio_se) << ','
    << g(r.stress_yy_pa) << ',' << g(r.lateral_strain) << '\n';
  return o.str();
}

std::vector<Row> parse_csv(const std::string& text, const std::string& path) {
  std::vector<Row> rows;
  std::istringstream in(text);
  std::string line;
  int ln = 0, columns = kNumColumns;
  while (std::getline(in, line)) {
    ++ln;
    if (ln == 1) {
      if (line + "\n" == header_of(kNumOldColumns))
        columns = kNumOldColumns;
      else if (line + "\n" != csv_header())
        throw InputError(path, "line 1", line.substr(0, 40),
                         "is not the header of a rheometry points.csv");
      continue;
    }
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, ',')) f.push_back(cell);
    if (!line.empty() && line.back() == ',') f.push_back("");
    if (static_cast<int>(f.size()) != columns)
      throw InputError(path, "line " + std::to_string(ln), std::to_string(f.size()) + " columns",
                       "must have " + std::to_string(columns));
    // A completed row's numbers are finite (a failed one's may be nan). strtod, not stod: a
    // subnormal number is a number.
    const bool completed_row = f[6] == "completed";
    auto number = [&](const std::string& cell_text, const std::string& column) {
      char* end = nullptr;
      const double v = std::strtod(cell_text.c_str(), &end);
      if (cell_text.empty() || end != cell_text.c_str() + cell_text.size())
        throw InputError(path, "line " + std::to_string(ln) + " column " + column, cell_text,
                         "must be a number");
      if (completed_row && !std::isfinite(v))
        throw InputError(path, "line " + std::to_string(ln) + " column " + column, cell_text,
                         "must be finite in a completed row");
      return v;
    };
    auto d = [&](int k) { return number(f[k], kColumns[k]); };
    // A whole number in [0, hi].
    auto whole = [&](int k, double hi, const char* hi_text) {
      const double v = d(k);
      if (!(v >= 0 && v <= hi && v == std::floor(v)))
        throw InputError(path, "line " + std::to_string(ln) + " column " + kColumns[k], f[k],
                         std::string("must be a whole number in [0, ") + hi_text + "]");
      return v;
    };
    Row w;
    w.kind = f[0];
    if (w.kind != "bulk" && w.kind != "wall")
      throw InputError(path, "line " + std::to_string(ln) + " column kind", f[0],
                       "must be bulk or wall");
    w.surface = f[1];
    w.wall_friction = d(2);
    w.target_inertial_number = d(3);
    w.replica = static_cast<int>(whole(4, 1e6, "1e6"));
    {
      errno = 0;
      char* end = nullptr;
      w.seed = std::strtoull(f[5].c_str(), &end, 10);
      if (f[5].empty() || f[5].find_first_not_of("0123456789") != std::string::npos ||
          errno == ERANGE)
        throw InputError(path, "line " + std::to_string(ln) + " column " + kColumns[5], f[5],
                         "must be a whole number in [0, 2^64)");
    }
    CellResult& r = w.r;
    r.status = f[6] == "completed" ? RunStatus::completed : RunStatus::failed;
    r.inertial_number = d(7), r.inertial_number_se = d(8), r.mu = d(9), r.mu_se = d(10);
    r.phi = d(11), r.phi_se = d(12), r.normal_stress_pa = d(13), r.shear_stress_pa = d(14);
    r.mean_pressure_pa = d(15), r.kinetic_fraction = d(16), r.shear_rate_s = d(17);
    r.top_velocity_m_s = d(18), r.slip_velocity_m_s = d(19), r.sliding_velocity_m_s = d(20);
    r.bulk_shear_rate_s = d(21), r.particles = static_cast<int>(whole(22, 1e9, "1e9"));
    r.cell_x_m = d(23), r.cell_y_m = d(24), r.cell_z_m = d(25);
    r.steps = static_cast<long long>(whole(26, 1e18, "1e18")), r.cpu_seconds = d(27);
    r.max_overlap_ratio = d(28);
    r.wall_mu = r.mu, r.wall_mu_se = r.mu_se;
    std::istringstream ps(f[29]);
    std::string v;
    int bin = 0;
    while (std::getline(ps, v, ';')) {
      r.profile_y_d.push_back(bin++ + 0.5);
      r.profile_u_m_s.push_back(number(v, kColumns[29]));
    }
    if (columns > kNumOldColumns) {
      w.lateral =
          lateral_from_string(f[30], path, "line " + std::to_string(ln) + " column lateral");
      w.lateral_target = d(31);
      r.slip_ratio = d(32), r.slip_ratio_se = d(33), r.transverse_ratio = d(34);
      r.transverse_ratio_se = d(35), r.stress_yy_pa = d(36), r.lateral_strain = d(37);
    }
    rows.push_back(std::move(w));
  }
  return rows;
}

PointSummary summarize_point(const std::vector<const Row*>& reps) {
  PointSummary p;
  const int n = static_cast<int>(reps.size());
  p.replicas = n;
  if (n == 0) return p;
  p.target_inertial_number = reps[0]->target_inertial_number;
  p.lateral = reps[0]->lateral;
  p.lateral_target = reps[0]->lateral_target;
  auto stat = [&](auto get, auto get_se, double& mean, double& se) {
    mean = 0;
    for (const Row* w : reps) mean += get(w->r);
    mean /= n;
    // The larger of the replica scatter s / sqrt(n) and the blocks' own estimate sqrt(sum se_i^2) / n:
    // two or three replicas can agree by chance.
    double b2 = 0;
    for (const Row* w : reps) b2 += get_se(w->r) * get_se(w->r);
    se = std::sqrt(b2) / n;
    if (n >= 2) {
      double s2 = 0;
      for (const Row* w : reps) s2 += (get(w->r) - mean) * (get(w->r) - mean);
      se = std::max(se, std::sqrt(s2 / (n - 1) / n));
    }
  };
  stat([](const CellResult& r) { return r.inertial_number; },
       [](const CellResult& r) { return r.inertial_number_se; }, p.inertial_number,
       p.inertial_number_se);
  stat([](const CellResult& r) { return r.mu; }, [](const CellResult& r) { return r.mu_se; }, p.mu,
       p.mu_se);
  stat([](const CellResult& r) { return r.phi; }, [](const CellResult& r) { return r.phi_se; },
       p.phi, p.phi_se);
  stat([](const CellResult& r) { return r.slip_ratio; },
       [](const CellResult& r) { return r.slip_ratio_se; }, p.slip_ratio, p.slip_ratio_se);
  stat([](const CellResult& r) { return r.transverse_ratio; },
       [](const CellResult& r) { return r.transverse_ratio_se; }, p.transverse_ratio,
       p.transverse_ratio_se);
  for (const Row* w : reps) {
    p.lateral_strain += w->r.lateral_strain / n;
    p.slip_velocity_m_s += w->r.slip_velocity_m_s / n;
    p.sliding_velocity_m_s += w->r.sliding_velocity_m_s / n;
    p.bulk_shear_rate_s += w->r.bulk_shear_rate_s / n;
    p.top_velocity_m_s += w->r.top_velocity_m_s / n;
  }
  p.profile_y_d = reps[0]->r.profile_y_d;
  p.profile_u_m_s = reps[0]->r.profile_u_m_s;
  return p;
}

namespace {

void fit_keys(std::ostringstream& o, const std::string& prefix, const Fit& f) {
  o << prefix << "_fit_ok = " << (f.ok ? "true" : "false") << "\n";
  o << prefix << "_fit_message = \"" << f.message << "\"\n";
  o << prefix << "_fit_chi2 = " << g(f.chi2) << "\n";
  o << prefix << "_fit_dof = " << f.dof << "\n";
  o << prefix << "_fit_rms_residual = " << g(f.rms_residual) << "\n";
}

}  // namespace

std::string rheology_toml(const CaseSpec& c, const Protocol& p, const Summary& s) {
  const dem::ContactParameters k = dem::contact_parameters(c);
  const DemOptions& d = c.dem;
  std::ostringstream o;
  o << "# Written by screwflow rheometry: the mu(I) and phi(I) rheology of the [dem] particles of "
    << c.name << "\n";
  o << "# (simple shear at imposed normal stress, Lees-Edwards cell) and their slip limit on flat "
       "walls.\n";
  o << "screwflow_version = \"" << screwflow::version() << "\"\n";
  o << "commit = \"" << screwflow::git_commit() << "\"\n";
  o << "case = \"" << c.name << "\"\n\n[particles]\n";
  o << "particle_diameter = " << g(d.particle_diameter_m) << "\n";
  o << "size_distribution = [";
  for (std::size_t q = 0; q < d.size_distribution.size(); ++q)
    o << (q ? ", " : "") << "[" << g(d.size_distribution[q].first) << ", "
      << g(d.size_distribution[q].second) << "]";
  o << "]\n";
  o << "particle_density = " << g(c.material.particle_density_kg_m3) << "\n";
  o << "particle_friction = " << g(k.particle_friction) << "\n";
  o << "normal_stiffness_n_m = " << g(k.normal_stiffness_n_m) << "\n";
  o << "normal_stiffness_mg_over_d = "
    << g(k.normal_stiffness_n_m * d.particle_diameter_m / (k.reference_mass_kg * d.gravity_m_s2))
    << "\n";
  o << "tangential_stiffness_ratio = " << g(d.tangential_stiffness_ratio) << "\n";
  o << "normal_damping_n_s_m = " << g(k.normal_damping_n_s_m) << "\n";
  o << "restitution = " << g(k.restitution) << "\n";
  o << "tangential_damping_ratio = " << g(d.tangential_damping_ratio) << "\n";
  o << "time_step_s = " << g(k.time_step_s) << "\n\n[protocol]\n";
  o << "pressure_pa = " << g(p.pressure_pa) << "\n";
  o << "stiffness_number = " << g(p.stiffness_number) << "   # k_n / (P d_p)\n";
  o << "wall_pressure_pa = " << g(p.wall_pressure_pa) << "\n";
  o << "wall_stiffness_number = " << g(p.wall_stiffness_number) << "   # of the wall cells\n";
  o << "wall_lateral_rate_cap = " << g(p.wall_lateral_rate_cap) << "   # V / H\n";
  o << "particles = " << p.particles << "\n";
  o << "wall_particles = " << p.wall_particles << "\n";
  o << "replicas = " << p.replicas << "\n";
  o << "transient_strain = " << g(p.transient_strain) << "\n";
  o << "average_strain = " << g(p.average_strain) << "\n";
  o << "cpu_seconds = " << g(s.cpu_seconds) << "\n\n";
  if (s.bulk.empty()) {
    o << "# no simple-shear cells in this run (--no-bulk): no [bulk] section\n";
  } else {
    o << "[bulk]\n";
    const char* names[] = {"mu_s", "mu_2", "I_0"};
    if (s.mu.ok)
      for (int q = 0; q < 3; ++q)
        o << names[q] << " = " << g(s.mu.value[q]) << "\n"
          << names[q] << "_se = " << g(s.mu.se[q]) << "\n";
    else  // no numbers that a reader of the table could take for a fit
      o << "# mu(I) not fitted (mu_fit_message): no mu_s, mu_2, I_0\n";
    fit_keys(o, "mu", s.mu);
    if (s.phi.ok) {
      o << "phi_0 = " << g(s.phi.value[0]) << "\nphi_0_se = " << g(s.phi.se[0]) << "\n";
      o << "phi_slope = " << g(s.phi.value[1]) << "   # phi = phi_0 - phi_slope I\n";
      o << "phi_slope_se = " << g(s.phi.se[1]) << "\n";
    } else {
      o << "# phi(I) not fitted (phi_fit_message): no phi_0, phi_slope\n";
    }
    fit_keys(o, "phi", s.phi);
    o << "points_I = [";
    for (std::size_t q = 0; q < s.bulk.size(); ++q)
      o << (q ? ", " : "") << g(s.bulk[q].inertial_number);
    o << "]\npoints_mu = [";
    for (std::size_t q = 0; q < s.bulk.size(); ++q) o << (q ? ", " : "") << g(s.bulk[q].mu);
    o << "]\npoints_mu_se = [";
    for (std::size_t q = 0; q < s.bulk.size(); ++q) o << (q ? ", " : "") << g(s.bulk[q].mu_se);
    o << "]\npoints_phi = [";
    for (std::size_t q = 0; q < s.bulk.size(); ++q) o << (q ? ", " : "") << g(s.bulk[q].phi);
    o << "]\npoints_phi_se = [";
    for (std::size_t q = 0; q < s.bulk.size(); ++q) o << (q ? ", " : "") << g(s.bulk[q].phi_se);
    o << "]\n";
  }
  for (const WallSummary& w : s.walls) {
    o << "\n[wall." << w.surface << "]\n";
    o << "friction = " << g(w.friction) << "\n";
    o << "slip_limit = " << g(w.slip_limit) << "\n";
    o << "slip_limit_se = " << g(w.slip_limit_se) << "\n";
    o << "simulated = " << (w.simulated ? "true" : "false")
      << (w.simulated ? "\n" : "   # frictionless wall: no tangential force, 0 exactly\n");
    if (!w.simulated) continue;
    o << "points_I = [";
    for (std::size_t q = 0; q < w.points.size(); ++q)
      o << (q ? ", " : "") << g(w.points[q].inertial_number);
    o << "]\npoints_wall_mu = [";
    for (std::size_t q = 0; q < w.points.size(); ++q) o << (q ? ", " : "") << g(w.points[q].mu);
    o << "]\npoints_wall_mu_se = [";
    for (std::size_t q = 0; q < w.points.size(); ++q) o << (q ? ", " : "") << g(w.points[q].mu_se);
    o << "]\nslip_velocity_over_top_velocity = [";
    for (std::size_t q = 0; q < w.points.size(); ++q)
      o << (q ? ", " : "") << g(w.points[q].slip_velocity_m_s / w.points[q].top_velocity_m_s);
    o << "]\n# u_x / V of the mobile particles in bins of d_p from the wall (centre heights 0.5, "
         "1.5, ... d_p), one array per point\nprofile_u_over_top_velocity = [";
    for (std::size_t q = 0; q < w.points.size(); ++q) {
      o << (q ? ", " : "") << "[";
      const PointSummary& pt = w.points[q];
      for (std::size_t b = 0; b < pt.profile_u_m_s.size(); ++b)
        o << (b ? ", " : "") << g(pt.profile_u_m_s[b] / pt.top_velocity_m_s);
      o << "]";
    }
    o << "]\nbulk_shear_rate_s = [";
    for (std::size_t q = 0; q < w.points.size(); ++q)
      o << (q ? ", " : "") << g(w.points[q].bulk_shear_rate_s);
    o << "]\n";
    o << "# the uncontrolled cell's sigma_xx / sigma_wall (slip direction) and sigma_zz / "
         "sigma_wall\n";
    o << "natural_lateral_ratio = " << g(w.natural_slip_ratio) << "\n";
    o << "natural_lateral_ratio_se = " << g(w.natural_slip_ratio_se) << "\n";
    o << "natural_transverse_ratio = " << g(w.natural_transverse_ratio) << "\n";
    o << "natural_transverse_ratio_se = " << g(w.natural_transverse_ratio_se) << "\n";
    // One series per controlled direction: prefix lateral_ (slip direction) or transverse_.
    for (const Lateral dir : {Lateral::slip, Lateral::transverse}) {
      std::vector<const LateralSummary*> ser;
      for (const LateralSummary& l : w.lateral)
        if (l.lateral == dir) ser.push_back(&l);
      if (ser.empty()) continue;
      const std::string pre = dir == Lateral::slip ? "lateral_" : "transverse_";
      auto arr = [&](const std::string& key, auto get) {
        o << pre << key << " = [";
        for (std::size_t q = 0; q < ser.size(); ++q) o << (q ? ", " : "") << g(get(*ser[q]));
        o << "]\n";
      };
      o << "# per imposed " << (dir == Lateral::slip ? "sigma_xx" : "sigma_zz")
        << " / P (ratio_imposed): the measured ratio to the wall normal stress (ratio; not\n"
           "# always the imposed one, nor always increasing: the bulk creeps), the other lateral\n"
           "# ratio, the slip limit, the wall layer's speed / V and ln(L_end / L_start) of the "
           "period\n";
      arr("ratio_imposed", [](const LateralSummary& l) { return l.target; });
      arr("ratio", [](const LateralSummary& l) {
        return l.lateral == Lateral::slip ? l.slip_ratio : l.transverse_ratio;
      });
      arr("ratio_se", [](const LateralSummary& l) {
        return l.lateral == Lateral::slip ? l.slip_ratio_se : l.transverse_ratio_se;
      });
      arr("other_ratio", [](const LateralSummary& l) {
        return l.lateral == Lateral::slip ? l.transverse_ratio : l.slip_ratio;
      });
      arr("slip_limit", [](const LateralSummary& l) { return l.slip_limit; });
      arr("slip_limit_se", [](const LateralSummary& l) { return l.slip_limit_se; });
      arr("wall_layer_speed_ratio", [](const LateralSummary& l) { return l.speed_ratio; });
      arr("strain_of_period", [](const LateralSummary& l) { return l.lateral_strain; });
      o << pre << "stiffness_number = " << g(p.wall_stiffness_number) << "\n";
    }
  }
  return o.str();
}

std::string gnuplot_script(const Summary& s, const std::string& terminal, const std::string& out) {
  std::ostringstream o;
  o << "set terminal " << terminal << "\nset output '" << out << "'\n";
  o << "$bulk << EOD\n";
  for (const PointSummary& p : s.bulk)
    o << g(p.inertial_number) << ' ' << g(p.inertial_number_se) << ' ' << g(p.mu) << ' '
      << g(p.mu_se) << ' ' << g(p.phi) << ' ' << g(p.phi_se) << '\n';
  o << "EOD\n";
  o << "set multiplot layout 1,2\nset logscale x\nset format x '10^{%L}'\nset xlabel 'I'\n"
       "set key top left Left reverse\nset grid\n";
  if (s.mu.ok)
    o << "mu_s = " << g(s.mu.value[0]) << "; mu_2 = " << g(s.mu.value[1])
      << "; I_0 = " << g(s.mu.value[2]) << "\n";
  if (s.phi.ok) o << "phi_0 = " << g(s.phi.value[0]) << "; b = " << g(s.phi.value[1]) << "\n";
  o << "set ylabel 'mu = tau / P'\n";
  o << "plot $bulk using 1:3:2:4 with xyerrorbars pt 7 title 'DEM (replica s.e.)'";
  if (s.mu.ok)
    o << ", mu_s + (mu_2 - mu_s) / (1 + I_0 / x) lw 2 title sprintf('fit: mu_s %.3f, mu_2 %.3f, "
         "I_0 %.3g', mu_s, mu_2, I_0)";
  o << "\n";
  o << "set ylabel 'solid fraction phi'\n";
  o << "plot $bulk using 1:5:2:6 with xyerrorbars pt 7 title 'DEM (replica s.e.)'";
  if (s.phi.ok) o << ", phi_0 - b * x lw 2 title sprintf('fit: phi_0 %.4f, b %.3f', phi_0, b)";
  o << "\n";
  o << "unset multiplot\n";
  return o.str();
}

}  // namespace screwflow::rheometry
