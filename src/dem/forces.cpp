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
template <class V, class T>
inline void push(V& v, const T& x) {
  if (v.size() == v.capacity()) v.reserve(v.size() + v.size() / 4 + 64);
  v.push_back(x);
}

// Gravity on a slot: F += m g (N).
inline void add_gravity(double* F, double m, const double* gravity) {
  F[0] += m * gravity[0];
  F[1] += m * gravity[1];
  F[2] += m * gravity[2];
}

// Velocity Verlet's second half kick: v += (dt / 2) F / m, w += (dt / 2) T / I (F: force and
// torque, 6; half = dt / 2).
inline void half_kick(double* v, double* w, const double* F, double im, double ii, double half) {
  for (int c = 0; c < 3; ++c) {
    v[c] += half * F[c] * im;
    w[c] += half * F[3 + c] * ii;
  }
}

// The margin test of this step (wall_margin.hpp): eps is 1e-9 of the box.
MarginTest margin_test(const SystemConfig& cfg, long long rotation_steps) {
  const WallGeometry& w = cfg.walls;
  return {w.pitch_m, 1e-9 * std::max(w.barrel_radius_m, w.pitch_m),
          w.lead_m * std::fabs(cfg.omega_rad_s * cfg.dt_s),
          static_cast<std::uint32_t>(rotation_steps)};
}

// Lower bounds on a centre's distances to the cylinders (barrel, shaft) and to the flight (m;
// infinite for a wall that is absent).
struct WallBounds {
  double cyl, flight;
};

// What the wall phase keeps over a part's slots: the largest delta / (2 R), the contacts whose
// centre is beyond the surface (gap < 0), and (when recording) every contact.
struct WallTally {
  double max_ratio = 0;
  long long escaped = 0;
  std::vector<WallRecord>* records = nullptr;
};

// One slot in the wall phase: centre (m), velocity (m/s), angular velocity (rad/s), radius (m),
// force and torque (N, N m; 6) and the particle's index.
struct WallSlot {
  const double* x;
  const double* v;
  const double* om;
  double R;
  double* F;
  int particle;
};

// The step's walls: the configuration, the screw's angular velocity (rad/s, 0 when not turning)
// and angle (rad).
struct WallPhase {
  const SystemConfig& cfg;
  double omega_rad_s;
  double theta_rad;
};

// The contact of slot s with a surface at q (normal, foot c, gap) turning at wall_omega about
// the axis: the law's force on F, its torque -R n x f, the history hist updated, tallied.
void wall_contact(const WallSlot& s, const WallPoint& q, const ContactLaw& law, double wall_omega,
                  double dt, double* hist, Surface surface, WallTally& t) {
  const double R = s.R;
  const double* v = s.v;
  double* F = s.F;
  const double delta = R - q.gap;
  if (q.gap < 0) ++t.escaped;
  double wxn[3];
  cross(s.om, q.n, wxn);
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
  t.max_ratio = std::max(t.max_ratio, delta / (2.0 * R));
  if (t.records) {
    WallRecord out;
    out.particle = s.particle;
    out.surface = static_cast<int>(surface);
    for (int c = 0; c < 3; ++c) {
      out.c[c] = q.c[c];
      out.f[c] = f[c];
      out.rel_v[c] = v[c] - vw[c];
    }
    push(*t.records, out);
  }
}

// The wall forces on slot s: the barrel or the shaft (history hc), then the flight (history hf)
// unless skip_flight (its margin excludes a contact: no test, no force); a history with no contact
// is zeroed. Returns the lower bounds on the distances at the centre for its new margins (the
// flight's 0 inside the shaft radius: kept conservative there; infinite when skipped, for the
// caller to set).
WallBounds wall_forces(const WallPhase& ph, const WallSlot& s, double* hc, double* hf, WallTally& t,
                       bool skip_flight) {
  const SystemConfig& cfg = ph.cfg;
  const WallGeometry& w = cfg.walls;
  const double* x = s.x;
  const double R = s.R;
  const double dt = cfg.dt_s;
  constexpr double kFar = std::numeric_limits<double>::infinity();
  const double r = std::sqrt(x[0] * x[0] + x[1] * x[1]);
  bool cyl = false;
  if (cfg.barrel && w.barrel_radius_m - r < R) {
    wall_contact(s, barrel_point(w, x[0], x[1], x[2]), cfg.barrel_law, 0.0, dt, hc, Surface::barrel,
                 t);
    cyl = true;
  } else if (cfg.shaft && r - w.shaft_radius_m < R) {
    wall_contact(s, shaft_point(w, x[0], x[1], x[2]), cfg.shaft_law, ph.omega_rad_s, dt, hc,
                 Surface::shaft, t);
    cyl = true;
  }
  if (!cyl) hc[0] = hc[1] = hc[2] = 0.0;
  bool fl = false;
  double flight_lb = kFar;
  if (cfg.flight && !skip_flight) {
    flight_lb = 0;
    if (r > 0) {
      const double aa = flight_offset_approx(w, ph.theta_rad, x[0], x[1], x[2]);
      if (r >= w.shaft_radius_m)
        flight_lb = flight_distance_bound(
            w, std::fabs(aa) - w.half_thickness_m - w.lead_m * kFastAtan2Error, r);
      if (flight_may_touch_approx_at(w, aa, r, R + w.half_thickness_m)) {
        const double a = flight_offset(w, ph.theta_rad, x[0], x[1], x[2]);
        if (flight_may_touch(w, a, r, R + w.half_thickness_m)) {
          const WallPoint q = flight_point(w, x[0], x[1], x[2], a);
          if (q.gap < R) {
            wall_contact(s, q, cfg.flight_law, ph.omega_rad_s, dt, hf,
                         a >= 0 ? Surface::trailing : Surface::leading, t);
            fl = true;
          }
        }
      }
    }
  }
  if (!fl) hf[0] = hf[1] = hf[2] = 0.0;
  double cyl_lb = kFar;
  if (cfg.barrel) cyl_lb = w.barrel_radius_m - r;
  if (cfg.shaft) cyl_lb = std::min(cyl_lb, r - w.shaft_radius_m);
  return {cyl_lb, flight_lb};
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
  const int T = static_cast<int>(range_.size()) - 1;
  // The thread writes the slots of its range (where the partner j > i is too, mostly) into the
  // force array, a partner j past its range at buf[6 j - off] (its buffer starts at slot i1), and
  // lists those (the closing phase adds only them).
  double* __restrict out = force_.data();
  double* __restrict buf = tid + 1 < T ? thread_buf_[tid].data() : nullptr;
  const std::size_t off = 6 * static_cast<std::size_t>(i1);
  unsigned char* __restrict mark = tid + 1 < T ? thread_mark_[tid].data() : nullptr;
  std::vector<int>& touched = thread_touched_[tid];
  for (int j : touched) mark[j] = 0;
  touched.clear();
  const double* __restrict pos = pos_.data();
  const double* __restrict vel = vel_.data();
  const double* __restrict omg = omg_.data();
  const double* __restrict rad = base_radius_.data();
  const int* __restrict nbr = nbr_.data();
  const int* __restrict start = start_.data();
  double* __restrict shear = shear_.data();
  PairBatch& b = batch_[tid];
  const bool avx2 = pair_kernel_has_avx2();  // the kernel's build for this processor
  // Thread 0 records into the result directly, the others into their own lists (appended after).
  PageVector<PairRecord>* rec = Record ? (tid == 0 ? &pair_rec_ : &thread_pair_rec_[tid]) : nullptr;
  if (Record) rec->clear();
  double mr = 0;
  // Pass 3's running sum for slot cur (its own forces, added to its output when the next slot
  // starts).
  int cur = -1;
  double fi[6] = {0, 0, 0, 0, 0, 0};
  auto finish_slot = [&]() {
    if (cur < 0) return;
    double* o = &out[6 * static_cast<std::size_t>(cur)];
    for (int c = 0; c < 6; ++c) o[c] += fi[c];
    for (int c = 0; c < 6; ++c) fi[c] = 0;
  };
  auto flush = [&](int m) {
    // Pass 2: the touching pairs' velocities gathered, then the contact law.
    if (avx2) {
      pair_gather_avx2(b, m, vel, omg, rad, s);
      mr = std::max(mr, pair_kernel_avx2<Friction>(b, m, law, dt));
    } else {
      pair_gather_baseline(b, m, vel, omg, rad, s);
      mr = std::max(mr, pair_kernel_baseline<Friction>(b, m, law, dt));
    }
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
      double* fj;
      if (j < i1) {
        fj = &out[6 * static_cast<std::size_t>(j)];
      } else {
        fj = &buf[6 * static_cast<std::size_t>(j) - off];
        if (!mark[j]) {
          mark[j] = 1;
          push(touched, j);
        }
      }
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

// Adds the buffers of the threads before this one into the force array, thread by thread in
// thread order, for the slots of this thread's range that they wrote, and zeroes them for the next
// step. With two threads the sum is the same to the bit as with the slot's own thread writing a
// buffer and thread 0 the force array (a + b = b + a).
void System::add_thread_buffers(int tid, int T) {
  const int i0 = range_[tid], i1 = range_[tid + 1];
  for (int t = 0; t < tid && t + 1 < T; ++t) {
    double* buf = thread_buf_[t].data();
    const std::size_t off = 6 * static_cast<std::size_t>(range_[t + 1]);
    for (int j : thread_touched_[t]) {
      if (j < i0 || j >= i1) continue;
      double* f = &force_[6 * static_cast<std::size_t>(j)];
      double* b = &buf[6 * static_cast<std::size_t>(j) - off];
      for (int c = 0; c < 6; ++c) {
        f[c] += b[c];
        b[c] = 0.0;
      }
    }
  }
}

// The closing phase for this thread's slots: the thread buffers summed into the force array, then
// per slot gravity, the walls (unless its margin excludes every wall contact; new margins where
// tested) and (kick) the second half kick. Each slot's operations are its own, so the slots may
// be closed in any order: which = outer closes only the slots no earlier part's list holds
// (cross_, two parts: nothing of theirs is written by another thread's pairs), which = cross adds
// the thread buffers and closes the others.
void System::finish_forces(int tid, int T, bool kick, bool record, CloseSlots which) {
  const int i0 = range_[tid], i1 = range_[tid + 1];
  if (which != CloseSlots::outer) add_thread_buffers(tid, T);
  const double half = 0.5 * cfg_.dt_s;
  const WallPhase phase{cfg_, rotating_ ? cfg_.omega_rad_s : 0.0, screw_angle_rad()};
  WallTally tally;
  tally.records = record ? (tid == 0 ? &wall_rec_ : &thread_wall_rec_[tid]) : nullptr;
  if (tally.records) tally.records->clear();
  PairBatch& pb = batch_[tid];
  if (pb.wall_first != i0 || pb.wall.size() != static_cast<std::size_t>(i1 - i0))
    move_wall_margins(pb, i0, i1);
  const MarginTest margins = margin_test(cfg_, rotation_steps_);
  const unsigned char* cross = which == CloseSlots::all ? nullptr : cross_.data();
  const unsigned char pick = which == CloseSlots::cross ? 1 : 0;
  for (int i = i0; i < i1; ++i) {
    if (cross && cross[i] != pick) continue;
    const std::size_t i3 = 3 * static_cast<std::size_t>(i);
    double* F = &force_[2 * i3];
    add_gravity(F, mass_[i], gravity_);
    const WallSlot slot{&pos_[i3], &vel_[i3], &omg_[i3], base_radius_[i] * scale_, F, id_[i]};
    double* hc = &wall_shear_[2 * i3];
    double* hf = &wall_shear_[2 * i3 + 3];
    WallMargin& g = pb.wall[static_cast<std::size_t>(i - i0)];
    const MarginTest::Exclusion ex = cfg_.wall_margins ? margins.exclusion(g, slot.x, slot.R)
                                                       : MarginTest::Exclusion{false, false, 0, 0};
    if (ex.cyl && ex.flight) {
      hc[0] = hc[1] = hc[2] = 0.0;
      hf[0] = hf[1] = hf[2] = 0.0;
    } else {
      // A slot at a cylinder (or near one) but clear of the flight skips the flight's tests, the
      // dearer ones; its flight bound is the margin's, carried to the centre.
      WallBounds lb = wall_forces(phase, slot, hc, hf, tally, ex.flight);
      if (ex.flight) lb.flight = ex.flight_now - std::sqrt(ex.e2);
      margins.set(g, slot.x, lb.cyl, lb.flight);
    }
    if (kick) half_kick(&vel_[i3], &omg_[i3], F, inv_mass(i), inv_inertia(i), half);
  }
  thread_max_[tid] = std::max(thread_max_[tid], tally.max_ratio);
  if (which == CloseSlots::cross)
    thread_escaped_[tid] += tally.escaped;
  else
    thread_escaped_[tid] = tally.escaped;
}

}  // namespace screwflow::dem
