// The measurement accumulator against hand-computed values.

#include <catch2/catch.hpp>

#include "scratch.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "dem/dem_cases.hpp"
#include "screwflow/case/case_io.hpp"
#include "screwflow/dem/dem.hpp"
#include "screwflow/dem/measure.hpp"
#include "screwflow/dem/output.hpp"
#include "screwflow/dem/replicas.hpp"

using namespace screwflow;
using namespace screwflow::dem;

TEST_CASE("Height above the flight follows z + h (theta - Theta) mod p", "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  const double h = g.lead_m();
  // On the x axis at z = 0 the flight passes through at Theta = 0.
  CHECK(height_above_flight_m(g, 0.0, 0.005, 0.0, 0.0) == Approx(0.0).margin(1e-15));
  CHECK(height_above_flight_m(g, 0.0, 0.005, 0.0, 0.004) == Approx(0.004));
  // Quarter turn: theta = pi/2 adds h pi/2 = p/4.
  CHECK(height_above_flight_m(g, 0.0, 0.0, 0.005, 0.001) == Approx(0.001 + h * kPi / 2));
  // Turning the screw by Theta lowers the height by h Theta (mod p).
  CHECK(height_above_flight_m(g, 1.0, 0.005, 0.0, 0.004) == Approx(0.004 - h));
  CHECK(height_above_flight_m(g, 2.0, 0.005, 0.0, 0.004) == Approx(0.004 - 2 * h + g.pitch_m));
  CHECK(flight_side(g, 0.0, 0.005, 0.0, 0.001) == Surface::trailing);
  CHECK(flight_side(g, 0.0, 0.005, 0.0, 0.015) == Surface::leading);
}

TEST_CASE("Uniform wall tractions give the hand-computed moments", "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.radial_bins = 5;
  o.axial_wall_bins = 8;
  o.blocks = 2;
  o.speed_rad_s = 20;
  Measurement m(g, o);
  const double p = g.pitch_m, rb = g.barrel_radius_m;
  const double pressure = 100.0;  // Pa on the barrel
  // One contact per axial bin per sample, each carrying the bin's share of P * area.
  const int nb = o.axial_wall_bins;
  const double bin_area = 2 * kPi * rb * p / nb;
  for (int sample = 0; sample < 4; ++sample) {
    m.begin_sample(0.0, sample / 2);
    for (int i = 0; i < nb; ++i) {
      const double zeta = (i + 0.5) * p / nb;
      // At theta = 0, Theta = 0: a = z, zeta = p - z.
      const double x[3] = {rb - 0.0005, 0.0, p - zeta};
      const double xc[3] = {rb, 0.0, p - zeta};
      const double f[3] = {-pressure * bin_area, 0.0, 0.0};  // barrel pushes inwards
      const double slip[3] = {0.0, 1.0, 0.0};
      m.add_wall_contact(Surface::barrel, x, xc, f, slip);
    }
    m.end_sample();
  }
  const MeasuredFields r = m.result();
  const WallProfile& b = r.wall(Surface::barrel);
  REQUIRE(b.bins.size() == static_cast<std::size_t>(nb));
  for (const WallBin& bin : b.bins) {
    CHECK(bin.pressure_pa == Approx(pressure));
    CHECK(bin.pressure_stderr_pa == Approx(0.0).margin(1e-9));
    CHECK(bin.samples == 4);
  }
  CHECK(b.mean_pressure_pa == Approx(pressure));
  CHECK(r.mean_barrel_pressure_pa == Approx(pressure));
  // Normalised by the mean barrel pressure: Pb0 = p, Pb1 = p^2 / 2.
  CHECK(r.moments.pb0 == Approx(p));
  CHECK(r.moments.pb1 == Approx(p * p / 2));
  CHECK(r.moments.ps0 == 0.0);
  // No tangential force: no mobilised friction.
  CHECK(b.mobilised_friction == Approx(0.0).margin(1e-12));
}

TEST_CASE("Shear along the slip over normal force is the mobilised friction", "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.speed_rad_s = 20;
  Measurement m(g, o);
  m.begin_sample(0.0, 0);
  const double rb = g.barrel_radius_m;
  const double x[3] = {0.0, rb - 0.0005, 0.004};
  const double xc[3] = {0.0, rb, 0.004};
  // Normal 2 N inwards (-y), tangential 0.6 N opposing a slip along +x (theta direction is -x at
  // +y).
  const double f[3] = {-0.6, -2.0, 0.0};
  const double slip[3] = {3.0, 0.0, 0.0};
  m.add_wall_contact(Surface::barrel, x, xc, f, slip);
  m.end_sample();
  const MeasuredFields r = m.result();
  CHECK(r.wall(Surface::barrel).mobilised_friction == Approx(0.3));
}

TEST_CASE("Friction off the slip: its magnitude, its axial component and that of its slip part",
          "[dem][measure]") {
  // The barrel contact above (normal 2 N along -y) with the tangential force (-0.6, 0, 0.8) N,
  // |f_t| = 1 N: for a slip along +x the part against the slip is 0.6 N (mobilised 0.3) and has no
  // axial component; for a slip along (0.6, 0, 0.8) it is f_t . s_hat = 0.28 N along the slip
  // (mobilised -0.14), axial 0.28 * 0.8 = 0.224 N. Either way the magnitude is 0.5 and the axial
  // component 0.4 of the normal force.
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.speed_rad_s = 20;
  const double rb = g.barrel_radius_m;
  const double x[3] = {0.0, rb - 0.0005, 0.004};
  const double xc[3] = {0.0, rb, 0.004};
  const double f[3] = {-0.6, -2.0, 0.8};
  const double slips[2][3] = {{3.0, 0.0, 0.0}, {0.6, 0.0, 0.8}};
  const double mobilised[2] = {0.3, -0.14}, axial_along[2] = {0.0, 0.112};
  for (int k = 0; k < 2; ++k) {
    Measurement m(g, o);
    m.begin_sample(0.0, 0);
    m.add_wall_contact(Surface::barrel, x, xc, f, slips[k]);
    m.end_sample();
    const MeasuredFields fields = m.result();
    const WallProfile& w = fields.wall(Surface::barrel);
    CHECK(w.mobilised_friction == Approx(mobilised[k]));
    CHECK(w.friction_magnitude == Approx(0.5));
    CHECK(w.friction_axial == Approx(0.4));
    CHECK(w.friction_axial_along_motion == Approx(axial_along[k]).margin(1e-12));
  }
}

TEST_CASE("Replicas combine the friction components only when every replica measured them",
          "[dem][io]") {
  // A summary written before the components were measured has none; averaging it in as zeros
  // would halve them. Both measured: the mean of the two, the error |a - b| / 2.
  ReplicaData a, b;
  for (ReplicaData* x : {&a, &b}) {
    x->summary.status = "completed";
    x->summary.particles = 10;
  }
  a.summary.seed = 1;
  b.summary.seed = 2;
  a.summary.has_friction_components = true;
  a.summary.friction_axial.barrel = -0.2;
  ReplicaCombination c = combine_replicas({a, b});
  CHECK(!c.mean.has_friction_components);
  b.summary.has_friction_components = true;
  b.summary.friction_axial.barrel = -0.3;
  c = combine_replicas({a, b});
  CHECK(c.mean.has_friction_components);
  CHECK(c.mean.friction_axial.barrel == Approx(-0.25));
  CHECK(c.se.friction_axial.barrel == Approx(0.05));
  // Through the files: written only when measured, and read back so.
  const auto dir = screwflow::testing::scratch_dir("dem_components").string();
  a.summary.name = "components";
  a.summary.has_friction_components = false;
  write_dem_files(dir, a.summary, MeasuredFields{});
  CHECK(!read_dem_summary(dir).has_friction_components);
}

TEST_CASE("Particle velocities give V_a, phi_b and the kinetic pressure", "[dem][measure]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.radial_bins = 4;
  o.blocks = 2;
  o.speed_rad_s = 20;
  Measurement m(g, o);
  const double rb = g.barrel_radius_m;
  const double r = rb - 0.0005;  // in the outermost bin
  const double vt = 0.1, vz = 0.05;
  for (int sample = 0; sample < 2; ++sample) {
    m.begin_sample(0.0, sample);
    for (int k = 0; k < 8; ++k) {
      const double th = 2 * kPi * k / 8;
      const double x[3] = {r * std::cos(th), r * std::sin(th), 0.001 * k};
      // Rigid azimuthal motion vt e_theta plus vz e_z; half the particles with +dv, half -dv
      // radially.
      const double dv = (k % 2 == 0) ? 0.01 : -0.01;
      const double v[3] = {-vt * std::sin(th) + dv * std::cos(th),
                           vt * std::cos(th) + dv * std::sin(th), vz};
      m.add_particle(x, v, 0.0005, 1e-6);
    }
    m.end_sample();
  }
  const MeasuredFields f = m.result();
  CHECK(f.axial_velocity_m_s == Approx(vz));
  CHECK(f.scaled_axial_velocity == Approx(vz / (20 * rb)));
  CHECK(f.scaled_axial_velocity_stderr == Approx(0.0).margin(1e-12));
  CHECK(f.phi_b_deg == Approx(std::atan2(vz, vt) * 180 / kPi));
  const RadialBin& outer = f.profile.back();
  CHECK(outer.v_theta_m_s == Approx(vt));
  CHECK(outer.v_r_m_s == Approx(0.0).margin(1e-12));
  // Kinetic pressure: (1/3V) sum m dv^2 per sample; 8 particles of 1e-6 kg with dv = 0.01.
  const double r1 = g.shaft_radius_m + 3 * (rb - g.shaft_radius_m) / 4;
  const double t = g.flight_thickness_m, rt = rb - g.clearance_m;
  // The flight (axial thickness t up to r_tip) takes pi t (rt^2 - r1^2) of the annulus.
  const double vol = kPi * (rb * rb - r1 * r1) * g.pitch_m - kPi * t * (rt * rt - r1 * r1);
  CHECK(outer.pressure_pa == Approx(8 * 1e-6 * 0.01 * 0.01 / (3 * vol)));
}

TEST_CASE("Result files round-trip through the readers", "[dem][io]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.speed_rad_s = 20;
  Measurement m(g, o);
  m.begin_sample(0.0, 0);
  const double x[3] = {0.005, 0.0, 0.004}, v[3] = {0.0, 0.1, 0.02};
  m.add_particle(x, v, 0.0005, 1e-6);
  const double xb[3] = {0.0075, 0.0, 0.004}, xc[3] = {0.008, 0.0, 0.004}, fb[3] = {-1.0, 0.2, 0.0},
               slip[3] = {0.0, -1.0, 0.0};
  m.add_wall_contact(Surface::barrel, xb, xc, fb, slip);
  m.end_sample();
  const MeasuredFields f = m.result();
  DemSummary s;
  s.name = "roundtrip";
  s.particles = 1;
  s.steps = 10;
  s.time_step_s = 1e-5;
  s.threads = 2;
  fill_summary(s, f);
  const auto dir = screwflow::testing::scratch_dir("dem_io").string();
  write_dem_files(dir, s, f);
  const DemSummary back = read_dem_summary(dir);
  CHECK(back.name == "roundtrip");
  CHECK(back.particles == 1);
  CHECK(back.threads == 2);
  CHECK(back.scaled_axial_velocity == Approx(f.scaled_axial_velocity));
  CHECK(back.moments.pb0 == Approx(f.moments.pb0));
  CHECK(back.mobilised_friction.barrel == Approx(0.2));
  CHECK(back.friction_magnitude.barrel == Approx(0.2));
  CHECK(back.friction_axial.barrel == Approx(0.0).margin(1e-12));
  const auto walls = read_dem_walls(dir);
  CHECK(walls.size() == f.walls[0].bins.size() * 2 + f.walls[2].bins.size() * 2);
  CHECK(walls.front().surface == Surface::barrel);
  const auto prof = read_dem_profiles(dir);
  CHECK(prof.size() == f.profile.size());
}

TEST_CASE("A particle in the channel lands in its (r, zeta) bin with the exact bin volume",
          "[dem][measure][fields]") {
  const Geometry g = testing::small_screw_geometry();
  MeasureOptions o;
  o.radial_bins = 4;
  o.channel_bins = 5;
  o.blocks = 1;
  o.speed_rad_s = 20;
  Measurement m(g, o);
  const double rs = g.shaft_radius_m, rb = g.barrel_radius_m, p = g.pitch_m;
  const double t = g.flight_thickness_m, dr = (rb - rs) / 4, dz = (p - t) / 5;
  // At theta = 0, Theta = 0: zeta = p - z. Bin (r 1, zeta 2) at its centre.
  const double r = rs + 1.5 * dr, zeta = 0.5 * t + 2.5 * dz;
  const double x[3] = {r, 0.0, p - zeta}, v[3] = {0.01, 0.2, 0.05};
  const double radius = 0.0004, mass = 2e-6;
  m.begin_sample(0.0, 0);
  m.add_particle(x, v, radius, mass);
  m.end_sample();
  const MeasuredFields f = m.result();
  REQUIRE(f.map.size() == 20u);
  const MapBin& b = f.map[1 * 5 + 2];
  CHECK(b.r_m == Approx(r));
  CHECK(b.zeta_m == Approx(zeta));
  const double vol = kPi * ((rs + 2 * dr) * (rs + 2 * dr) - (rs + dr) * (rs + dr)) * dz;
  CHECK(b.volume_m3 == Approx(vol));
  CHECK(b.mass_kg == Approx(mass));
  CHECK(b.solid_fraction == Approx(4.0 / 3.0 * kPi * radius * radius * radius / vol));
  CHECK(b.v_theta_m_s == Approx(0.2));
  CHECK(b.angular_velocity_rad_s == Approx(0.2 / r));
  // Every other bin is empty; the bins' volumes add up to the conveyor's free volume.
  double total = 0;
  for (const MapBin& q : f.map) {
    total += q.volume_m3;
    if (&q != &b) CHECK(q.mass_kg == 0.0);
  }
  const double rt = rb - g.clearance_m;
  CHECK(total == Approx(kPi * (rb * rb - rs * rs) * p - kPi * t * (rt * rt - rs * rs)));
  // Throughput of one particle: m v_z / p, from the maps and from the block accumulators.
  CHECK(f.mass_flow_kg_s == Approx(mass * 0.05 / p));
  CHECK(f.map_fluxes.axial_kg_s == Approx(mass * 0.05 / p));
  // Down-channel flux through a meridional half-plane: m (v_theta / r - omega) / (2 pi).
  CHECK(f.map_fluxes.channel_kg_s == Approx(mass * (0.2 / r - 20.0) / (2 * kPi)));
  // Written as fields.csv, one header line and a row per bin.
  const std::string csv = fields_csv(f);
  CHECK(std::count(csv.begin(), csv.end(), '\n') == 21);
  CHECK(csv.rfind("r_m,zeta_m,volume_m3,mass_kg,solid_fraction", 0) == 0);
}

// A short run of a small conveyor (D_b = 8 d_p, p = D_b, frictionless flights, barrel 0.5).
TEST_CASE("The (r, zeta) maps of a run carry the throughput and reduce to the radial profile",
          "[dem][measure][fields]") {
  testing::SmallConveyor sc;
  sc.dem_extra =
      "time_step_fraction = 0.2\nturns_startup = 0.5\nturns_average = 2\nradial_bins = 4\nseed = "
      "5\nthreads = 1\n";
  const CaseSpec c = parse_case(testing::small_conveyor_text(sc), "small.toml");
  RunOptions opt;
  opt.threads = 1;
  const DemResult res = run_dem(c, opt);
  REQUIRE(res.status == RunStatus::completed);
  const MeasuredFields& f = res.fields;
  const Geometry& g = c.geometry;
  const double p = g.pitch_m, t = g.flight_thickness_m;
  REQUIRE(f.map.size() == static_cast<std::size_t>(f.map_radial_bins * f.map_channel_bins));
  double mass = 0;
  for (const MapBin& b : f.map) mass += b.mass_kg;
  // The measured throughput (block accumulators) against the particles' V_a: M V_a / p.
  CHECK(f.mass_flow_kg_s == Approx(mass * f.axial_velocity_m_s / p).epsilon(1e-9));
  REQUIRE(f.mass_flow_kg_s > 10 * f.mass_flow_se_kg_s);  // a real throughput, not noise
  // Through a plane z = const, from the maps: the same sum m v_z / p.
  CHECK(f.map_fluxes.axial_kg_s == Approx(f.mass_flow_kg_s).epsilon(1e-9));
  // Through a channel cross-section (meridional half-plane of the screw frame): Q = -F, to three
  // standard errors of the sampled balance Q + F (its block means; the blocks' boundary terms
  // telescope, so this overstates the error of the whole run, bounded by M (p - t) / (p T)).
  INFO("Q = " << f.mass_flow_kg_s << " kg/s, F = " << f.map_fluxes.channel_kg_s
              << " kg/s, balance se = " << f.map_fluxes.balance_se_kg_s);
  const double tolerance = 3 * f.map_fluxes.balance_se_kg_s;
  CHECK(std::abs(f.mass_flow_kg_s + f.map_fluxes.channel_kg_s) <= tolerance);
  CHECK(tolerance < 0.2 * f.mass_flow_kg_s);  // the check has teeth
  (void)t;
  // Across every helicoid zeta = const: no net flux. chi^2 of the slabs against the 99.9 %
  // point of chi^2 with as many degrees of freedom (16: 39.25).
  double chi2 = 0;
  int dof = 0;
  for (std::size_t z = 0; z < f.map_fluxes.cross_channel_kg_s.size(); ++z) {
    const double se = f.map_fluxes.cross_channel_se_kg_s[z];
    REQUIRE(se > 0);
    chi2 += std::pow(f.map_fluxes.cross_channel_kg_s[z] / se, 2);
    ++dof;
  }
  REQUIRE(dof == 16);
  CHECK(chi2 < 39.25);
  // Averaged over zeta, the maps are the radial profile.
  const std::vector<RadialBin> red = reduce_map_to_profile(f);
  REQUIRE(red.size() == f.profile.size());
  for (std::size_t i = 0; i < red.size(); ++i) {
    const RadialBin &a = red[i], &b = f.profile[i];
    CHECK(a.r_m == Approx(b.r_m));
    CHECK(a.solid_fraction == Approx(b.solid_fraction).epsilon(1e-9));
    CHECK(a.v_r_m_s == Approx(b.v_r_m_s).epsilon(1e-9).margin(1e-12));
    CHECK(a.v_theta_m_s == Approx(b.v_theta_m_s).epsilon(1e-9));
    CHECK(a.v_z_m_s == Approx(b.v_z_m_s).epsilon(1e-9).margin(1e-12));
    CHECK(a.pressure_pa == Approx(b.pressure_pa).epsilon(1e-9));
  }
  // The stress tensor's trace / 3 is the pressure in every bin (two separate sums of the same
  // virial and kinetic terms: the tensor's projected on each particle's basis, the pressure's
  // scalar), and its block errors are those of a measured field (nonzero where particles are).
  double p_se = 0, rr_se = 0;
  for (const MapBin& q : f.map) {
    const double scale =
        std::abs(q.sigma_rr_pa) + std::abs(q.sigma_tt_pa) + std::abs(q.sigma_zz_pa) + 1e-300;
    CHECK((q.sigma_rr_pa + q.sigma_tt_pa + q.sigma_zz_pa) / 3.0 ==
          Approx(q.pressure_pa).epsilon(1e-12).margin(1e-12 * scale));
    p_se += q.pressure_se_pa;
    rr_se += q.sigma_rr_se_pa;
  }
  CHECK(p_se > 0);
  CHECK(rr_se > 0);
}

TEST_CASE("Replica maps combine into means with the standard error of the replica scatter",
          "[dem][measure][fields]") {
  std::vector<std::vector<MapBin>> reps(3, std::vector<MapBin>(2));
  const double vz[3] = {0.010, 0.013, 0.016}, phi[3] = {0.55, 0.56, 0.60};
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 2; ++i) {
      MapBin& m = reps[k][i];
      m.r_m = 0.004 + 0.001 * i;
      m.zeta_m = 0.002;
      m.volume_m3 = 1e-7;
      m.mass_kg = 1e-4 * (k + 1);
      m.v_z_m_s = vz[k];
      m.v_z_se_m_s = 1.0;  // a run's own error: not used by the combination
      m.solid_fraction = phi[k];
    }
  const std::vector<MapBin> c = combine_replica_maps(reps);
  REQUIRE(c.size() == 2u);
  CHECK(c[1].r_m == Approx(0.005));
  CHECK(c[0].mass_kg == Approx(2e-4));
  CHECK(c[0].v_z_m_s == Approx(0.013));
  // sd of (0.010, 0.013, 0.016) is 0.003; over sqrt(3).
  CHECK(c[0].v_z_se_m_s == Approx(0.003 / std::sqrt(3.0)));
  // phi: mean 0.57, sample variance ((0.02)^2 + (0.01)^2 + (0.03)^2) / 2 = 7e-4.
  CHECK(c[0].solid_fraction == Approx(0.57));
  CHECK(c[0].solid_fraction_se == Approx(std::sqrt(7e-4 / 3)));
  // fields.csv round trip, and a replica of another binning is refused.
  const std::vector<MapBin> back = parse_fields_csv(fields_csv(c), "fields.csv");
  REQUIRE(back.size() == 2u);
  CHECK(back[0].v_z_se_m_s == c[0].v_z_se_m_s);
  CHECK(back[1].solid_fraction == c[1].solid_fraction);
  reps[2][1].zeta_m = 0.003;
  CHECK_THROWS_AS(combine_replica_maps(reps), std::invalid_argument);
  CHECK_THROWS_AS(combine_replica_maps({reps[0]}), std::invalid_argument);
  CHECK_THROWS_AS(parse_fields_csv("r_m,zeta_m\n1,2\n", "bad.csv"), std::runtime_error);
}
