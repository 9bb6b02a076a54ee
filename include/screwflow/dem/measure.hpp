#pragma once
// Measurement of a DEM run of one pitch of the conveyor, independent of the code that produced the
// particles (screwflow's own DEM, or LIGGGHTS dumps read by an importer): the Appendix of Gupta and
// Nott, "The post-processing analysis".
//
// Frames and conventions (the same in every producer):
//   - Lab frame, z along the screw axis, periodic with period p = geometry.pitch_m. The barrel is
//   at
//     rest; the screw (shaft and flight) turns at +omega about +e_z.
//   - The screw angle Theta is the rotation of the screw since the reference position. The flight
//     mid-surface is the helicoid z + h (theta - Theta) = 0 (mod p), h = p / (2 pi): at Theta = 0
//     it passes through every point (r, theta = 0, z = 0). With omega > 0 it advances along +z.
//   - For a point, a = (z + h (theta - Theta)) mod p in [0, p) is its axial height above the flight
//     sheet below it; zeta = p - a is the axial depth below the leading flight (0 ... p), as in the
//     model (docs/physics.md). The sheet below (a < p / 2 nearer) is the trailing, pushing
//     flight; the sheet above is the leading flight.
//
// Use: construct, then for every sample call begin_sample(), add_particle() for every particle,
// add_pair_contact() for every particle-particle contact, add_wall_contact() for every
// particle-wall contact, end_sample(); finally result(). Samples must be spread evenly over a whole
// number of screw turns (the Appendix averages over whole turns). Within a sample, what a centre's
// bins and local basis are (a function of its coordinates and the sample's screw angle alone) is
// kept in a memo of the centres met last (a fixed table, by the centre's bits), so that the
// contacts of a particle mostly reuse it: the same values, the same results to the bit. Nothing
// here allocates after construction.

#include <array>
#include <string>
#include <vector>

#include "screwflow/core/geometry.hpp"
#include "screwflow/core/moments.hpp"

namespace screwflow::dem {

enum class Surface { barrel, shaft, leading, trailing };
const char* to_string(Surface s);
inline constexpr std::array<Surface, 4> kSurfaces{Surface::barrel, Surface::shaft, Surface::leading,
                                                  Surface::trailing};

// a = (z + h (theta - Theta)) mod p in [0, p): axial height of point (x, y, z) above the flight
// mid-surface below it, at screw angle Theta.
double height_above_flight_m(const Geometry& g, double screw_angle_rad, double x, double y,
                             double z);

// Which flight a particle centred at (x, y, z) touches when it touches one: the trailing (pushing)
// flight when the sheet below is the nearer one, the leading flight otherwise.
Surface flight_side(const Geometry& g, double screw_angle_rad, double x, double y, double z);

struct MeasureOptions {
  int radial_bins = 10;      // over [r_s, r_b], equal widths (profiles and flight tractions)
  int azimuthal_bins = 1;    // over [0, 2 pi), lab frame (profiles)
  int axial_wall_bins = 16;  // over zeta in [0, p] (barrel and shaft tractions)
  int channel_bins = 16;  // over zeta in [t/2, p - t/2], between the flight faces ((r, zeta) maps)
  int blocks = 8;         // block averages for standard errors (samples split into equal blocks)
  double speed_rad_s = 0.0;  // omega, to scale V_a by omega r_b
};

// One radial bin of the (theta- and z-averaged) fields, time-averaged over the samples.
struct RadialBin {
  double r_m = 0;  // bin centre
  // Particle volume (counted by centre) / bin volume not occupied by the flight (time average: a
  // flight of axial thickness t takes pi t (r2^2 - r1^2) of an annulus r1..r2 <= r_tip per pitch).
  double solid_fraction = 0;
  double v_r_m_s = 0;  // mass-weighted mean velocities, cylindrical components, lab frame
  double v_theta_m_s = 0;
  double v_z_m_s = 0;
  double pressure_pa =
      0;  // tr(sigma) / 3, sigma = (1/V) [sum_c r_c (x) f_c + sum_i m_i v'_i (x) v'_i]
  double sigma_theta_theta_pa = 0;  // the same stress, theta-theta component (compression > 0)
};

// One bin of a wall traction profile, in the frame of the screw.
struct WallBin {
  double coordinate_m = 0;        // bin centre: zeta (barrel, shaft) or r (flights)
  double pressure_pa = 0;         // sum of normal forces on the wall / (bin area * samples)
  double pressure_stderr_pa = 0;  // standard error of the pressure from the block averages
  double shear_pa = 0;            // sum of the shear along the relative motion / (area * samples)
  long long samples = 0;          // contacts counted in the bin over all samples
};

struct WallProfile {
  Surface surface = Surface::barrel;
  double lo_m = 0, hi_m = 0;  // coordinate range: [0, p] or [r_s, r_b]
  std::vector<WallBin> bins;
  double mean_pressure_pa = 0;    // total normal force / (surface area * samples)
  double mean_shear_pa = 0;       // total shear along the relative motion / (area * samples)
  double mobilised_friction = 0;  // mean_shear_pa / mean_pressure_pa (0 without contacts)
  // The friction's direction need not be the particles' motion over the wall (they roll and spin):
  // over the total normal force, the total friction magnitude sum |f_t|, the axial (e_z) component
  // of the friction on the particles, and the axial component of its part against the motion
  // (0 without contacts).
  double friction_magnitude = 0;
  double friction_axial = 0;
  double friction_axial_along_motion = 0;
};

// One bin of the (r, zeta) maps: r over [r_s, r_b] (radial_bins), zeta = p - a the axial depth below
// the leading flight's mid-surface, in the frame of the screw, over the channel between the flight
// faces [t/2, p - t/2] (channel_bins). The maps average over theta and time at fixed (r, zeta), so
// they are the steady, helically symmetric fields of the screw frame. A centre over the flight tip
// (possible only when the clearance exceeds a particle radius) is counted in the end bin nearest to
// it, whose volume includes that part of the tip gap. Every value has the standard error of its
// block means (*_se; 0 with fewer than 2 blocks holding particles).
struct MapBin {
  double r_m = 0, zeta_m = 0;  // bin centre
  double volume_m3 = 0;        // the bin's volume outside the flight (exact in the screw frame)
  double mass_kg = 0;          // time-mean particle mass in the bin (counted by centre)
  double solid_fraction = 0, solid_fraction_se = 0;  // particle volume / volume_m3
  // Mass-weighted mean velocities, cylindrical components in the lab frame (the screw frame's
  // azimuthal velocity is v_theta - omega r), and the mass-weighted mean angular velocity v_theta / r
  // (the azimuthal mass flux of a meridional section, without the bin-width error of v_theta / r_m).
  double v_r_m_s = 0, v_r_se_m_s = 0;
  double v_theta_m_s = 0, v_theta_se_m_s = 0;
  double v_z_m_s = 0, v_z_se_m_s = 0;
  double angular_velocity_rad_s = 0, angular_velocity_se_rad_s = 0;
  // tr(sigma) / 3 with the contact virial split half to each particle's bin and the kinetic part
  // about the bin's own mean velocity (so the volume mean over zeta is the radial profile's pressure
  // less a third of the mean-flow energy density between the zeta bins; see reduce_map_to_profile).
  double pressure_pa = 0, pressure_se_pa = 0;
  // The stress tensor sigma = (1/V) [sum_c sym(l_c (x) f_c) + sum_i m_i v'_i (x) v'_i] (Pa,
  // compression > 0) in the local cylindrical basis (r, theta, z) of each particle's centre: the
  // contact part as the pressure's (a pair contact's branch vector l = x_i - x_j and force on i,
  // half to each particle's bin in that particle's basis; a wall contact's l = x - x_c and force
  // on the particle, to the particle's bin), symmetrised (sym(a (x) b) = (a b^T + b a^T) / 2), and
  // the kinetic part about the bin's mean velocity. tr(sigma) / 3 = pressure_pa. NaN (written as
  // "nan") for maps of the first fields.csv version, which had no tensor.
  double sigma_rr_pa = 0, sigma_rr_se_pa = 0;
  double sigma_tt_pa = 0, sigma_tt_se_pa = 0;  // theta-theta
  double sigma_zz_pa = 0, sigma_zz_se_pa = 0;
  double sigma_rt_pa = 0, sigma_rt_se_pa = 0;
  double sigma_rz_pa = 0, sigma_rz_se_pa = 0;
  double sigma_tz_pa = 0, sigma_tz_se_pa = 0;
};

// Mass balances of the maps in the screw frame, exact for particles whose centres stay between the
// flights (the axial position u' = z + h (theta - Theta) of each is bounded, so the time mean of
// du'/dt = v_z + h (v_theta / r - omega) vanishes; in continuum form, for helically symmetric steady
// fields j(r, u'), continuity (1/r) d(r j_r)/dr + d(h j_theta / r + j_z)/du' = 0 with no flux through
// the flights gives int (h j_theta + r j_z) dr = 0 at every u', whose integral over u' is Q = -F):
//   throughput through a plane z = const:      Q = (1/p) sum_bins m v_z
//   down-channel flux through a meridional half-plane of the screw frame:
//                                              F = (1/(2 pi)) sum_bins m (omega_p - omega),  Q = -F
//   flux across the helicoid zeta = const (towards +zeta), from the slab of bins at zeta:
//                                              X = -(1/dzeta) sum_r m (v_z + h (omega_p - omega)) = 0
// with m the bin's time-mean mass and omega_p its mean angular velocity.
struct MapFluxes {
  double axial_kg_s = 0;                      // Q from the maps
  double channel_kg_s = 0;                    // F from the maps
  std::vector<double> cross_channel_kg_s;     // X per zeta slab
  std::vector<double> cross_channel_se_kg_s;  // standard errors from the block means
  // Q + F from the maps (0 up to the finite run: |Q + F| <= M (p - t) / (p T) for total mass M
  // over a time T, plus the sampling error), with the standard error of its block means.
  double balance_kg_s = 0, balance_se_kg_s = 0;
};

struct MeasuredFields {
  long long samples = 0;
  double axial_velocity_m_s = 0;                     // V_a: mass-weighted mean v_z of all particles
  double scaled_axial_velocity = 0;                  // V_a / (omega r_b)
  double scaled_axial_velocity_stderr = 0;           // standard error from the block averages
  std::vector<double> scaled_axial_velocity_blocks;  // the block means, in time order (drift check)
  double phi_b_deg = 0;         // atan2(v_z, v_theta) of the outermost radial bin, degrees
  double solid_fraction = 0;    // particle volume / free volume of the conveyor (mean of samples)
  double mean_pressure_pa = 0;  // volume average of tr(sigma)/3 over the radial bins
  std::vector<RadialBin> profile;          // radial_bins rows, averaged over theta
  std::vector<RadialBin> profile_r_theta;  // radial_bins * azimuthal_bins rows, r fastest
  std::array<WallProfile, 4> walls;        // in the order of kSurfaces
  // (r, zeta) maps, zeta fastest: map[ir * channel_bins + iz].
  int map_radial_bins = 0, map_channel_bins = 0;
  std::vector<MapBin> map;
  MapFluxes map_fluxes;
  // The measured throughput, mass per time through a plane z = const: the time mean of
  // sum_i m_i v_z,i / p (the same V_a as above, times the particle mass over p), with the standard
  // error of its block means.
  double mass_flow_kg_s = 0, mass_flow_se_kg_s = 0;
  // Moments of the binned wall pressures (piecewise constant per bin), in the model's type,
  // normalised so that the mean barrel pressure Pb0 / p is 1; pbar = int int sigma_theta_theta
  // dr dzeta over the side face, with the same normalisation.
  PressureMoments moments;
  double mean_barrel_pressure_pa = 0;  // the normalisation, Pb0 / p before scaling

  const WallProfile& wall(Surface s) const { return walls[static_cast<int>(s)]; }
};

// The maps averaged over zeta at each radius, as the radial profile's quantities: solid fraction
// (volume mean), velocities (mass mean) and pressure (volume mean plus a third of the mean-flow
// energy density sum_z m |v_z - v_r|^2 / V between the zeta bins, which the profile's coarser bins
// count as velocity fluctuation). Equal to MeasuredFields::profile up to rounding.
std::vector<RadialBin> reduce_map_to_profile(const MeasuredFields& f);

// The maps as the text of fields.csv (one row per bin, zeta fastest; 17 significant digits):
//   r_m,zeta_m,volume_m3,mass_kg,solid_fraction,solid_fraction_se,v_r_m_s,v_r_se_m_s,v_theta_m_s,
//   v_theta_se_m_s,v_z_m_s,v_z_se_m_s,angular_velocity_rad_s,angular_velocity_se_rad_s,pressure_pa,
//   pressure_se_pa,sigma_rr_pa,sigma_rr_se_pa,sigma_tt_pa,sigma_tt_se_pa,sigma_zz_pa,
//   sigma_zz_se_pa,sigma_rt_pa,sigma_rt_se_pa,sigma_rz_pa,sigma_rz_se_pa,sigma_tz_pa,sigma_tz_se_pa
std::string fields_csv(const MeasuredFields& f);
std::string fields_csv(const std::vector<MapBin>& map);
// Reads the text of a fields.csv back (also the first version's 16 columns, whose stress tensor
// is then NaN). Throws std::runtime_error naming path, line and problem.
std::vector<MapBin> parse_fields_csv(const std::string& text, const std::string& path);

// Replicas: runs of one case from different random packings (dem.seed = 1, 2, ...; the campaign's
// Snakefile runs them with --config seeds=1,2,... into out/ and out/seed<S>/). Per bin, the mean over
// the n replicas of every value, and as its *_se the standard error of that mean from the replica
// scatter, sd / sqrt(n) (sample variance with n - 1): the replicas are independent, so this error
// includes the packing-to-packing scatter that one run's block errors miss. r_m, zeta_m and
// volume_m3 must agree between the replicas (std::invalid_argument otherwise, or for n < 2), and
// either all or none of them have the stress tensor (none: the combined tensor is NaN).
std::vector<MapBin> combine_replica_maps(const std::vector<std::vector<MapBin>>& replicas);

class Measurement {
 public:
  // Throws std::invalid_argument for a geometry or options that cannot be binned.
  Measurement(const Geometry& g, const MeasureOptions& o);

  const Geometry& geometry() const { return g_; }
  const MeasureOptions& options() const { return o_; }

  // Starts a sample at screw angle Theta (rad); block in [0, options().blocks) is the block this
  // sample belongs to (sample k of n: block = k * blocks / n).
  void begin_sample(double screw_angle_rad, int block);

  // A particle: centre x (m, lab frame; z is wrapped into [0, p)), velocity v (m/s), radius and
  // mass. virial_trace and virial_theta_theta are optional per-particle contact virials sum_c (x_i
  // - x_c).f_c and its theta-theta part (N m, compression > 0), for producers that compute them in
  // their force loop instead of calling add_pair_contact(); virial, when not null, is the same
  // per-particle virial as a symmetric Cartesian tensor (xx, yy, zz, xy, xz, yz; N m, compression
  // > 0) for the maps' stress tensor (without it the tensor has only the contacts added here).
  void add_particle(const double x[3], const double v[3], double radius_m, double mass_kg,
                    double virial_trace = 0.0, double virial_theta_theta = 0.0,
                    const double* virial = nullptr);

  // A particle-particle contact: centres xi and xj (z within p/2 of each other after the periodic
  // image is taken here), and the contact force on i from j (N). Each particle's bin gets half.
  void add_pair_contact(const double xi[3], const double xj[3], const double f_on_i[3]);

  // A particle-wall contact: particle centre x, contact point xc on the wall surface, contact force
  // on the particle f (N), and the relative velocity rel_v: velocity of the particle's centre minus
  // that of the wall at xc (m/s). The normal is (x - xc)/|x - xc|. The particle's bin gets the
  // virial (x - xc).f; the wall bin gets the normal force -f.n and the shear: the tangential force
  // on the wall along the tangential part of rel_v. That is the friction the material mobilises
  // as it moves over the wall, the model's mu, and it counts sticking and rolling contacts (whose
  // contact point is at rest while the material moves) as well as sliding ones.
  void add_wall_contact(Surface s, const double x[3], const double xc[3], const double f[3],
                        const double rel_v[3]);

  void end_sample();

  long long samples() const { return samples_; }
  MeasuredFields result() const;

  // The accumulators as one flat array (for checkpoints); restore() takes what state() gave for the
  // same geometry and options.
  std::vector<double> state() const;
  void restore(const std::vector<double>& s);

 private:
  int radial_bin(double r) const;
  int theta_bin(double x, double y) const;
  int wall_bin(Surface s, double coordinate) const;

  Geometry g_;
  MeasureOptions o_;
  double screw_angle_ = 0;
  int current_block_ = 0;
  bool in_sample_ = false;
  long long samples_ = 0;
  // Per-sample scratch (reset by begin_sample).
  double sample_mass_ = 0, sample_mass_vz_ = 0, sample_volume_ = 0;
  // Accumulators: see measure.cpp for the layout.
  std::vector<double> field_;       // per (r, theta) bin
  std::vector<double> wall_;        // per wall bin (all surfaces)
  std::vector<double> wall_block_;  // per wall bin and block: normal force sums
  std::vector<double> block_;       // per block: sample count, sum of V_a, of sum m v_z
  std::vector<double> map_;         // per block and (r, zeta) bin: see measure.cpp
  int map_bin(double r, double x, double y, double z) const;
  // What the accumulators need of a centre x: r = |(x, y)|, the local basis e_r = (c, s, 0) ((1,
  // 0) on the axis), its (r, theta) bin's first accumulator (field_) and its (r, zeta) bin at this
  // sample's screw angle.
  struct Centre {
    double r, c, s;
    int field, map;
  };
  Centre centre_of(const double x[3]) const;
  // centre_of(x), from the memo when it holds x (by its bits) from this sample, else computed
  // and put in x's slot. A slot holds its centre's bits and the sample it was set in (stamp).
  Centre centre(const double x[3]);
  struct MemoSlot {
    double x[3];
    Centre v;
    unsigned stamp;
  };
  static constexpr int kMemoBits = 13;  // 8192 slots of 64 bytes
  std::vector<MemoSlot> memo_;
  unsigned memo_stamp_ = 1;  // this sample's stamp (never 0, the stamp of a slot never set)
  void map_result(MeasuredFields& out) const;
  double* map_cell(int bin) {
    return &map_[(static_cast<std::size_t>(current_block_) * map_bins_ + bin) * kMapFieldCount];
  }
  int map_bins_ = 0;
  static constexpr int kMapFieldCount = 19;
  double volume_sum_ = 0;                  // sum over samples of particle volume
  std::vector<double> wall_lo_, wall_hi_;  // per surface
  std::vector<int> wall_offset_;           // per surface: first bin index
};

}  // namespace screwflow::dem
