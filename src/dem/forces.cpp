// The per-step force phases of System (see system.hpp): kick and drift, the pair forces over the
// neighbour list, and the closing phase (thread buffers summed, walls, gravity, second half kick).

#include "system.hpp"

#include "pair_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

namespace screwflow::dem {

namespace {

// The largest float not above v (v itself when representable; infinity stays infinity).
inline float float_below(double v) {
  float f = static_cast<float>(v);
  if (static_cast<double>(f) > v) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// The part's wall margins moved to its new slot range [i0, i1): those of slots in both ranges kept,
// the others zero (no margin). Grows the array (an eighth above) only beyond its capacity.
void move_wall_margins(PairBatch& pb, int i0, int i1) {
  std::vector<WallMargin>& v = pb.wall;
  const int a0 = pb.wall_first < 0 ? i0 : pb.wall_first;
  const int a1 = pb.wall_first < 0 ? i0 : a0 + static_cast<int>(v.size());
  const auto n = static_cast<std::size_t>(i1 - i0);
  if (n > v.capacity()) v.reserve(n + n / 8);
  v.resize(std::max(v.size(), n));
  const int k0 = std::max(a0, i0), k1 = std::min(a1, i1);
  if (k0 < k1)
    std::memmove(v.data() + (k0 - i0), v.data() + (k0 - a0),
                 static_cast<std::size_t>(k1 - k0) * sizeof(WallMargin));
  else
    std::fill(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n), WallMargin{});
  if (k0 < k1) {
    std::fill(v.begin(), v.begin() + (k0 - i0), WallMargin{});
    std::fill(v.begin() + (k1 - i0), v.begin() + static_cast<std::ptrdiff_t>(n), WallMargin{});
  }
  v.resize(n);
  pb.wall_first = i0;
}

// push_back with growth by a quarter (not doubling): the record lists are long and kept.
template <class T>
inline void push(std::vector<T>& v, const T& x) {
  if (v.size() == v.capacity()) v.reserve(v.size() + v.size() / 4 + 64);
  v.push_back(x);
}

}  // namespace

// Kick and drift (velocity Verlet's first half) of part's slots, and the largest squared
// displacement since the list was built; the force array (part 0's buffer) is zeroed for these
// slots once read (other parts write it only in the next phase). Without kick: the zeroing only.
void System::kick_drift_part(int part, bool kick_drift) {
  const int i0 = range_[part], i1 = range_[part + 1];
  if (kick_drift) {
    const double dt = cfg_.dt_s, half = 0.5 * dt;
    const double p = cfg_.walls.pitch_m, halfp = 0.5 * p;
    double max2 = 0;
    for (int i = i0; i < i1; ++i) {
      const std::size_t i3 = 3 * static_cast<std::size_t>(i);
      const double im = inv_mass(i), ii = inv_inertia(i);
      double* v = &vel_[i3];
      double* w = &omg_[i3];
      double* x = &pos_[i3];
      double* f = &force_[2 * i3];
      for (int c = 0; c < 3; ++c) {
        v[c] += half * f[c] * im;
        w[c] += half * f[3 + c] * ii;
        x[c] += v[c] * dt;
      }
      for (int c = 0; c < 6; ++c) f[c] = 0.0;
      if (x[2] >= p) x[2] -= p;
      if (x[2] < 0) x[2] += p;
      if (x[2] >= p) x[2] = 0.0;  // -tiny + p rounding to p
      const float* b = &build_pos_[i3];
      const double dx = x[0] - b[0], dy = x[1] - b[1];
      double dz = x[2] - b[2];
      if (dz > halfp) dz -= p;
      if (dz < -halfp) dz += p;
      max2 = std::max(max2, dx * dx + dy * dy + dz * dz);
    }
    thread_disp_[part] = max2;
  } else {
    std::fill(force_.begin() + 6 * static_cast<std::ptrdiff_t>(i0),
              force_.begin() + 6 * static_cast<std::ptrdiff_t>(i1), 0.0);
  }
}

void System::pair_forces(int tid, bool record) {
  const bool friction = cfg_.pair.mu > 0 && cfg_.pair.kt > 0;
  if (record)
    friction ? pair_forces_impl<true, true>(tid) : pair_forces_impl<true, false>(tid);
  else
    friction ? pair_forces_impl<false, true>(tid) : pair_forces_impl<false, false>(tid);
}

// The pair forces of this thread's slots in three passes over batches of touching pairs: (1) the
// list entries of consecutive slots are tested (an entry out of contact has its history zeroed)
// and the touching ones copied into the batch with their separation, radii, velocity difference
// and history; (2) the contact law over the batch, with no branch (vectorised); (3) the forces and
// torques added in the order of the list entries, the histories written back. The operations and
// their order are those of one loop over the entries, so the results are the same to the bit.
template <bool Record, bool Friction>
void System::pair_forces_impl(int tid) {
  const double p = cfg_.walls.pitch_m, halfp = 0.5 * p;
  const ContactLaw law = cfg_.pair;
  const double dt = cfg_.dt_s;
  const double s = scale_;
  const int i0 = range_[tid], i1 = range_[tid + 1];
  // Thread t > 0 writes slot j at out[6 j - off] (its buffer starts at slot range_[t]).
  double* __restrict out = tid == 0 ? force_.data() : thread_buf_[tid].data();
  const std::size_t off = tid == 0 ? 0 : 6 * static_cast<std::size_t>(i0);
  const double* __restrict pos = pos_.data();
  const double* __restrict vel = vel_.data();
  const double* __restrict omg = omg_.data();
  const double* __restrict rad = base_radius_.data();
  const int* __restrict nbr = nbr_.data();
  const int* __restrict start = start_.data();
  double* __restrict shear = shear_.data();
  PairBatch& b = batch_[tid];
  // Thread 0 records into the result directly, the others into their own lists (appended after).
  std::vector<PairRecord>* rec =
      Record ? (tid == 0 ? &pair_rec_ : &thread_pair_rec_[tid]) : nullptr;
  if (Record) rec->clear();
  double mr = 0;
  // Pass 3's running sum for slot cur (its own forces, added to its output when the next slot
  // starts).
  int cur = -1;
  double fi[6] = {0, 0, 0, 0, 0, 0};
  auto finish_slot = [&]() {
    if (cur < 0) return;
    double* o = &out[6 * static_cast<std::size_t>(cur) - off];
    for (int c = 0; c < 6; ++c) o[c] += fi[c];
    for (int c = 0; c < 6; ++c) fi[c] = 0;
  };
  auto flush = [&](int m) {
    // Pass 2: the touching pairs' velocities gathered, then the contact law.
    pair_gather(b, m, vel, omg, rad, s);
    mr = std::max(mr, pair_kernel<Friction>(b, m, law, dt));
    // Pass 3: sums in entry order, histories back.
    for (int q = 0; q < m; ++q) {
      const int i = b.i[q], j = b.j[q];
      double* h = &shear[3 * static_cast<std::size_t>(b.k[q])];
      h[0] = b.h0[q];
      h[1] = b.h1[q];
      h[2] = b.h2[q];
      if (i != cur) {
        finish_slot();
        cur = i;
      }
      const double f[3] = {b.f0[q], b.f1[q], b.f2[q]};
      const double nxf[3] = {b.t0[q], b.t1[q], b.t2[q]};
      const double ri = b.ri[q], rj = b.rj[q];
      fi[0] += f[0];
      fi[1] += f[1];
      fi[2] += f[2];
      fi[3] -= ri * nxf[0];
      fi[4] -= ri * nxf[1];
      fi[5] -= ri * nxf[2];
      double* fj = &out[6 * static_cast<std::size_t>(j) - off];
      fj[0] -= f[0];
      fj[1] -= f[1];
      fj[2] -= f[2];
      fj[3] -= rj * nxf[0];
      fj[4] -= rj * nxf[1];
      fj[5] -= rj * nxf[2];
      if (Record) {
        PairRecord pr;
        pr.i = id_[i];
        pr.j = id_[j];
        pr.f[0] = f[0];
        pr.f[1] = f[1];
        pr.f[2] = f[2];
        push(*rec, pr);
      }
    }
  };
  // Pass 1: the separation of every entry; only what the test needs is read, the rest is gathered
  // for the touching ones in pass 2.
  int m = 0;
  for (int i = i0; i < i1; ++i) {
    const std::size_t i3 = 3 * static_cast<std::size_t>(i);
    const double xi = pos[i3], yi = pos[i3 + 1], zi = pos[i3 + 2];
    const double ri = rad[i] * s;
    for (int k = start[i], ke = start[i + 1]; k < ke; ++k) {
      const int j = nbr[k];
      const std::size_t j3 = 3 * static_cast<std::size_t>(j);
      const double* xj = &pos[j3];
      const double dx = xi - xj[0], dy = yi - xj[1];
      double dz = zi - xj[2];
      if (dz > halfp) dz -= p;
      if (dz < -halfp) dz += p;
      const double rj = rad[j] * s;
      const double rsum = ri + rj;
      const double r2 = dx * dx + dy * dy + dz * dz;
      // Every entry is written at m, and m advances only for a touching one (no branch); an
      // entry out of contact keeps a zero history, a touching one gets its own back in pass 3.
      double* h = &shear[3 * static_cast<std::size_t>(k)];
      b.k[m] = k;
      b.i[m] = i;
      b.j[m] = j;
      b.dx[m] = dx;
      b.dy[m] = dy;
      b.dz[m] = dz;
      b.h0[m] = h[0];
      b.h1[m] = h[1];
      b.h2[m] = h[2];
      h[0] = h[1] = h[2] = 0.0;
      m += r2 < rsum * rsum ? 1 : 0;
      if (m == PairBatch::kSize) {
        flush(m);
        m = 0;
      }
    }
  }
  flush(m);
  finish_slot();
  thread_max_[tid] = mr;
}

// Sums the thread buffers into the force array (in thread order) for this thread's slots, adds
// walls and gravity, and (kick) the second half kick.
void System::finish_forces(int tid, int T, bool kick, bool record) {
  const int i0 = range_[tid], i1 = range_[tid + 1];
  for (int t = 1; t < T; ++t) {
    const int b0 = std::max(i0, range_[t]);
    if (b0 >= i1) continue;
    double* buf = thread_buf_[t].data();
    const std::size_t off = 6 * static_cast<std::size_t>(range_[t]);
    for (std::size_t q = 6 * static_cast<std::size_t>(b0); q < 6 * static_cast<std::size_t>(i1);
         ++q) {
      force_[q] += buf[q - off];
      buf[q - off] = 0.0;
    }
  }
  const WallGeometry& w = cfg_.walls;
  const double dt = cfg_.dt_s, half = 0.5 * dt;
  const double p = w.pitch_m, halfp = 0.5 * p;
  const double omega = rotating_ ? cfg_.omega_rad_s : 0.0;
  const double theta = screw_angle_rad();
  const double s = scale_;
  double mr = 0;
  long long escaped = 0;
  std::vector<WallRecord>* recs =
      record ? (tid == 0 ? &wall_rec_ : &thread_wall_rec_[tid]) : nullptr;
  if (recs) recs->clear();
  // The wall margins (WallMargin): a slot is tested against the walls only when its margin does
  // not exclude every contact. A cylinder gap is 1-Lipschitz in the centre; the flight's lower
  // bound (flight_distance_bound) too, and it moves by at most h |omega| dt a rotation step. So no
  // wall is within R of a centre x when |x - x_ref| + R + eps < cyl and |x - x_ref| + R + eps + h
  // |omega dt| n < flight, n the rotation steps since the margins were set; eps (1e-9 of the box)
  // covers the rounding of these sums and squares. The skipped tests would have found no contact,
  // so the results are the same to the bit.
  PairBatch& pb = batch_[tid];
  if (pb.wall_first != i0 || pb.wall.size() != static_cast<std::size_t>(i1 - i0))
    move_wall_margins(pb, i0, i1);
  const double eps = 1e-9 * std::max(w.barrel_radius_m, p);
  const double flight_speed = w.lead_m * std::fabs(cfg_.omega_rad_s * dt);  // m per rotation step
  const auto now = static_cast<std::uint32_t>(rotation_steps_);
  constexpr float kFar = std::numeric_limits<float>::infinity();
  for (int i = i0; i < i1; ++i) {
    const std::size_t i3 = 3 * static_cast<std::size_t>(i);
    const double* x = &pos_[i3];
    double* v = &vel_[i3];
    double* om = &omg_[i3];
    const double R = base_radius_[i] * s;
    double* F = &force_[2 * i3];
    const double m = mass_[i];
    F[0] += m * gravity_[0];
    F[1] += m * gravity_[1];
    F[2] += m * gravity_[2];
    double* hc = &wall_shear_[2 * i3];
    double* hf = &wall_shear_[2 * i3 + 3];
    WallMargin& g = pb.wall[static_cast<std::size_t>(i - i0)];
    {
      const double ex = x[0] - g.x, ey = x[1] - g.y;
      double ez = x[2] - g.z;
      if (ez > halfp) ez -= p;
      if (ez < -halfp) ez += p;
      const std::uint32_t du = now - g.stamp;  // modulo 2^32
      const double n = static_cast<double>(du <= 0x7fffffffu ? du : 0u - du);
      // |x - x_ref| < min(cyl, flight - h |omega dt| n) - R - eps, squared (no square root).
      const double room =
          std::min(static_cast<double>(g.cyl), g.flight - flight_speed * n) - (R + eps);
      if (cfg_.wall_margins && room > 0 && ex * ex + ey * ey + ez * ez < room * room) {
        hc[0] = hc[1] = hc[2] = 0.0;
        hf[0] = hf[1] = hf[2] = 0.0;
        if (kick) {
          const double im = inv_mass(i), ii = inv_inertia(i);
          for (int c = 0; c < 3; ++c) {
            v[c] += half * F[c] * im;
            om[c] += half * F[3 + c] * ii;
          }
        }
        continue;
      }
    }
    const double r = std::sqrt(x[0] * x[0] + x[1] * x[1]);
    // One contact with a surface: normal, foot, wall velocity, law, history slot.
    auto touch = [&](const WallPoint& q, const ContactLaw& law, double wall_omega, double* hist,
                     int surface) {
      const double delta = R - q.gap;
      if (q.gap < 0) ++escaped;
      double wxn[3];
      cross(om, q.n, wxn);
      // Wall velocity at the foot: omega e_z x c.
      const double vw[3] = {-wall_omega * q.c[1], wall_omega * q.c[0], 0.0};
      const double vr[3] = {v[0] - R * wxn[0] - vw[0], v[1] - R * wxn[1] - vw[1],
                            v[2] - R * wxn[2] - vw[2]};
      double f[3];
      contact_force(law, delta, q.n, vr, dt, hist, f);
      double nxf[3];
      cross(q.n, f, nxf);
      F[0] += f[0];
      F[1] += f[1];
      F[2] += f[2];
      F[3] -= R * nxf[0];
      F[4] -= R * nxf[1];
      F[5] -= R * nxf[2];
      mr = std::max(mr, delta / (2.0 * R));
      if (recs) {
        WallRecord out;
        out.particle = id_[i];
        out.surface = surface;
        for (int c = 0; c < 3; ++c) {
          out.c[c] = q.c[c];
          out.f[c] = f[c];
          out.rel_v[c] = v[c] - vw[c];
        }
        push(*recs, out);
      }
    };
    bool cyl = false;
    if (cfg_.barrel && w.barrel_radius_m - r < R) {
      touch(barrel_point(w, x[0], x[1], x[2]), cfg_.barrel_law, 0.0, hc,
            static_cast<int>(Surface::barrel));
      cyl = true;
    } else if (cfg_.shaft && r - w.shaft_radius_m < R) {
      touch(shaft_point(w, x[0], x[1], x[2]), cfg_.shaft_law, omega, hc,
            static_cast<int>(Surface::shaft));
      cyl = true;
    }
    if (!cyl) hc[0] = hc[1] = hc[2] = 0.0;
    bool fl = false;
    double flight_lb = kFar;
    if (cfg_.flight) {
      flight_lb = 0;
      if (r > 0) {
        const double aa = flight_offset_approx(w, theta, x[0], x[1], x[2]);
        // No margin inside the shaft radius (a centre there is inside the shaft; kept conservative).
        if (r >= w.shaft_radius_m)
          flight_lb = flight_distance_bound(
              w, std::fabs(aa) - w.half_thickness_m - w.lead_m * kFastAtan2Error, r);
        if (flight_may_touch_approx_at(w, aa, r, R + w.half_thickness_m)) {
          const double a = flight_offset(w, theta, x[0], x[1], x[2]);
          if (flight_may_touch(w, a, r, R + w.half_thickness_m)) {
            const WallPoint q = flight_point(w, x[0], x[1], x[2], a);
            if (q.gap < R) {
              touch(q, cfg_.flight_law, omega, hf,
                    static_cast<int>(a >= 0 ? Surface::trailing : Surface::leading));
              fl = true;
            }
          }
        }
      }
    }
    if (!fl) hf[0] = hf[1] = hf[2] = 0.0;
    // New margins at this centre (less its distance to the single-precision reference point).
    {
      double cyl_lb = kFar;
      if (cfg_.barrel) cyl_lb = w.barrel_radius_m - r;
      if (cfg_.shaft) cyl_lb = std::min(cyl_lb, r - w.shaft_radius_m);
      g.x = static_cast<float>(x[0]);
      g.y = static_cast<float>(x[1]);
      g.z = static_cast<float>(x[2]);
      const double ex = x[0] - g.x, ey = x[1] - g.y, ez = x[2] - g.z;
      const double off = std::sqrt(ex * ex + ey * ey + ez * ez);
      g.cyl = float_below(cyl_lb - off);
      g.flight = float_below(flight_lb - off);
      g.stamp = now;
    }
    if (kick) {
      const double im = inv_mass(i), ii = inv_inertia(i);
      for (int c = 0; c < 3; ++c) {
        v[c] += half * F[c] * im;
        om[c] += half * F[3 + c] * ii;
      }
    }
  }
  thread_max_[tid] = std::max(thread_max_[tid], mr);
  thread_escaped_[tid] = escaped;
}

}  // namespace screwflow::dem
