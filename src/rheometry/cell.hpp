#pragma once
// The particles of a rheometry cell: storage, a Verlet list with Lees-Edwards images, the DEM's
// contact law (screwflow/dem/contact.hpp), the barostat on the cell height and a velocity-Verlet step (the
// DEM's: half kick, drift, forces at the half-kicked velocities, half kick).
//
// Two boundary modes. Lees-Edwards (periodic_y): the height Ly is the period in y; the barostat
// scales every y by Ly_new / Ly_old. Walls (!periodic_y): a flat wall at y = 0 (its own contact
// law) and frozen particles (the rough top) that move at (top_velocity, 0, 0); the barostat moves
// the frozen ones by the change of the top height H (their mean y). In walls mode a second,
// optional barostat holds the cell's mean normal stress along x or z (lateral_axis 0 or 2) at
// lateral_stress_pa by an affine scaling of that coordinate of every particle, frozen ones
// included, and of the period (the same overdamped law, its rate capped at lateral_rate_cap).
// Neighbours: all pairs closer
// than R_i + R_j + skin at the last build (O(N^2) build, for cells of up to a few thousand
// particles), rebuilt when 2 max |displacement| + |shift change| + |Ly change| + |Lx change| + |Lz change| + radius
// growth
// reaches the skin; the tangential history of each pair is carried over. After prepare(), step()
// allocates nothing unless the list outgrows its capacity.

#include <vector>

#include "lees_edwards.hpp"
#include "screwflow/dem/contact.hpp"

namespace screwflow::rheometry {

struct CellConfig {
  LeBox box;
  dem::ContactLaw pair, wall;
  double dt_s = 0;
  double skin_m = 0;
  double gravity[3] = {0, 0, 0};  // body acceleration (tests)
  double top_velocity_m_s = 0;    // walls mode: x velocity of the frozen particles
  bool barostat = false;
  double pressure_pa = 0;    // imposed Pi_yy (periodic) or top-wall stress (walls)
  double barostat_gain = 0;  // d ln L / dt = gain (sigma - P), 1 / (Pa s)
  bool flat_wall = false;    // walls mode: the wall at y = 0
  double top_wall_y = 0;     // walls mode, > 0: a frictionless flat wall there (normal -y)
  // Walls mode: sigma_aa of the cell (contact virial with the flat wall's contacts, plus the
  // kinetic part about the mean velocity of layers 2 R_max thick, over Lx Lz h, h =
  // top_contact_height()) held at
  // lateral_stress_pa by d ln L_a / dt = barostat_gain (sigma_aa - lateral_stress_pa), |rate| <=
  // lateral_rate_cap (1/s). lateral_axis -1: off (the period stays as it is).
  int lateral_axis = -1;
  double lateral_stress_pa = 0;
  double lateral_rate_cap = 0;
};

class Cell {
 public:
  explicit Cell(const CellConfig& c) : cfg_(c), box_(c.box) {}

  int add_particle(double x, double y, double z, double radius, double mass);
  void set_velocity(int i, const double v[3], const double w[3]);
  void freeze(int i);  // walls mode: part of the rough top
  void set_radius_scale(double s) { scale_ = s; }
  void set_pair_friction(double mu) { cfg_.pair.mu = mu; }
  void set_shear_rate(double g) { box_.shear_rate = g; }
  void set_barostat(bool on) { cfg_.barostat = on; }
  void set_top_velocity(double v) { cfg_.top_velocity_m_s = v; }
  void set_top_wall(double y) { cfg_.top_wall_y = y; }
  void set_wall_friction(double mu) { cfg_.wall.mu = mu; }
  void set_lateral(int axis, double stress_pa, double rate_cap) {
    cfg_.lateral_axis = axis;
    cfg_.lateral_stress_pa = stress_pa;
    cfg_.lateral_rate_cap = rate_cap;
  }

  void prepare();
  void step();

  int size() const { return n_; }
  const LeBox& box() const { return box_; }
  double top_height() const { return top_h_; }
  // Walls mode: the force-weighted mean height of the frozen particles' centres in contact with
  // mobile ones, sum F_y y / sum F_y (the top height H when nothing touches the top). The cell's
  // stresses are over Lx Lz h: then sigma_yy is the top's (and the wall's) normal stress exactly by
  // the virial theorem of the mobile particles.
  double top_contact_height() const { return top_f_[1] > 0 ? top_moment_ / top_f_[1] : top_h_; }
  const double* pos(int i) const { return &pos_[3 * i]; }
  const double* vel(int i) const { return &vel_[3 * i]; }
  const double* omega(int i) const { return &omg_[3 * i]; }
  double radius(int i) const { return rad_[i] * scale_; }
  double mass(int i) const { return mass_[i]; }
  bool frozen(int i) const { return frozen_[i] != 0; }

  // From the last force evaluation: the contact virial sum f_a l_b (N m; xx, yy, zz, xy, xz, yz;
  // walls mode: with the flat wall's contacts, branch l from the contact point to the centre),
  // the force of the particles on the flat wall (N; on the wall), on the frozen top (N), the largest
  // overlap / smaller diameter, the number of wall contacts and the sum of their sliding speeds.
  const double* contact_virial() const { return vir_; }
  const double* wall_force() const { return wall_f_; }
  const double* top_force() const { return top_f_; }
  double max_overlap_ratio() const { return max_ratio_; }
  int wall_contacts() const { return wall_n_; }
  double wall_sliding_speed_sum() const { return wall_slide_; }
  double wall_contact_vx_sum() const { return wall_vx_; }
  // Total x momentum given to particles by crossings of the y boundary (kg m/s).
  double crossing_momentum_x() const { return cross_px_; }
  long long rebuilds() const { return rebuilds_; }
  // Walls mode: the kinetic sum of m (v_a - u_a(layer))^2 (J) along a = 0, 1, 2 at the end of the
  // last step, u_a the mass-weighted mean velocity of the particle's layer (2 R_max thick in y).
  const double* kinetic_sum() const { return kin_; }

  // Contacts of the current list that touch (for slab measurements): calls f(i, j, l[3], f[3]).
  template <class F>
  void for_each_contact(F&& f) const {
    for (int i = 0; i < n_; ++i)
      for (int k = start_[i]; k < start_[i + 1]; ++k) {
        const double* fk = &pair_f_[3 * k];
        if (fk[0] == 0 && fk[1] == 0 && fk[2] == 0) continue;
        f(i, nbr_[k], &pair_l_[3 * k], fk);
      }
  }

 private:
  void build_list();
  bool needs_rebuild() const;
  void compute_forces();
  void apply_barostat();
  void kinetic_about_layers();

  CellConfig cfg_;
  LeBox box_;
  int n_ = 0;
  double scale_ = 1;
  double top_h_ = 0;
  bool prepared_ = false;
  std::vector<double> pos_, vel_, omg_, force_, disp_, rad_, mass_, inv_mass_, inv_inertia_;
  std::vector<char> frozen_;
  std::vector<double> wall_hist_;
  std::vector<int> start_, nbr_, old_start_, old_nbr_;
  std::vector<double> hist_, old_hist_, pair_f_, pair_l_;
  double shift_moved_ = 0, ly_build_ = 0, lx_build_ = 0, lz_build_ = 0, scale_build_ = 1;
  double kin_[3] = {0, 0, 0};
  double layer_h_ = 0;
  std::vector<double> layer_;  // per layer: m, m v_a, m v_a^2 (a = x, y, z)
  double vir_[6] = {0, 0, 0, 0, 0, 0};
  double kin_yy_ = 0;
  double wall_f_[3] = {0, 0, 0}, top_f_[3] = {0, 0, 0}, top_moment_ = 0;
  double max_ratio_ = 0, wall_slide_ = 0, wall_vx_ = 0, cross_px_ = 0;
  int wall_n_ = 0;
  long long rebuilds_ = 0;
};

}  // namespace screwflow::rheometry
