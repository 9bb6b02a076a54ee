// Binning of particle and contact data into fields and wall tractions (see measure.hpp).

#include "screwflow/dem/measure.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "helix_area.hpp"

namespace screwflow::dem {

namespace {

// Per (r, theta) bin accumulators.
enum Field : int {
  kCount,
  kVolume,
  kMass,
  kMvr,
  kMvt,
  kMvz,
  kMvr2,
  kMvt2,
  kMvz2,
  kVirTrace,
  kVirTT,
  kFieldCount
};
// Per wall bin accumulators.
// Per wall bin: contacts, normal force, the friction's component against the particle's motion
// over the wall (shear), its magnitude |f_t|, its axial (e_z) component and the axial component of
// the part against the motion.
enum WallField : int {
  kContacts,
  kNormal,
  kShear,
  kShearMagnitude,
  kAxial,
  kAxialAlong,
  kWallCount
};
// Per block accumulators.
enum BlockField : int { kBlockSamples, kBlockVa, kBlockMomentum, kBlockCount };
// Per block and (r, zeta) bin accumulators (sums over the block's samples).
enum MapField : int {
  kMapVolume,  // particle volume
  kMapMass,
  kMapMvr,
  kMapMvt,
  kMapMomega,  // m v_theta / r
  kMapMvz,
  kMapMvr2,
  kMapMvt2,
  kMapMvz2,
  kMapVir,  // contact virial trace
  // The symmetric contact virial in the local cylindrical basis of each particle's centre,
  // sum 0.5 (l_a f_b + l_b f_a) (N m, compression > 0), and the mixed velocity products.
  kMapVirRR,
  kMapVirTT,
  kMapVirZZ,
  kMapVirRT,
  kMapVirRZ,
  kMapVirTZ,
  kMapMvrvt,
  kMapMvrvz,
  kMapMvtvz,
  kMapCount
};

// The local cylindrical basis at a point (x, y): e_r = (c, s, 0), e_theta = (-s, c, 0), e_z.
struct CylBasis {
  double c = 1, s = 0;
  CylBasis(double cos_theta, double sin_theta) : c(cos_theta), s(sin_theta) {}
  double radial(const double a[3]) const { return a[0] * c + a[1] * s; }
  double azimuthal(const double a[3]) const { return -a[0] * s + a[1] * c; }
};

// Adds w sym(l (x) f) = w 0.5 (l_a f_b + l_b f_a) in the basis b to the map accumulators q.
void add_virial(double* q, const CylBasis& b, const double l[3], const double f[3], double w) {
  const double lr = b.radial(l), lt = b.azimuthal(l), lz = l[2];
  const double fr = b.radial(f), ft = b.azimuthal(f), fz = f[2];
  q[kMapVirRR] += w * lr * fr;
  q[kMapVirTT] += w * lt * ft;
  q[kMapVirZZ] += w * lz * fz;
  q[kMapVirRT] += w * 0.5 * (lr * ft + lt * fr);
  q[kMapVirRZ] += w * 0.5 * (lr * fz + lz * fr);
  q[kMapVirTZ] += w * 0.5 * (lt * fz + lz * ft);
}

double wrap(double v, double period) {
  double w = std::fmod(v, period);
  if (w < 0) w += period;
  if (w >= period) w -= period;
  return w;
}

double stderr_of(const std::vector<double>& values) {
  const auto n = static_cast<double>(values.size());
  if (values.size() < 2) return 0.0;
  double mean = 0;
  for (double v : values) mean += v;
  mean /= n;
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  return std::sqrt(ss / (n * (n - 1.0)));
}

// The stress tensor of a map bin, value and standard error, in the order rr, tt, zz, rt, rz, tz
// (the order of the accumulators kMapVirRR ... kMapVirTZ and of the columns of fields.csv).
using MapMember = double MapBin::*;
std::array<std::pair<MapMember, MapMember>, 6> stress_columns() {
  return {{{&MapBin::sigma_rr_pa, &MapBin::sigma_rr_se_pa},
           {&MapBin::sigma_tt_pa, &MapBin::sigma_tt_se_pa},
           {&MapBin::sigma_zz_pa, &MapBin::sigma_zz_se_pa},
           {&MapBin::sigma_rt_pa, &MapBin::sigma_rt_se_pa},
           {&MapBin::sigma_rz_pa, &MapBin::sigma_rz_se_pa},
           {&MapBin::sigma_tz_pa, &MapBin::sigma_tz_se_pa}}};
}

}  // namespace

const char* to_string(Surface s) {
  switch (s) {
    case Surface::barrel:
      return "barrel";
    case Surface::shaft:
      return "shaft";
    case Surface::leading:
      return "leading";
    case Surface::trailing:
      return "trailing";
  }
  return "?";
}

double height_above_flight_m(const Geometry& g, double screw_angle_rad, double x, double y,
                             double z) {
  const double theta = std::atan2(y, x);
  return wrap(z + g.lead_m() * (theta - screw_angle_rad), g.pitch_m);
}

Surface flight_side(const Geometry& g, double screw_angle_rad, double x, double y, double z) {
  const double a = height_above_flight_m(g, screw_angle_rad, x, y, z);
  return a < 0.5 * g.pitch_m ? Surface::trailing : Surface::leading;
}

Measurement::Measurement(const Geometry& g, const MeasureOptions& o) : g_(g), o_(o) {
  if (!(g.pitch_m > 0) || !(g.barrel_radius_m > g.shaft_radius_m) || !(g.shaft_radius_m >= 0))
    throw std::invalid_argument(
        "Measurement: needs pitch > 0 and barrel radius > shaft radius >= 0");
  if (o.radial_bins < 1 || o.azimuthal_bins < 1 || o.axial_wall_bins < 1 || o.channel_bins < 1 ||
      o.blocks < 1)
    throw std::invalid_argument("Measurement: bin and block counts must be >= 1");
  if (!(g.flight_thickness_m >= 0 && g.flight_thickness_m < g.pitch_m))
    throw std::invalid_argument("Measurement: needs 0 <= flight thickness < pitch");
  static_assert(kMapCount == Measurement::kMapFieldCount, "map layout");
  memo_.assign(std::size_t{1} << kMemoBits, MemoSlot{});
  map_bins_ = o.radial_bins * o.channel_bins;
  map_.assign(static_cast<std::size_t>(o.blocks) * map_bins_ * kMapCount, 0.0);
  field_.assign(static_cast<std::size_t>(o.radial_bins) * o.azimuthal_bins * kFieldCount, 0.0);
  wall_offset_.resize(5);
  wall_lo_.resize(4);
  wall_hi_.resize(4);
  int offset = 0;
  for (Surface s : kSurfaces) {
    const int k = static_cast<int>(s);
    const bool axial = s == Surface::barrel || s == Surface::shaft;
    wall_offset_[k] = offset;
    wall_lo_[k] = axial ? 0.0 : g.shaft_radius_m;
    wall_hi_[k] = axial ? g.pitch_m : g.barrel_radius_m;
    offset += axial ? o.axial_wall_bins : o.radial_bins;
  }
  wall_offset_[4] = offset;
  wall_.assign(static_cast<std::size_t>(offset) * kWallCount, 0.0);
  wall_block_.assign(static_cast<std::size_t>(offset) * o.blocks, 0.0);
  block_.assign(static_cast<std::size_t>(o.blocks) * kBlockCount, 0.0);
}

int Measurement::radial_bin(double r) const {
  const double u = (r - g_.shaft_radius_m) / (g_.barrel_radius_m - g_.shaft_radius_m);
  const int b = static_cast<int>(std::floor(u * o_.radial_bins));
  return std::clamp(b, 0, o_.radial_bins - 1);
}

int Measurement::theta_bin(double x, double y) const {
  if (o_.azimuthal_bins == 1) return 0;
  const double t = wrap(std::atan2(y, x), 2.0 * kPi);
  const int b = static_cast<int>(std::floor(t / (2.0 * kPi) * o_.azimuthal_bins));
  return std::clamp(b, 0, o_.azimuthal_bins - 1);
}

int Measurement::map_bin(double r, double x, double y, double z) const {
  const double t = g_.flight_thickness_m, p = g_.pitch_m;
  const double zeta = p - height_above_flight_m(g_, screw_angle_, x, y, z);
  const double u = (zeta - 0.5 * t) / (p - t);
  const int iz =
      std::clamp(static_cast<int>(std::floor(u * o_.channel_bins)), 0, o_.channel_bins - 1);
  return radial_bin(r) * o_.channel_bins + iz;
}

int Measurement::wall_bin(Surface s, double coordinate) const {
  const int k = static_cast<int>(s);
  const int n = wall_offset_[k + 1] - wall_offset_[k];
  const double u = (coordinate - wall_lo_[k]) / (wall_hi_[k] - wall_lo_[k]);
  return wall_offset_[k] + std::clamp(static_cast<int>(std::floor(u * n)), 0, n - 1);
}

Measurement::Centre Measurement::centre_of(const double x[3]) const {
  Centre q;
  q.r = std::hypot(x[0], x[1]);
  q.c = q.r > 0 ? x[0] / q.r : 1.0;
  q.s = q.r > 0 ? x[1] / q.r : 0.0;
  q.field = (theta_bin(x[0], x[1]) * o_.radial_bins + radial_bin(q.r)) * kFieldCount;
  q.map = map_bin(q.r, x[0], x[1], x[2]);
  return q;
}

Measurement::Centre Measurement::centre(const double x[3]) {
  std::uint64_t b[3];
  std::memcpy(b, x, sizeof b);
  const std::uint64_t h =
      b[0] * 0x9E3779B97F4A7C15ull ^ b[1] * 0xC2B2AE3D27D4EB4Full ^ b[2] * 0x165667B19E3779F9ull;
  MemoSlot& m = memo_[static_cast<std::size_t>(h >> (64 - kMemoBits))];
  if (m.stamp == memo_stamp_ && std::memcmp(m.x, x, sizeof m.x) == 0) return m.v;
  m.x[0] = x[0];
  m.x[1] = x[1];
  m.x[2] = x[2];
  m.v = centre_of(x);
  m.stamp = memo_stamp_;
  return m.v;
}

void Measurement::begin_sample(double screw_angle_rad, int block) {
  if (in_sample_) throw std::logic_error("Measurement::begin_sample: previous sample not ended");
  if (block < 0 || block >= o_.blocks)
    throw std::invalid_argument("Measurement::begin_sample: block out of range");
  // A new stamp empties the memo (the map bins follow the screw angle); slots are set with stamps
  // from 1 on (0: never set), all reset when the count wraps.
  if (++memo_stamp_ == 0) {
    for (MemoSlot& m : memo_) m.stamp = 0;
    memo_stamp_ = 1;
  }
  screw_angle_ = screw_angle_rad;
  current_block_ = block;
  in_sample_ = true;
  sample_mass_ = sample_mass_vz_ = sample_volume_ = 0;
}

void Measurement::add_particle(const double x[3], const double v[3], double radius_m,
                               double mass_kg, double virial_trace, double virial_theta_theta,
                               const double* virial) {
  const Centre ctr = centre(x);
  const double r = ctr.r;
  const double cr = ctr.c, sr = ctr.s;
  const double vr = v[0] * cr + v[1] * sr;
  const double vt = -v[0] * sr + v[1] * cr;
  const double vol = 4.0 / 3.0 * kPi * radius_m * radius_m * radius_m;
  double* f = &field_[ctr.field];
  f[kCount] += 1;
  f[kVolume] += vol;
  f[kMass] += mass_kg;
  f[kMvr] += mass_kg * vr;
  f[kMvt] += mass_kg * vt;
  f[kMvz] += mass_kg * v[2];
  f[kMvr2] += mass_kg * vr * vr;
  f[kMvt2] += mass_kg * vt * vt;
  f[kMvz2] += mass_kg * v[2] * v[2];
  f[kVirTrace] += virial_trace;
  f[kVirTT] += virial_theta_theta;
  double* q = map_cell(ctr.map);
  q[kMapVolume] += vol;
  q[kMapMass] += mass_kg;
  q[kMapMvr] += mass_kg * vr;
  q[kMapMvt] += mass_kg * vt;
  q[kMapMomega] += r > 0 ? mass_kg * vt / r : 0.0;
  q[kMapMvz] += mass_kg * v[2];
  q[kMapMvr2] += mass_kg * vr * vr;
  q[kMapMvt2] += mass_kg * vt * vt;
  q[kMapMvz2] += mass_kg * v[2] * v[2];
  q[kMapVir] += virial_trace;
  q[kMapMvrvt] += mass_kg * vr * vt;
  q[kMapMvrvz] += mass_kg * vr * v[2];
  q[kMapMvtvz] += mass_kg * vt * v[2];
  if (virial) {
    // Cartesian (xx, yy, zz, xy, xz, yz) into the basis: S_ab = e_a . S . e_b.
    const double xx = virial[0], yy = virial[1], zz = virial[2], xy = virial[3], xz = virial[4],
                 yz = virial[5];
    q[kMapVirRR] += xx * cr * cr + yy * sr * sr + 2.0 * xy * cr * sr;
    q[kMapVirTT] += xx * sr * sr + yy * cr * cr - 2.0 * xy * cr * sr;
    q[kMapVirZZ] += zz;
    q[kMapVirRT] += (yy - xx) * cr * sr + xy * (cr * cr - sr * sr);
    q[kMapVirRZ] += xz * cr + yz * sr;
    q[kMapVirTZ] += -xz * sr + yz * cr;
  }
  sample_mass_ += mass_kg;
  sample_mass_vz_ += mass_kg * v[2];
  sample_volume_ += vol;
}

void Measurement::add_pair_contact(const double xi[3], const double xj[3], const double f_on_i[3]) {
  double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
  const double p = g_.pitch_m;
  d[2] -= p * std::round(d[2] / p);
  const double trace = d[0] * f_on_i[0] + d[1] * f_on_i[1] + d[2] * f_on_i[2];
  for (const double* x : {xi, xj}) {
    // e_theta = (-s, c) ((0, 1) on the axis).
    const Centre ctr = centre(x);
    const double et[2] = {ctr.r > 0 ? -ctr.s : 0.0, ctr.c};
    const double tt = (d[0] * et[0] + d[1] * et[1]) * (f_on_i[0] * et[0] + f_on_i[1] * et[1]);
    double* f = &field_[ctr.field];
    f[kVirTrace] += 0.5 * trace;
    f[kVirTT] += 0.5 * tt;
    double* q = map_cell(ctr.map);
    q[kMapVir] += 0.5 * trace;
    add_virial(q, CylBasis(ctr.c, ctr.s), d, f_on_i, 0.5);
  }
}

void Measurement::add_wall_contact(Surface s, const double x[3], const double xc[3],
                                   const double f[3], const double rel_v[3]) {
  double n[3] = {x[0] - xc[0], x[1] - xc[1], x[2] - xc[2]};
  n[2] -= g_.pitch_m * std::round(n[2] / g_.pitch_m);
  const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  if (!(len > 0)) return;
  for (double& c : n) c /= len;
  const double fn = f[0] * n[0] + f[1] * n[1] + f[2] * n[2];
  const double sn = rel_v[0] * n[0] + rel_v[1] * n[1] + rel_v[2] * n[2];
  double u[3] = {rel_v[0] - sn * n[0], rel_v[1] - sn * n[1], rel_v[2] - sn * n[2]};
  const double umag = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  const double ft[3] = {f[0] - fn * n[0], f[1] - fn * n[1], f[2] - fn * n[2]};  // friction
  double shear = 0;
  if (umag > 0) {
    // The friction on the particle opposes its motion over the wall; the wall gets the opposite.
    shear = -(ft[0] * u[0] + ft[1] * u[1] + ft[2] * u[2]) / umag;
  }
  // Particle bin: the contact virial (x - xc).f = len * fn.
  {
    const Centre ctr = centre(x);
    const double et[2] = {ctr.r > 0 ? -ctr.s : 0.0, ctr.c};
    const double tt = len * (n[0] * et[0] + n[1] * et[1]) * (f[0] * et[0] + f[1] * et[1]);
    double* fb = &field_[ctr.field];
    fb[kVirTrace] += len * fn;
    fb[kVirTT] += tt;
    double* q = map_cell(ctr.map);
    q[kMapVir] += len * fn;
    const double l[3] = {len * n[0], len * n[1], len * n[2]};  // x - xc
    add_virial(q, CylBasis(ctr.c, ctr.s), l, f, 1.0);
  }
  double coordinate;
  if (s == Surface::barrel || s == Surface::shaft) {
    coordinate = g_.pitch_m - height_above_flight_m(g_, screw_angle_, xc[0], xc[1], xc[2]);
  } else {
    coordinate = std::hypot(xc[0], xc[1]);
  }
  const int b = wall_bin(s, coordinate);
  double* w = &wall_[static_cast<std::size_t>(b) * kWallCount];
  w[kContacts] += 1;
  w[kNormal] += fn;
  w[kShear] += shear;
  w[kShearMagnitude] += std::sqrt(ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2]);
  w[kAxial] += ft[2];
  if (umag > 0) w[kAxialAlong] += -shear * u[2] / umag;  // (f_t . u_hat) u_hat, e_z component
  wall_block_[static_cast<std::size_t>(b) * o_.blocks + current_block_] += fn;
}

void Measurement::end_sample() {
  if (!in_sample_) throw std::logic_error("Measurement::end_sample without begin_sample");
  in_sample_ = false;
  ++samples_;
  volume_sum_ += sample_volume_;
  double* bl = &block_[static_cast<std::size_t>(current_block_) * kBlockCount];
  bl[kBlockSamples] += 1;
  if (sample_mass_ > 0) bl[kBlockVa] += sample_mass_vz_ / sample_mass_;
  bl[kBlockMomentum] += sample_mass_vz_;
}

std::vector<double> Measurement::state() const {
  std::vector<double> s;
  s.reserve(field_.size() + wall_.size() + wall_block_.size() + block_.size() + map_.size() + 2);
  s.push_back(static_cast<double>(samples_));
  s.push_back(volume_sum_);
  for (const auto* v : {&field_, &wall_, &wall_block_, &block_, &map_})
    s.insert(s.end(), v->begin(), v->end());
  return s;
}

void Measurement::restore(const std::vector<double>& s) {
  const std::size_t n =
      2 + field_.size() + wall_.size() + wall_block_.size() + block_.size() + map_.size();
  if (s.size() != n) throw std::invalid_argument("Measurement::restore: state of another layout");
  samples_ = static_cast<long long>(s[0]);
  volume_sum_ = s[1];
  auto it = s.begin() + 2;
  for (auto* v : {&field_, &wall_, &wall_block_, &block_, &map_}) {
    std::copy(it, it + static_cast<std::ptrdiff_t>(v->size()), v->begin());
    it += static_cast<std::ptrdiff_t>(v->size());
  }
  in_sample_ = false;
}

void Measurement::map_result(MeasuredFields& out) const {
  const int nr = o_.radial_bins, nz = o_.channel_bins, nb = o_.blocks;
  const double rs = g_.shaft_radius_m, rb = g_.barrel_radius_m, p = g_.pitch_m;
  const double t = g_.flight_thickness_m, h = g_.lead_m();
  const double r_tip = std::max(rs, rb - g_.clearance_m);
  const double dr = (rb - rs) / nr, dz = (p - t) / nz;
  const double omega = o_.speed_rad_s;
  out.map_radial_bins = nr;
  out.map_channel_bins = nz;
  out.map.assign(static_cast<std::size_t>(map_bins_), MapBin{});
  std::vector<double> block_n(static_cast<std::size_t>(nb));
  double n_total = 0;
  for (int b = 0; b < nb; ++b) {
    block_n[b] = block_[static_cast<std::size_t>(b) * kBlockCount + kBlockSamples];
    n_total += block_n[b];
  }
  struct Derived {
    double phi = 0, vr = 0, vt = 0, vz = 0, om = 0, pressure = 0;
    std::array<double, 6> sigma{};  // rr, tt, zz, rt, rz, tz
    bool mass = false;
  };
  // Fields of a bin from its sums q over n samples, bin volume V.
  auto derive = [](const double* q, double n, double V) {
    Derived d;
    if (!(n > 0) || !(V > 0)) return d;
    d.phi = q[kMapVolume] / (V * n);
    // Kinetic stress sum m v'_a v'_b about the bin's mean velocity (rr, tt, zz, rt, rz, tz).
    std::array<double, 6> k{};
    const double m = q[kMapMass];
    if (m > 0) {
      d.mass = true;
      d.vr = q[kMapMvr] / m;
      d.vt = q[kMapMvt] / m;
      d.vz = q[kMapMvz] / m;
      d.om = q[kMapMomega] / m;
      k = {q[kMapMvr2] - q[kMapMvr] * d.vr,  q[kMapMvt2] - q[kMapMvt] * d.vt,
           q[kMapMvz2] - q[kMapMvz] * d.vz,  q[kMapMvrvt] - q[kMapMvr] * d.vt,
           q[kMapMvrvz] - q[kMapMvr] * d.vz, q[kMapMvtvz] - q[kMapMvt] * d.vz};
    }
    d.pressure = (q[kMapVir] + (k[0] + k[1] + k[2])) / (3.0 * V * n);
    const int vir[6] = {kMapVirRR, kMapVirTT, kMapVirZZ, kMapVirRT, kMapVirRZ, kMapVirTZ};
    for (int c = 0; c < 6; ++c) d.sigma[c] = (q[vir[c]] + k[c]) / (V * n);
    return d;
  };
  MapFluxes& fx = out.map_fluxes;
  fx.cross_channel_kg_s.assign(static_cast<std::size_t>(nz), 0.0);
  fx.cross_channel_se_kg_s.assign(static_cast<std::size_t>(nz), 0.0);
  std::vector<double> slab_block(static_cast<std::size_t>(nb) * nz, 0.0);
  std::vector<double> q(kMapCount);
  for (int ir = 0; ir < nr; ++ir) {
    const double r1 = rs + ir * dr, r2 = rs + (ir + 1) * dr;
    for (int iz = 0; iz < nz; ++iz) {
      const int bin = ir * nz + iz;
      MapBin& m = out.map[static_cast<std::size_t>(bin)];
      m.r_m = 0.5 * (r1 + r2);
      m.zeta_m = 0.5 * t + (iz + 0.5) * dz;
      m.volume_m3 = kPi * (r2 * r2 - r1 * r1) * dz;
      if ((iz == 0 || iz == nz - 1) && r2 > r_tip) {
        const double a = std::max(r1, r_tip);
        m.volume_m3 += kPi * (r2 * r2 - a * a) * 0.5 * t;
      }
      std::fill(q.begin(), q.end(), 0.0);
      std::vector<double> phi_b, vr_b, vt_b, vz_b, om_b, p_b;
      std::array<std::vector<double>, 6> sigma_b;
      for (int b = 0; b < nb; ++b) {
        const double* c = &map_[(static_cast<std::size_t>(b) * map_bins_ + bin) * kMapCount];
        for (int k = 0; k < kMapCount; ++k) q[k] += c[k];
        if (!(block_n[b] > 0)) continue;
        const Derived d = derive(c, block_n[b], m.volume_m3);
        phi_b.push_back(d.phi);
        p_b.push_back(d.pressure);
        for (int j = 0; j < 6; ++j) sigma_b[j].push_back(d.sigma[j]);
        if (d.mass) {
          vr_b.push_back(d.vr);
          vt_b.push_back(d.vt);
          vz_b.push_back(d.vz);
          om_b.push_back(d.om);
        }
        slab_block[static_cast<std::size_t>(b) * nz + iz] -=
            (c[kMapMvz] + h * (c[kMapMomega] - omega * c[kMapMass])) / (block_n[b] * dz);
      }
      const Derived d = derive(q.data(), n_total, m.volume_m3);
      m.mass_kg = n_total > 0 ? q[kMapMass] / n_total : 0.0;
      m.solid_fraction = d.phi;
      m.v_r_m_s = d.vr;
      m.v_theta_m_s = d.vt;
      m.v_z_m_s = d.vz;
      m.angular_velocity_rad_s = d.om;
      m.pressure_pa = d.pressure;
      m.solid_fraction_se = stderr_of(phi_b);
      m.v_r_se_m_s = stderr_of(vr_b);
      m.v_theta_se_m_s = stderr_of(vt_b);
      m.v_z_se_m_s = stderr_of(vz_b);
      m.angular_velocity_se_rad_s = stderr_of(om_b);
      m.pressure_se_pa = stderr_of(p_b);
      const auto cols = stress_columns();
      for (int c = 0; c < 6; ++c) {
        m.*cols[c].first = d.sigma[c];
        m.*cols[c].second = stderr_of(sigma_b[c]);
      }
      if (n_total > 0) {
        fx.axial_kg_s += q[kMapMvz] / (n_total * p);
        fx.channel_kg_s += (q[kMapMomega] - omega * q[kMapMass]) / (n_total * 2.0 * kPi);
        fx.cross_channel_kg_s[static_cast<std::size_t>(iz)] -=
            (q[kMapMvz] + h * (q[kMapMomega] - omega * q[kMapMass])) / (n_total * dz);
      }
    }
  }
  {
    std::vector<double> v;
    for (int b = 0; b < nb; ++b) {
      if (!(block_n[b] > 0)) continue;
      double sum = 0;
      for (int iz = 0; iz < nz; ++iz) sum += slab_block[static_cast<std::size_t>(b) * nz + iz];
      v.push_back(-sum * dz / p);
    }
    fx.balance_kg_s = fx.axial_kg_s + fx.channel_kg_s;
    fx.balance_se_kg_s = stderr_of(v);
  }
  for (int iz = 0; iz < nz; ++iz) {
    std::vector<double> v;
    for (int b = 0; b < nb; ++b)
      if (block_n[b] > 0) v.push_back(slab_block[static_cast<std::size_t>(b) * nz + iz]);
    fx.cross_channel_se_kg_s[static_cast<std::size_t>(iz)] = stderr_of(v);
  }
}

std::vector<RadialBin> reduce_map_to_profile(const MeasuredFields& f) {
  const int nr = f.map_radial_bins, nz = f.map_channel_bins;
  std::vector<RadialBin> out(static_cast<std::size_t>(nr));
  for (int ir = 0; ir < nr; ++ir) {
    RadialBin& b = out[static_cast<std::size_t>(ir)];
    double vol = 0, phi_vol = 0, mass = 0, mvr = 0, mvt = 0, mvz = 0, pv = 0;
    for (int iz = 0; iz < nz; ++iz) {
      const MapBin& m = f.map[static_cast<std::size_t>(ir * nz + iz)];
      b.r_m = m.r_m;
      vol += m.volume_m3;
      phi_vol += m.solid_fraction * m.volume_m3;
      pv += m.pressure_pa * m.volume_m3;
      mass += m.mass_kg;
      mvr += m.mass_kg * m.v_r_m_s;
      mvt += m.mass_kg * m.v_theta_m_s;
      mvz += m.mass_kg * m.v_z_m_s;
    }
    if (mass > 0) {
      b.v_r_m_s = mvr / mass;
      b.v_theta_m_s = mvt / mass;
      b.v_z_m_s = mvz / mass;
    }
    double mean_flow = 0;  // sum_z m |v_z - v_r|^2
    for (int iz = 0; iz < nz; ++iz) {
      const MapBin& m = f.map[static_cast<std::size_t>(ir * nz + iz)];
      const double a = m.v_r_m_s - b.v_r_m_s, c = m.v_theta_m_s - b.v_theta_m_s,
                   e = m.v_z_m_s - b.v_z_m_s;
      mean_flow += m.mass_kg * (a * a + c * c + e * e);
    }
    if (vol > 0) {
      b.solid_fraction = phi_vol / vol;
      b.pressure_pa = (pv + mean_flow / 3.0) / vol;
    }
  }
  return out;
}

std::string fields_csv(const MeasuredFields& f) {
  return fields_csv(f.map);
}

namespace {
// The columns of fields.csv, in order: the 16 of the first version, then the stress tensor.
constexpr std::size_t kLegacyColumns = 16;
std::vector<MapMember> map_columns() {
  std::vector<MapMember> c{&MapBin::r_m,
                           &MapBin::zeta_m,
                           &MapBin::volume_m3,
                           &MapBin::mass_kg,
                           &MapBin::solid_fraction,
                           &MapBin::solid_fraction_se,
                           &MapBin::v_r_m_s,
                           &MapBin::v_r_se_m_s,
                           &MapBin::v_theta_m_s,
                           &MapBin::v_theta_se_m_s,
                           &MapBin::v_z_m_s,
                           &MapBin::v_z_se_m_s,
                           &MapBin::angular_velocity_rad_s,
                           &MapBin::angular_velocity_se_rad_s,
                           &MapBin::pressure_pa,
                           &MapBin::pressure_se_pa};
  for (const auto& [value, se] : stress_columns()) {
    c.push_back(value);
    c.push_back(se);
  }
  return c;
}
constexpr const char* kLegacyFieldsHeader =
    "r_m,zeta_m,volume_m3,mass_kg,solid_fraction,solid_fraction_se,v_r_m_s,v_r_se_m_s,"
    "v_theta_m_s,v_theta_se_m_s,v_z_m_s,v_z_se_m_s,angular_velocity_rad_s,"
    "angular_velocity_se_rad_s,pressure_pa,pressure_se_pa";
constexpr const char* kStressHeader =
    ",sigma_rr_pa,sigma_rr_se_pa,sigma_tt_pa,sigma_tt_se_pa,sigma_zz_pa,sigma_zz_se_pa,"
    "sigma_rt_pa,sigma_rt_se_pa,sigma_rz_pa,sigma_rz_se_pa,sigma_tz_pa,sigma_tz_se_pa";
const std::string& fields_header() {
  static const std::string h = std::string(kLegacyFieldsHeader) + kStressHeader;
  return h;
}
}  // namespace

std::vector<MapBin> parse_fields_csv(const std::string& text, const std::string& path) {
  std::vector<MapBin> out;
  std::size_t pos = 0;
  int line_no = 0;
  std::vector<MapMember> cols = map_columns();
  bool legacy = false;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (line_no == 1) {
      // A file of the first version has no stress tensor: its members are NaN (unknown).
      legacy = line == kLegacyFieldsHeader;
      if (legacy)
        cols.resize(kLegacyColumns);
      else if (line != fields_header())
        throw std::runtime_error(path + ": line 1: not the header of fields.csv");
      continue;
    }
    if (line.empty()) continue;
    MapBin m;
    if (legacy)
      for (const auto& [value, se] : stress_columns())
        m.*value = m.*se = std::numeric_limits<double>::quiet_NaN();
    std::size_t a = 0;
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const std::size_t b = k + 1 < cols.size() ? line.find(',', a) : line.size();
      if (b == std::string::npos)
        throw std::runtime_error(path + ": line " + std::to_string(line_no) + ": " +
                                 std::to_string(k + 1) + " columns instead of " +
                                 std::to_string(cols.size()));
      const std::string cell = line.substr(a, b - a);
      char* e = nullptr;
      const double v = std::strtod(cell.c_str(), &e);
      const bool unknown = k >= kLegacyColumns && cell == "nan";
      if (cell.empty() || e != cell.c_str() + cell.size() || (!std::isfinite(v) && !unknown))
        throw std::runtime_error(path + ": line " + std::to_string(line_no) + ", column " +
                                 std::to_string(k + 1) + ": '" + cell + "' is not a number");
      m.*cols[k] = v;
      a = b + 1;
    }
    out.push_back(m);
  }
  if (line_no == 0) throw std::runtime_error(path + ": empty (no header)");
  return out;
}

std::vector<MapBin> combine_replica_maps(const std::vector<std::vector<MapBin>>& replicas) {
  const std::size_t n = replicas.size();
  if (n < 2) throw std::invalid_argument("combine_replica_maps: needs at least 2 replicas");
  const std::size_t bins = replicas[0].size();
  for (const auto& r : replicas)
    if (r.size() != bins)
      throw std::invalid_argument("combine_replica_maps: the replicas have different bin counts");
  std::vector<MapBin> out(bins);
  std::vector<std::pair<MapMember, MapMember>> fields{
      {&MapBin::solid_fraction, &MapBin::solid_fraction_se},
      {&MapBin::v_r_m_s, &MapBin::v_r_se_m_s},
      {&MapBin::v_theta_m_s, &MapBin::v_theta_se_m_s},
      {&MapBin::v_z_m_s, &MapBin::v_z_se_m_s},
      {&MapBin::angular_velocity_rad_s, &MapBin::angular_velocity_se_rad_s},
      {&MapBin::pressure_pa, &MapBin::pressure_se_pa}};
  for (const auto& c : stress_columns()) fields.push_back(c);
  // Replicas read from files of the first version have no stress tensor (NaN): all or none.
  std::size_t without_stress = 0;
  for (const auto& r : replicas)
    if (!r.empty() && std::isnan(r[0].sigma_rr_pa)) ++without_stress;
  if (without_stress != 0 && without_stress != n)
    throw std::invalid_argument(
        "combine_replica_maps: only some replicas have the stress tensor (fields.csv of two "
        "versions)");
  for (std::size_t i = 0; i < bins; ++i) {
    MapBin& m = out[i];
    const MapBin& first = replicas[0][i];
    m.r_m = first.r_m;
    m.zeta_m = first.zeta_m;
    m.volume_m3 = first.volume_m3;
    for (const auto& r : replicas) {
      const MapBin& q = r[i];
      const double tol = 1e-9 * std::max({std::abs(first.r_m), std::abs(first.zeta_m), 1e-300});
      if (std::abs(q.r_m - first.r_m) > tol || std::abs(q.zeta_m - first.zeta_m) > tol ||
          std::abs(q.volume_m3 - first.volume_m3) > 1e-9 * first.volume_m3)
        throw std::invalid_argument("combine_replica_maps: bin " + std::to_string(i) +
                                    " differs between the replicas (another geometry or binning)");
    }
    std::vector<double> mass;
    for (const auto& r : replicas) mass.push_back(r[i].mass_kg);
    double mm = 0;
    for (double v : mass) mm += v;
    m.mass_kg = mm / static_cast<double>(n);
    for (const auto& [value, se] : fields) {
      std::vector<double> v;
      for (const auto& r : replicas) v.push_back(r[i].*value);
      double mean = 0;
      for (double x : v) mean += x;
      m.*value = mean / static_cast<double>(n);
      m.*se = stderr_of(v);
    }
  }
  return out;
}

std::string fields_csv(const std::vector<MapBin>& map) {
  std::string out = fields_header() + "\n";
  char buf[64];
  const auto cols = map_columns();
  for (const MapBin& m : map)
    for (std::size_t k = 0; k < cols.size(); ++k) {
      const double v = m.*cols[k];
      if (k >= kLegacyColumns && std::isnan(v))
        std::snprintf(buf, sizeof buf, "nan");  // no stress tensor (maps of the first version)
      else
        std::snprintf(buf, sizeof buf, "%.17g", std::isfinite(v) ? v : 0.0);
      out += buf;
      out += k + 1 < cols.size() ? "," : "\n";
    }
  return out;
}

MeasuredFields Measurement::result() const {
  MeasuredFields out;
  out.samples = samples_;
  const double ns = samples_ > 0 ? static_cast<double>(samples_) : 1.0;
  const double rs = g_.shaft_radius_m, rb = g_.barrel_radius_m, p = g_.pitch_m;
  const double h = g_.lead_m();
  const double t = g_.flight_thickness_m;
  const double r_tip = std::max(rs, rb - g_.clearance_m);
  const int nr = o_.radial_bins, nt = o_.azimuthal_bins;
  const double dr = (rb - rs) / nr;
  const double dtheta = 2.0 * kPi / nt;

  // Free (flight-excluded) volume of a bin [r1, r2] x dtheta x p, time-averaged: the flight has
  // axial thickness t up to r_tip, so it occupies t dtheta (r^2 / 2) between radii.
  auto free_volume = [&](double r1, double r2, double dth) {
    const double a = std::min(r1, r_tip), b = std::min(r2, r_tip);
    const double flight = dth * t * 0.5 * (b * b - a * a);
    return std::max(0.0, 0.5 * dth * (r2 * r2 - r1 * r1) * p - std::max(0.0, flight));
  };

  auto bin_fields = [&](const double* f, double vol, double r_c) {
    RadialBin b;
    b.r_m = r_c;
    const double m = f[kMass];
    if (vol > 0) b.solid_fraction = f[kVolume] / (vol * ns);
    if (m > 0) {
      b.v_r_m_s = f[kMvr] / m;
      b.v_theta_m_s = f[kMvt] / m;
      b.v_z_m_s = f[kMvz] / m;
      const double kin_rr = f[kMvr2] - f[kMvr] * f[kMvr] / m;
      const double kin_tt = f[kMvt2] - f[kMvt] * f[kMvt] / m;
      const double kin_zz = f[kMvz2] - f[kMvz] * f[kMvz] / m;
      if (vol > 0) {
        b.pressure_pa = (f[kVirTrace] + kin_rr + kin_tt + kin_zz) / (3.0 * vol * ns);
        b.sigma_theta_theta_pa = (f[kVirTT] + kin_tt) / (vol * ns);
      }
    } else if (vol > 0) {
      b.pressure_pa = f[kVirTrace] / (3.0 * vol * ns);
      b.sigma_theta_theta_pa = f[kVirTT] / (vol * ns);
    }
    return b;
  };

  double total_free = 0, pressure_volume = 0;
  out.profile.resize(nr);
  out.profile_r_theta.resize(static_cast<std::size_t>(nr) * nt);
  for (int ir = 0; ir < nr; ++ir) {
    const double r1 = rs + ir * dr, r2 = rs + (ir + 1) * dr;
    const double rc = 0.5 * (r1 + r2);
    double sum[kFieldCount] = {};
    for (int it = 0; it < nt; ++it) {
      const double* f = &field_[static_cast<std::size_t>(it * nr + ir) * kFieldCount];
      for (int k = 0; k < kFieldCount; ++k) sum[k] += f[k];
      out.profile_r_theta[static_cast<std::size_t>(it * nr + ir)] =
          bin_fields(f, free_volume(r1, r2, dtheta), rc);
    }
    const double vol = free_volume(r1, r2, 2.0 * kPi);
    out.profile[ir] = bin_fields(sum, vol, rc);
    total_free += vol;
    pressure_volume += out.profile[ir].pressure_pa * vol;
  }
  if (total_free > 0) {
    out.solid_fraction = volume_sum_ / (total_free * ns);
    out.mean_pressure_pa = pressure_volume / total_free;
  }
  {
    const double* f = &field_[static_cast<std::size_t>(nr - 1) * kFieldCount];
    double mvt = 0, mvz = 0;
    for (int it = 0; it < nt; ++it) {
      mvt += f[static_cast<std::size_t>(it * nr) * kFieldCount + kMvt];
      mvz += f[static_cast<std::size_t>(it * nr) * kFieldCount + kMvz];
    }
    out.phi_b_deg = (mvt != 0 || mvz != 0) ? std::atan2(mvz, mvt) * 180.0 / kPi : 0.0;
  }

  // V_a and its standard error from block means.
  const double scale = o_.speed_rad_s > 0 ? 1.0 / (o_.speed_rad_s * rb) : 0.0;
  {
    double va_sum = 0, n_sum = 0;
    std::vector<double> block_means;
    for (int b = 0; b < o_.blocks; ++b) {
      const double* bl = &block_[static_cast<std::size_t>(b) * kBlockCount];
      if (bl[kBlockSamples] > 0) block_means.push_back(bl[kBlockVa] / bl[kBlockSamples] * scale);
      va_sum += bl[kBlockVa];
      n_sum += bl[kBlockSamples];
    }
    if (n_sum > 0) out.axial_velocity_m_s = va_sum / n_sum;
    out.scaled_axial_velocity = out.axial_velocity_m_s * scale;
    out.scaled_axial_velocity_stderr = stderr_of(block_means);
    out.scaled_axial_velocity_blocks = block_means;
  }

  // Throughput: the time mean of sum m v_z / p, standard error from the block means.
  {
    double sum = 0, n_sum = 0;
    std::vector<double> per_block;
    for (int b = 0; b < o_.blocks; ++b) {
      const double* bl = &block_[static_cast<std::size_t>(b) * kBlockCount];
      if (bl[kBlockSamples] > 0) per_block.push_back(bl[kBlockMomentum] / (bl[kBlockSamples] * p));
      sum += bl[kBlockMomentum];
      n_sum += bl[kBlockSamples];
    }
    if (n_sum > 0) out.mass_flow_kg_s = sum / (n_sum * p);
    out.mass_flow_se_kg_s = stderr_of(per_block);
  }
  map_result(out);

  // Block sample counts, for the per-bin pressure standard errors.
  std::vector<double> block_samples(static_cast<std::size_t>(o_.blocks));
  for (int b = 0; b < o_.blocks; ++b)
    block_samples[b] = block_[static_cast<std::size_t>(b) * kBlockCount + kBlockSamples];

  for (Surface s : kSurfaces) {
    const int k = static_cast<int>(s);
    WallProfile& wp = out.walls[k];
    wp.surface = s;
    wp.lo_m = wall_lo_[k];
    wp.hi_m = wall_hi_[k];
    const int n = wall_offset_[k + 1] - wall_offset_[k];
    const double width = (wp.hi_m - wp.lo_m) / n;
    const bool axial = s == Surface::barrel || s == Surface::shaft;
    double normal_total = 0, shear_total = 0, area_total = 0;
    double magnitude_total = 0, axial_total = 0, axial_along_total = 0;
    wp.bins.resize(n);
    for (int i = 0; i < n; ++i) {
      const double c1 = wp.lo_m + i * width, c2 = wp.lo_m + (i + 1) * width;
      const double area = axial
                              ? 2.0 * kPi * (s == Surface::barrel ? rb : rs) * width
                              : 2.0 * kPi * (helix_arc_integral(c2, h) - helix_arc_integral(c1, h));
      const double* w = &wall_[static_cast<std::size_t>(wall_offset_[k] + i) * kWallCount];
      WallBin& b = wp.bins[i];
      b.coordinate_m = 0.5 * (c1 + c2);
      b.samples = static_cast<long long>(w[kContacts]);
      if (area > 0) {
        b.pressure_pa = w[kNormal] / (area * ns);
        b.shear_pa = w[kShear] / (area * ns);
        std::vector<double> per_block;
        for (int bl = 0; bl < o_.blocks; ++bl) {
          if (block_samples[bl] > 0)
            per_block.push_back(
                wall_block_[static_cast<std::size_t>(wall_offset_[k] + i) * o_.blocks + bl] /
                (area * block_samples[bl]));
        }
        b.pressure_stderr_pa = stderr_of(per_block);
      }
      normal_total += w[kNormal];
      shear_total += w[kShear];
      magnitude_total += w[kShearMagnitude];
      axial_total += w[kAxial];
      axial_along_total += w[kAxialAlong];
      area_total += area;
    }
    if (area_total > 0) {
      wp.mean_pressure_pa = normal_total / (area_total * ns);
      wp.mean_shear_pa = shear_total / (area_total * ns);
    }
    wp.mobilised_friction = normal_total > 0 ? shear_total / normal_total : 0.0;
    if (normal_total > 0) {
      wp.friction_magnitude = magnitude_total / normal_total;
      wp.friction_axial = axial_total / normal_total;
      wp.friction_axial_along_motion = axial_along_total / normal_total;
    }
  }

  // Moments of the piecewise-constant profiles (docs/physics.md "Pressure moments").
  PressureMoments m;
  auto axial_moments = [&](const WallProfile& wp, double& m0, double& m1) {
    const double w = (wp.hi_m - wp.lo_m) / static_cast<double>(wp.bins.size());
    for (std::size_t i = 0; i < wp.bins.size(); ++i) {
      const double a = wp.lo_m + static_cast<double>(i) * w, b = a + w;
      m0 += wp.bins[i].pressure_pa * (b - a);
      m1 += wp.bins[i].pressure_pa * 0.5 * (b * b - a * a);
    }
  };
  auto radial_moments = [&](const WallProfile& wp, double& m0, double& m1, double& m2) {
    const double w = (wp.hi_m - wp.lo_m) / static_cast<double>(wp.bins.size());
    for (std::size_t i = 0; i < wp.bins.size(); ++i) {
      const double a = wp.lo_m + static_cast<double>(i) * w, b = a + w;
      m0 += wp.bins[i].pressure_pa * (b - a);
      m1 += wp.bins[i].pressure_pa * 0.5 * (b * b - a * a);
      m2 += wp.bins[i].pressure_pa * (b * b * b - a * a * a) / 3.0;
    }
  };
  axial_moments(out.wall(Surface::barrel), m.pb0, m.pb1);
  axial_moments(out.wall(Surface::shaft), m.ps0, m.ps1);
  radial_moments(out.wall(Surface::leading), m.plw0, m.plw1, m.plw2);
  radial_moments(out.wall(Surface::trailing), m.ptw0, m.ptw1, m.ptw2);
  for (const RadialBin& b : out.profile) m.pbar += b.sigma_theta_theta_pa * dr * p;
  out.mean_barrel_pressure_pa = m.pb0 / p;
  if (out.mean_barrel_pressure_pa > 0) {
    const double q = 1.0 / out.mean_barrel_pressure_pa;
    for (double* v : {&m.pb0, &m.pb1, &m.ps0, &m.ps1, &m.plw0, &m.plw1, &m.plw2, &m.ptw0, &m.ptw1,
                      &m.ptw2, &m.pbar})
      *v *= q;
  }
  out.moments = m;
  return out;
}

}  // namespace screwflow::dem
