#include "cell.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace screwflow::rheometry {

using dem::cross;

int Cell::add_particle(double x, double y, double z, double radius, double mass) {
  pos_.insert(pos_.end(), {x, y, z});
  vel_.insert(vel_.end(), {0, 0, 0});
  omg_.insert(omg_.end(), {0, 0, 0});
  force_.insert(force_.end(), {0, 0, 0, 0, 0, 0});
  disp_.insert(disp_.end(), {0, 0, 0});
  wall_hist_.insert(wall_hist_.end(), {0, 0, 0});
  rad_.push_back(radius);
  mass_.push_back(mass);
  inv_mass_.push_back(1.0 / mass);
  inv_inertia_.push_back(1.0 / (0.4 * mass * radius * radius));  // solid sphere
  frozen_.push_back(0);
  return n_++;
}

void Cell::set_velocity(int i, const double v[3], const double w[3]) {
  for (int c = 0; c < 3; ++c) {
    vel_[3 * i + c] = v[c];
    omg_[3 * i + c] = w[c];
  }
}

void Cell::freeze(int i) {
  frozen_[i] = 1;
  vel_[3 * i] = cfg_.top_velocity_m_s;
  vel_[3 * i + 1] = vel_[3 * i + 2] = 0;
  omg_[3 * i] = omg_[3 * i + 1] = omg_[3 * i + 2] = 0;
  prepared_ = false;
}

void Cell::prepare() {
  double sum = 0;
  int nf = 0;
  for (int i = 0; i < n_; ++i)
    if (frozen_[i]) sum += pos_[3 * i + 1], ++nf;
  top_h_ = nf ? sum / nf : box_.ly;
  double rmax = 0;
  for (double r : rad_) rmax = std::max(rmax, r);
  layer_h_ = 2.0 * rmax * std::max(scale_, 1.0);
  if (!box_.periodic_y && layer_h_ > 0)  // room for the top to rise by half its height
    layer_.assign(7 * (static_cast<std::size_t>(1.5 * std::max(top_h_, box_.ly) / layer_h_) + 4),
                  0.0);
  build_list();
  compute_forces();
  prepared_ = true;
}

void Cell::build_list() {
  std::swap(start_, old_start_);
  std::swap(nbr_, old_nbr_);
  std::swap(hist_, old_hist_);
  start_.assign(static_cast<std::size_t>(n_) + 1, 0);
  nbr_.clear();
  hist_.clear();
  const double skin = cfg_.skin_m;
  const bool carry = old_start_.size() == static_cast<std::size_t>(n_) + 1;
  for (int i = 0; i < n_; ++i) {
    start_[i] = static_cast<int>(nbr_.size());
    const double* xi = &pos_[3 * i];
    const double ri = rad_[i] * scale_;
    int k_old = carry ? old_start_[i] : 0;
    const int k_old_end = carry ? old_start_[i + 1] : 0;
    for (int j = i + 1; j < n_; ++j) {
      if (frozen_[i] && frozen_[j]) continue;
      const double* xj = &pos_[3 * j];
      double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      double dvx;
      nearest_image(box_, d, dvx);
      const double reach = ri + rad_[j] * scale_ + skin;
      if (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] >= reach * reach) continue;
      nbr_.push_back(j);
      while (k_old < k_old_end && old_nbr_[k_old] < j) ++k_old;
      if (k_old < k_old_end && old_nbr_[k_old] == j) {
        const double* h = &old_hist_[3 * k_old];
        hist_.insert(hist_.end(), {h[0], h[1], h[2]});
      } else {
        hist_.insert(hist_.end(), {0.0, 0.0, 0.0});
      }
    }
  }
  start_[n_] = static_cast<int>(nbr_.size());
  pair_f_.resize(3 * nbr_.size());
  pair_l_.resize(3 * nbr_.size());
  if (nbr_.capacity() < nbr_.size() * 3 / 2) {  // room to grow without allocating in the loop
    nbr_.reserve(nbr_.size() * 2);
    hist_.reserve(hist_.size() * 2);
    pair_f_.reserve(pair_f_.size() * 2);
    pair_l_.reserve(pair_l_.size() * 2);
  }
  std::fill(disp_.begin(), disp_.end(), 0.0);
  shift_moved_ = 0;
  ly_build_ = box_.ly;
  lx_build_ = box_.lx;
  lz_build_ = box_.lz;
  scale_build_ = scale_;
  ++rebuilds_;
}

bool Cell::needs_rebuild() const {
  double m2 = 0;
  for (int i = 0; i < n_; ++i) {
    const double* u = &disp_[3 * i];
    m2 = std::max(m2, u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
  }
  double rmax = 0;
  for (double r : rad_) rmax = std::max(rmax, r);
  const double moved = 2.0 * std::sqrt(m2) + std::fabs(shift_moved_) +
                       std::fabs(box_.ly - ly_build_) + std::fabs(box_.lx - lx_build_) +
                       std::fabs(box_.lz - lz_build_) +
                       2.0 * std::max(0.0, scale_ - scale_build_) * rmax;
  return moved >= cfg_.skin_m;
}

void Cell::compute_forces() {
  std::fill(force_.begin(), force_.end(), 0.0);
  for (double& v : vir_) v = 0;
  for (int c = 0; c < 3; ++c) wall_f_[c] = top_f_[c] = 0;
  top_moment_ = 0;
  double mr = 0;
  const double dt = cfg_.dt_s;
  const dem::ContactLaw law = cfg_.pair;
  for (int i = 0; i < n_; ++i) {
    const double* xi = &pos_[3 * i];
    const double* vi = &vel_[3 * i];
    const double* wi = &omg_[3 * i];
    const double ri = rad_[i] * scale_;
    double* Fi = &force_[6 * i];
    for (int k = start_[i], ke = start_[i + 1]; k < ke; ++k) {
      const int j = nbr_[k];
      const double* xj = &pos_[3 * j];
      double d[3] = {xi[0] - xj[0], xi[1] - xj[1], xi[2] - xj[2]};
      double dvx;
      nearest_image(box_, d, dvx);
      const double rj = rad_[j] * scale_;
      const double rsum = ri + rj;
      const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double* h = &hist_[3 * k];
      double* fk = &pair_f_[3 * k];
      if (r2 >= rsum * rsum) {
        h[0] = h[1] = h[2] = 0;
        fk[0] = fk[1] = fk[2] = 0;
        continue;
      }
      const double r = std::sqrt(r2);
      const double n[3] = {d[0] / r, d[1] / r, d[2] / r};
      const double delta = rsum - r;
      const double* vj = &vel_[3 * j];
      const double* wj = &omg_[3 * j];
      const double ws[3] = {ri * wi[0] + rj * wj[0], ri * wi[1] + rj * wj[1],
                            ri * wi[2] + rj * wj[2]};
      double wxn[3];
      cross(ws, n, wxn);
      // v_i - (v_j of the image of j): the image in the row above moves at + gamma_dot Ly.
      const double v[3] = {vi[0] - vj[0] + dvx - wxn[0], vi[1] - vj[1] - wxn[1],
                           vi[2] - vj[2] - wxn[2]};
      double f[3];
      dem::contact_force(law, delta, n, v, dt, h, f);
      double nxf[3];
      cross(n, f, nxf);
      double* Fj = &force_[6 * j];
      for (int c = 0; c < 3; ++c) {
        Fi[c] += f[c];
        Fj[c] -= f[c];
        Fi[3 + c] -= ri * nxf[c];
        Fj[3 + c] -= rj * nxf[c];
        fk[c] = f[c];
        pair_l_[3 * k + c] = d[c];
      }
      vir_[0] += f[0] * d[0];
      vir_[1] += f[1] * d[1];
      vir_[2] += f[2] * d[2];
      vir_[3] += f[0] * d[1];
      vir_[4] += f[0] * d[2];
      vir_[5] += f[1] * d[2];
      if (frozen_[j] && !frozen_[i]) {
        for (int c = 0; c < 3; ++c) top_f_[c] -= f[c];
        top_moment_ -= f[1] * xj[1];
      }
      if (frozen_[i] && !frozen_[j]) {
        for (int c = 0; c < 3; ++c) top_f_[c] += f[c];
        top_moment_ += f[1] * xi[1];
      }
      mr = std::max(mr, delta / (2.0 * std::min(ri, rj)));
    }
  }
  wall_n_ = 0;
  wall_slide_ = wall_vx_ = 0;
  for (int i = 0; i < n_; ++i) {
    if (frozen_[i]) continue;
    double* F = &force_[6 * i];
    for (int c = 0; c < 3; ++c) F[c] += mass_[i] * cfg_.gravity[c];
    if (box_.periodic_y) continue;
    const double R = rad_[i] * scale_;
    const double y = pos_[3 * i + 1];
    if (cfg_.top_wall_y > 0 && cfg_.top_wall_y - y < R) {
      const double delta = R - (cfg_.top_wall_y - y);
      const double fn = cfg_.pair.kn * delta + cfg_.pair.gn * vel_[3 * i + 1];  // frictionless
      F[1] -= fn;
      mr = std::max(mr, delta / (2.0 * R));
    }
    if (!cfg_.flat_wall) continue;
    double* h = &wall_hist_[3 * i];
    if (y >= R) {
      h[0] = h[1] = h[2] = 0;
      continue;
    }
    const double n[3] = {0, 1, 0};
    const double* v = &vel_[3 * i];
    double wxn[3];
    cross(&omg_[3 * i], n, wxn);
    const double vr[3] = {v[0] - R * wxn[0], v[1] - R * wxn[1], v[2] - R * wxn[2]};
    double f[3];
    dem::contact_force(cfg_.wall, R - y, n, vr, dt, h, f);
    double nxf[3];
    cross(n, f, nxf);
    for (int c = 0; c < 3; ++c) {
      F[c] += f[c];
      F[3 + c] -= R * nxf[c];
      wall_f_[c] -= f[c];
    }
    // The wall contact's branch runs from the contact point (x, 0, z) to the centre: l = (0, y, 0).
    vir_[1] += f[1] * y;
    vir_[3] += f[0] * y;
    ++wall_n_;
    wall_slide_ += std::sqrt(vr[0] * vr[0] + vr[2] * vr[2]);
    wall_vx_ += v[0];
    mr = std::max(mr, (R - y) / (2.0 * R));
  }
  max_ratio_ = mr;
}

void Cell::apply_barostat() {
  if (!cfg_.barostat) return;
  const double dt = cfg_.dt_s;
  if (box_.periodic_y) {
    const double vol = box_.lx * box_.ly * box_.lz;
    const double pyy = (vir_[1] + kin_yy_) / vol;
    const double s = std::exp(cfg_.barostat_gain * (pyy - cfg_.pressure_pa) * dt);
    for (int i = 0; i < n_; ++i) {
      const double y = pos_[3 * i + 1];
      pos_[3 * i + 1] = y * s;
      disp_[3 * i + 1] += y * (s - 1.0);
    }
    box_.ly *= s;
  } else {
    const double sigma = top_f_[1] / (box_.lx * box_.lz);
    const double s = std::exp(cfg_.barostat_gain * (sigma - cfg_.pressure_pa) * dt);
    const double dh = top_h_ * (s - 1.0);
    top_h_ += dh;
    for (int i = 0; i < n_; ++i)
      if (frozen_[i]) {
        pos_[3 * i + 1] += dh;
        disp_[3 * i + 1] += dh;
      }
    const int a = cfg_.lateral_axis;
    if (a == 0 || a == 2) {
      // sigma_aa = (sum f_a l_a + sum m v'_a^2) / (Lx Lz h), compression positive.
      const double vol = box_.lx * box_.lz * top_contact_height();
      const double sig = (vir_[a] + kin_[a]) / vol;
      const double cap = cfg_.lateral_rate_cap;
      const double rate =
          std::max(-cap, std::min(cap, cfg_.barostat_gain * (sig - cfg_.lateral_stress_pa)));
      const double sa = std::exp(rate * dt);
      for (int i = 0; i < n_; ++i) {
        const double x = pos_[3 * i + a];
        pos_[3 * i + a] = x * sa;
        disp_[3 * i + a] += x * (sa - 1.0);
      }
      (a == 0 ? box_.lx : box_.lz) *= sa;
    }
  }
}

void Cell::kinetic_about_layers() {
  // sum m (v - u_layer)^2 = sum m v^2 - (sum m v)^2 / sum m, layer by layer.
  std::fill(layer_.begin(), layer_.end(), 0.0);
  const int nl = static_cast<int>(layer_.size() / 7);
  kin_[0] = kin_[1] = kin_[2] = 0;
  if (nl == 0) return;
  for (int i = 0; i < n_; ++i) {
    if (frozen_[i]) continue;
    const int l = std::max(0, std::min(nl - 1, static_cast<int>(pos_[3 * i + 1] / layer_h_)));
    double* q = &layer_[7 * l];
    const double m = mass_[i];
    const double* v = &vel_[3 * i];
    q[0] += m;
    for (int c = 0; c < 3; ++c) {
      q[1 + c] += m * v[c];
      q[4 + c] += m * v[c] * v[c];
    }
  }
  for (int l = 0; l < nl; ++l) {
    const double* q = &layer_[7 * l];
    if (q[0] <= 0) continue;
    for (int c = 0; c < 3; ++c) kin_[c] += q[4 + c] - q[1 + c] * q[1 + c] / q[0];
  }
}

void Cell::step() {
  if (!prepared_) throw std::logic_error("rheometry::Cell::step before prepare()");
  const double dt = cfg_.dt_s, half = 0.5 * dt;
  for (int i = 0; i < n_; ++i) {
    double* x = &pos_[3 * i];
    double* v = &vel_[3 * i];
    double* u = &disp_[3 * i];
    if (frozen_[i]) {
      v[0] = cfg_.top_velocity_m_s;
      x[0] += v[0] * dt;
      u[0] += v[0] * dt;
      x[0] = wrap_into(x[0], box_.lx);
      continue;
    }
    double* w = &omg_[3 * i];
    const double* f = &force_[6 * i];
    for (int c = 0; c < 3; ++c) {
      v[c] += half * f[c] * inv_mass_[i];
      w[c] += half * f[3 + c] * inv_inertia_[i];
      x[c] += v[c] * dt;
      u[c] += v[c] * dt;
    }
    cross_px_ += mass_[i] * wrap_particle(box_, x, v);
  }
  if (box_.periodic_y) {
    const double ds = box_.shear_rate * box_.ly * dt;
    shift_moved_ += ds;
    box_.shift = wrap_into(box_.shift + ds, box_.lx);
  }
  apply_barostat();
  if (needs_rebuild()) build_list();
  compute_forces();
  kin_yy_ = 0;
  for (int i = 0; i < n_; ++i) {
    if (frozen_[i]) continue;
    double* v = &vel_[3 * i];
    double* w = &omg_[3 * i];
    const double* f = &force_[6 * i];
    for (int c = 0; c < 3; ++c) {
      v[c] += half * f[c] * inv_mass_[i];
      w[c] += half * f[3 + c] * inv_inertia_[i];
    }
    kin_yy_ += mass_[i] * v[1] * v[1];
  }
  if (!box_.periodic_y) kinetic_about_layers();
}

}  // namespace screwflow::rheometry
